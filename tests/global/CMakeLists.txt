mm_add_test(test_global helpers.cpp test_thesis_example.cpp test_properties.cpp test_cli.cpp)
# The CLI tests run the built metamorph-cli.
add_dependencies(test_global metamorph-cli)
mm_add_benchmark(bench_global bench_global.cpp)
