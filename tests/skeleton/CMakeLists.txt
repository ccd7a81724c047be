mm_add_test(test_skeleton test_curves_bones.cpp test_skeleton.cpp test_morph.cpp test_commands.cpp)
