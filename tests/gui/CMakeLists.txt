# GUI tests: they run the real editor (metamorph::gui) frame by frame in an X display; test.sh runs
# ctest under xvfb-run (Mesa llvmpipe). Labelled "gui" so the sanitizer stage can leave them out.
# Pure tests of GUI-side logic (cameras, colours, the worker) need no display but share the label.
if(NOT TARGET metamorph_gui)
  return()
endif()

# mm_add_gui_test(NAME source...): a GoogleTest executable linked to the GUI library.
function(mm_add_gui_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE metamorph::gui GTest::gtest GTest::gmock GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE MM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             MM_BINARY_DIR="${PROJECT_BINARY_DIR}"
                                             MM_EDITOR="$<TARGET_FILE:metamorph>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "gui" TIMEOUT 300)
endfunction()

mm_add_gui_test(test_gui_units test_camera.cpp test_colours.cpp test_normals.cpp test_text.cpp test_worker.cpp)
mm_add_gui_test(test_gui_editor gui_driver.cpp test_demos.cpp test_tools.cpp test_undo_redo.cpp test_shell.cpp
                test_docs_screenshots.cpp test_frame_view.cpp)
add_dependencies(test_gui_editor metamorph)
mm_add_gui_test(test_gui_component gui_driver.cpp test_component_view.cpp)
add_dependencies(test_gui_component metamorph)
mm_add_gui_test(test_gui_skeletons gui_driver.cpp test_skeletons.cpp)
add_dependencies(test_gui_skeletons metamorph)
mm_add_gui_test(test_gui_keyframes gui_driver.cpp test_keyframes.cpp)
add_dependencies(test_gui_keyframes metamorph)
mm_add_gui_test(test_gui_placement gui_driver.cpp test_placement.cpp test_auto_prepare.cpp)
add_dependencies(test_gui_placement metamorph)
