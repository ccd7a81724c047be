mm_add_test(test_project test_project_file.cpp test_commands.cpp test_pipeline.cpp test_gltf.cpp test_degraded.cpp
            test_placement.cpp)
# test_degraded.cpp runs the built metamorph-cli.
add_dependencies(test_project metamorph-cli)
