mm_add_test(test_param test_exact.cpp test_overlay.cpp test_meta_mesh.cpp test_tu.cpp test_morph_pipeline.cpp test_genus_one.cpp test_fidelity.cpp
            test_distortion.cpp test_remesh.cpp)
mm_add_benchmark(bench_pipeline bench_pipeline.cpp)
mm_add_benchmark(bench_scale bench_scale.cpp)
# Not Google Benchmark: one morph per pair and setting, printed as a table (issue 15).
mm_add_benchmark(bench_peer bench_peer.cpp)
# A tool for developers: write_layout PROJECT OUT_DIR writes each pair's patch layouts as OBJ groups (not a test).
add_executable(write_layout write_layout.cpp)
target_link_libraries(write_layout PRIVATE metamorph::core)
