mm_add_test(test_global helpers.cpp test_thesis_example.cpp test_properties.cpp)
