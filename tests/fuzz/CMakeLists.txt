# Fuzz targets (docs/testing.md, "Fuzzing"). The targets themselves (targets.cpp, command_script.cpp)
# are built in every configuration: test_fuzz_replay runs the seed corpus and every past finding
# through them, and tests/reliability uses the command script for its property tests. The libFuzzer
# executables fuzz_<target> are built only with -DMETAMORPH_FUZZ=ON and clang (the `fuzz` preset).
find_package(CLI11 REQUIRED)

# An object library: cmd_global.cpp registers its subcommand from a static initialiser, which a
# static library would drop.
add_library(mm_fuzz_targets OBJECT targets.cpp command_script.cpp cli_registry.cpp
                                   ${PROJECT_SOURCE_DIR}/app/cli/cmd_global.cpp)
target_link_libraries(mm_fuzz_targets PUBLIC metamorph::core CLI11::CLI11)
target_compile_definitions(mm_fuzz_targets PUBLIC MM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                  MM_BINARY_DIR="${PROJECT_BINARY_DIR}")

add_executable(test_fuzz_replay test_fuzz_replay.cpp)
target_link_libraries(test_fuzz_replay PRIVATE mm_fuzz_targets GTest::gtest GTest::gtest_main)
# A regressed hang must fail, not stall the suite.
gtest_discover_tests(test_fuzz_replay DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "core" TIMEOUT 300)

set(mm_fuzz_target_names obj mesh project global commands)
if(METAMORPH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "METAMORPH_FUZZ needs clang (libFuzzer); configure with the `fuzz` preset")
  endif()
  foreach(name ${mm_fuzz_target_names})
    add_executable(fuzz_${name} fuzz_main.cpp)
    target_link_libraries(fuzz_${name} PRIVATE mm_fuzz_targets)
    target_compile_definitions(fuzz_${name} PRIVATE MM_FUZZ_TARGET_NAME="${name}")
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
  list(TRANSFORM mm_fuzz_target_names PREPEND fuzz_ OUTPUT_VARIABLE mm_fuzz_executables)
  add_custom_target(fuzzers DEPENDS ${mm_fuzz_executables})
endif()
