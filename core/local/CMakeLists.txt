# core/local: local features, feature paths, implied and assumed feature pairs (thesis 4.2.1-4.2.3).
file(GLOB mm_local_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(metamorph_core PRIVATE ${mm_local_sources})
