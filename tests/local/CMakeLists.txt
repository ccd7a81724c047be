mm_add_test(test_local test_paths.cpp test_thesis.cpp test_assumed.cpp test_validation.cpp test_layout_integration.cpp
            test_cli.cpp)
# test_cli runs the built metamorph-cli.
add_dependencies(test_local metamorph-cli)
