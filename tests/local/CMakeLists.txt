mm_add_test(test_local test_paths.cpp test_layout_integration.cpp)
