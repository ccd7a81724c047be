mm_add_test(test_interp test_interp.cpp)
mm_add_benchmark(bench_interp bench_interp.cpp)
