mm_add_test(test_interp test_interp.cpp test_tu.cpp test_gradient.cpp test_orient_bones.cpp)
mm_add_benchmark(bench_interp bench_interp.cpp)
