# Every source of the module (several engineers add files here).
file(GLOB mm_project_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(metamorph_core PRIVATE ${mm_project_sources})
