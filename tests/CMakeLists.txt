find_package(GTest REQUIRED)
include(GoogleTest)

# mm_add_test(NAME source...): a GoogleTest executable linked to the core, registered with ctest.
# Tests find assets and test data through MM_SOURCE_DIR.
function(mm_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE metamorph::core GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE MM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             MM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "core")
endfunction()

# mm_add_benchmark(NAME source...): a Google Benchmark program (not run by ctest; see
# docs/performance.md for how the figures are produced). Built only with METAMORPH_BUILD_BENCHMARKS.
find_package(benchmark QUIET)
function(mm_add_benchmark name)
  if(NOT METAMORPH_BUILD_BENCHMARKS OR NOT benchmark_FOUND)
    return()
  endif()
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE metamorph::core benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE MM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

# One folder of tests per module, each with its own CMakeLists.txt.
file(GLOB mm_test_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT mm_test_dirs)
foreach(dir ${mm_test_dirs})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${dir} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
