mm_add_test(test_align test_align.cpp)
