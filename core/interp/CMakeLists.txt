# Linear and skeleton-guided interpolation, binding, blending, time warps, frame evaluation and
# quality figures (thesis 5.4, 5.5).
file(GLOB mm_interp_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(metamorph_core PRIVATE ${mm_interp_sources})
