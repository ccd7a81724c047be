file(GLOB mm_param_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(metamorph_core PRIVATE ${mm_param_sources})
