mm_add_test(test_project test_project_file.cpp test_commands.cpp test_pipeline.cpp test_gltf.cpp)
