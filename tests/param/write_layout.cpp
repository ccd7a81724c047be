// write_layout PROJECT OUT_DIR: writes the compatible patch layouts of every component pair of a
// project as OBJ files, one `g patch-N` group per patch (patch N on the source corresponds to patch
// N on the target), OUT_DIR/PAIR-source.obj and OUT_DIR/PAIR-target.obj, for looking at a layout in
// the editor (`metamorph A.obj B.obj --no-prepare` colours each group). Prints each pair's patch
// count and its sides' lengths on both sides. A tool for developers, not a test.
#include <cstdio>
#include <filesystem>

#include "core/base/error.h"
#include "core/mesh/load.h"
#include "core/project/document.h"
#include "core/project/morph.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: write_layout PROJECT OUT_DIR\n");
    return 2;
  }
  try {
    const std::filesystem::path project = argv[1], out = argv[2];
    std::filesystem::create_directories(out);
    const auto doc = mm::Document::open(project);
    const auto stage = mm::compute_morph(doc);
    const auto [pairs, nulls] = mm::meta_mesh_jobs(doc, stage);
    for (size_t i = 0; i < pairs.size(); ++i) {
      const auto layouts = mm::build_compatible_layouts(pairs[i].input);
      std::vector<std::string> names;
      for (size_t p = 0; p < layouts.source.patches.size(); ++p) names.push_back("patch-" + std::to_string(p));
      const std::string stem = "pair-" + std::to_string(i);
      mm::write_obj(out / (stem + "-source.obj"), layouts.source.region.mesh(), names, layouts.source.face_patch);
      mm::write_obj(out / (stem + "-target.obj"), layouts.target.region.mesh(), names, layouts.target.face_patch);
      std::printf("%s (%s): %zu patches; corners per patch:", stem.c_str(), pairs[i].input.name.c_str(),
                  layouts.source.patches.size());
      for (const auto& p : layouts.source.patches) std::printf(" %zu", p.corners.size());
      std::printf("\n");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "write_layout: %s\n", e.what());
    return 1;
  }
  return 0;
}
