# metamorph_core: the headless library. It must never include or link OpenGL, GLFW or ImGui;
# tests/base/test_headless.cpp scans every file under core/ to keep it so.
add_library(metamorph_core STATIC)
add_library(metamorph::core ALIAS metamorph_core)
target_include_directories(metamorph_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metamorph_core
  PUBLIC OpenMeshCore Eigen3::Eigen nlohmann_json::nlohmann_json metamorph::options Threads::Threads)
# glTF export (core/project/gltf_export.cpp) and PNG frames (core/project/frame_image.cpp).
find_package(TinyGLTF REQUIRED)
target_link_libraries(metamorph_core PRIVATE TinyGLTF::TinyGLTF stb)
# SHA-256 of the third-party demo meshes (core/project/demo_meshes.cpp).
find_package(OpenSSL REQUIRED)
target_link_libraries(metamorph_core PRIVATE OpenSSL::Crypto)
# OpenMesh checks property names by string on every access without NDEBUG (MEASURED.md): keep it
# defined for Release builds only, which CMake does by default.
target_compile_definitions(metamorph_core PUBLIC _USE_MATH_DEFINES)

# One recipe per module; a module folder adds its sources with target_sources(metamorph_core ...).
foreach(module base mesh align decomposition parts global local patches param skeleton interp project)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
