mm_add_test(test_base test_error.cpp test_headless.cpp test_two_threads.cpp)
