mm_add_test(test_align test_align.cpp)
mm_add_benchmark(bench_align bench_align.cpp)
