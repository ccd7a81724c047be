mm_add_test(test_decomposition test_components.cpp test_edits.cpp)
