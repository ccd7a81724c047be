// The fuzz targets: one function per input Metamorph reads, shared by the libFuzzer executables
// (tests/fuzz/fuzz_main.cpp, built with -DMETAMORPH_FUZZ=ON and clang) and by the GoogleTest that
// replays the seed corpus and every past finding in every build (test_fuzz_replay.cpp).
//
// A target returns normally when the input was accepted or refused with mm::Error; it throws
// Finding (command_script.h) when an invariant breaks, and lets any other exception escape: both
// are bugs (the CLI would print a message no user can act on, or crash).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "tests/fuzz/command_script.h"

namespace mm::fuzz {

using TargetFunction = void (*)(const std::uint8_t* data, size_t size);

struct Target {
  const char* name;  // also the folder name under tests/fuzz/corpus and tests/fuzz/regressions
  TargetFunction run;
};

// obj:      load_mesh_from_memory as OBJ, validation, the decomposition and report of `info`, and
//           the loaded mesh written back as OBJ loads again to the same mesh.
// mesh:     the same for OFF, PLY and STL (the format is sniffed from the content: "ply" -> PLY,
//           "solid" or binary bytes -> STL, anything else OFF).
// project:  JSON -> project_from_json; an accepted project writes and re-reads to the same project;
//           with meshes T.obj/U.obj it is opened as a Document (edits replayed, references checked)
//           and its text reopens to the same text.
// global:   the input of `metamorph-cli global GRAPHS.json`, run in process.
// commands: a byte stream decoded into commands on a demo project (command_script.h).
const std::vector<Target>& targets();
const Target* find_target(const std::string& name);

// Where the demo projects are (assets/ of the source tree) and a folder for scratch files. Set by
// the executables before the first input; defaults to MM_SOURCE_DIR/assets and /tmp.
void set_paths(const std::string& assets_dir, const std::string& scratch_dir);

}  // namespace mm::fuzz
