mm_add_test(test_patches test_layout.cpp test_layout_demos.cpp test_layout_links.cpp)
