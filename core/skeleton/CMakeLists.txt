# Skeletons, the meta-skeleton and the skeleton morph (thesis 5.2, 5.3, 5.5).
file(GLOB mm_skeleton_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(metamorph_core PRIVATE ${mm_skeleton_sources})
