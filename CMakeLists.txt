cmake_minimum_required(VERSION 3.25)
project(metamorph VERSION 0.1.0 LANGUAGES C CXX)

# Options (prefixed, see STYLE.md §13).
option(METAMORPH_BUILD_GUI "Build the editor (GLFW, Dear ImGui, OpenGL)" ON)
option(METAMORPH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(METAMORPH_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(METAMORPH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(METAMORPH_FUZZ "Build libFuzzer targets (needs clang)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(METAMORPH_CCACHE ccache)
if(METAMORPH_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${METAMORPH_CCACHE}")
  set(CMAKE_C_COMPILER_LAUNCHER "${METAMORPH_CCACHE}")
endif()

# Flags every Metamorph target gets; never global flags.
add_library(metamorph_options INTERFACE)
add_library(metamorph::options ALIAS metamorph_options)
target_compile_options(metamorph_options INTERFACE -Wall -Wextra -Wno-unused-parameter)
if(METAMORPH_SANITIZE)
  target_compile_options(metamorph_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                     -fno-sanitize-recover=undefined)
  target_link_options(metamorph_options INTERFACE -fsanitize=address,undefined)
endif()
# Fuzzing (tests/fuzz, docs/testing.md): everything gets libFuzzer's coverage instrumentation and
# ASan + UBSan, with undefined behaviour fatal so that the fuzzer stops on it; the fuzz_<target>
# executables add -fsanitize=fuzzer (libFuzzer's main). Needs clang: the `asan` and `fuzz` presets.
# The tests built alongside run instrumented too, so one sanitizer build serves both.
# UBSan's alignment check is off here: with libFuzzer's coverage instrumentation, clang 14 at -O2
# reports "reference binding to misaligned address" on valid std::shared_ptr dereferences (e.g.
# Decomposition::mesh() in core/local), which the same code without -fsanitize=fuzzer-no-link does
# not; every other UBSan check stays on.
if(METAMORPH_FUZZ)
  target_compile_options(metamorph_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=alignment
                                                     -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(metamorph_options INTERFACE -fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(core)
if(METAMORPH_BUILD_GUI AND EXISTS ${PROJECT_SOURCE_DIR}/gui/CMakeLists.txt)
  add_subdirectory(gui)
endif()
add_subdirectory(app)

if(METAMORPH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
