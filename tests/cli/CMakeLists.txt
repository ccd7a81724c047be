mm_add_test(test_cli test_info.cpp test_morph_formats.cpp test_demo_assets.cpp test_align.cpp)
# The CLI tests run the built metamorph-cli.
add_dependencies(test_cli metamorph-cli)
