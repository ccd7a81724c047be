# Procedural creatures with their true parts (creature.h), for the tests and benchmarks of the
# automatic parts (issue 18) and the interpolation (issue 17). CGAL's surface mesher, with CGAL's
# flags kept in this library as core/parts/ keeps them.
find_package(CGAL REQUIRED)
add_library(metamorph_test_creatures STATIC creature.cpp)
target_include_directories(metamorph_test_creatures PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metamorph_test_creatures PUBLIC metamorph::core PRIVATE CGAL::CGAL gmp mpfr)

mm_add_test(test_creatures test_creatures.cpp)
target_link_libraries(test_creatures PRIVATE metamorph_test_creatures)

# A tool for developers: write_creature SEED OUT.obj [--plain] [--turn D] (not a test).
add_executable(write_creature write_creature.cpp)
find_package(CLI11 REQUIRED)
target_link_libraries(write_creature PRIVATE metamorph_test_creatures CLI11::CLI11)
