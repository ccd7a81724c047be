# Reliability (docs/testing.md): undo/redo properties over seeded random command sequences,
# SIGKILL during a save, autosave and recovery, input limits, and the CLI's error paths.
add_executable(test_reliability test_undo_redo_properties.cpp test_crash_safe_save.cpp test_autosave.cpp
                                test_limits.cpp test_cli_errors.cpp)
target_link_libraries(test_reliability PRIVATE mm_fuzz_targets GTest::gtest GTest::gmock GTest::gtest_main)
target_compile_definitions(test_reliability PRIVATE MM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MM_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(test_reliability metamorph-cli)
gtest_discover_tests(test_reliability DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "core" TIMEOUT 600)
