mm_add_test(test_mesh test_load.cpp test_obj_reader.cpp test_triangulate.cpp test_paths.cpp test_shapes.cpp test_load_flat.cpp)
