# metamorph_gui: the editor's window, renderer, cameras, picking, views and panels (thesis 6.1).
# GLFW is used only in platform_glfw.cpp; the GLSL in shaders/ is embedded at build time.
find_package(glfw3 3.3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(mm_imgui REQUIRED IMPORTED_TARGET imgui)
pkg_check_modules(mm_epoxy REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(mm_glm REQUIRED IMPORTED_TARGET glm)

set(mm_shader_dir ${PROJECT_SOURCE_DIR}/shaders)
file(GLOB mm_shader_files CONFIGURE_DEPENDS ${mm_shader_dir}/*.glsl)
set(mm_shaders_cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/shaders_embedded.cpp)
add_custom_command(
  OUTPUT ${mm_shaders_cpp}
  COMMAND ${CMAKE_COMMAND} -DSHADER_DIR=${mm_shader_dir} -DOUTPUT=${mm_shaders_cpp} -P ${mm_shader_dir}/embed.cmake
  DEPENDS ${mm_shader_files} ${mm_shader_dir}/embed.cmake
  COMMENT "Embedding shaders/*.glsl"
  VERBATIM)

add_library(metamorph_gui STATIC
  app.cpp
  camera.cpp
  canvas.cpp
  colours.cpp
  component_view.cpp
  correspondence.cpp
  file_dialog.cpp
  frame_view.cpp
  gl.cpp
  image.cpp
  object_view.cpp
  placement_panel.cpp
  platform_glfw.cpp
  renderer.cpp
  settings.cpp
  skeleton_editor.cpp
  worker.cpp
  ${mm_shaders_cpp})
add_library(metamorph::gui ALIAS metamorph_gui)
target_include_directories(metamorph_gui PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metamorph_gui
  PUBLIC metamorph::core PkgConfig::mm_glm
  PRIVATE glfw PkgConfig::mm_imgui PkgConfig::mm_epoxy ${CMAKE_DL_LIBS})
# GLM: radians everywhere, depth range [-1, 1] (OpenGL).
target_compile_definitions(metamorph_gui PUBLIC GLM_FORCE_RADIANS GLM_ENABLE_EXPERIMENTAL)
