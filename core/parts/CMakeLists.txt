# Automatic parts from the mean-curvature-flow skeleton (issue 18): CGAL 5.5 (header-only, Debian's
# libcgal-dev) with its Eigen solvers. CGAL's compile flags (-frounding-math) stay in this one
# object library rather than reaching every source of the core.
find_package(CGAL REQUIRED)
add_library(metamorph_parts OBJECT auto_parts.cpp cgal_arena.cpp)
target_include_directories(metamorph_parts PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(metamorph_parts PRIVATE CGAL::CGAL OpenMeshCore Eigen3::Eigen metamorph::options)
target_compile_definitions(metamorph_parts PRIVATE CGAL_EIGEN3_ENABLED _USE_MATH_DEFINES)
target_sources(metamorph_core PRIVATE $<TARGET_OBJECTS:metamorph_parts>)
# The skeleton's Voronoi poles use CGAL's exact numbers, which need GMP and MPFR at link time.
target_link_libraries(metamorph_core PRIVATE gmp mpfr)
