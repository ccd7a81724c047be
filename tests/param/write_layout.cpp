// write_layout PROJECT OUT_DIR: writes the compatible patch layouts of every component pair of a
// project as OBJ files, one `g patch-N` group per patch (patch N on the source corresponds to patch
// N on the target), OUT_DIR/pair-I-source.obj and OUT_DIR/pair-I-target.obj, for looking at a layout
// in the editor (a project over the two files that pairs patch-N with patch-N and gives both the
// same colour shows corresponding patches alike). Prints each pair's patch count and the corners of
// every patch. Only the global and local stages and the layouts are computed, as compute_morph
// computes them before the meta-mesh. A tool for developers, not a test.
#include <cstdio>
#include <filesystem>
#include <optional>

#include "core/base/error.h"
#include "core/local/layout_input.h"
#include "core/mesh/load.h"
#include "core/project/document.h"
#include "core/project/morph.h"
#include "core/project/pipeline.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: write_layout PROJECT OUT_DIR\n");
    return 2;
  }
  try {
    const std::filesystem::path project = argv[1], out = argv[2];
    std::filesystem::create_directories(out);
    const auto doc = mm::Document::open(project);
    mm::GlobalStage global = mm::compute_global(doc);
    mm::local::LocalStage local;
    mm::null_refused_pairs(doc, global, local);
    for (size_t i = 0; i < local.pairs.size(); ++i) {
      const mm::LayoutInput input = mm::local::to_layout_input(doc, local.pairs[i]);
      std::optional<mm::CompatibleLayouts> built;
      try {
        built.emplace(mm::build_compatible_layouts(input));
      } catch (const mm::Error& e) {
        std::printf("pair-%zu (%s): no layout: %s\n", i, input.name.c_str(), e.what());
        continue;
      }
      const mm::CompatibleLayouts& layouts = *built;
      std::vector<std::string> names;
      for (size_t p = 0; p < layouts.source.patches.size(); ++p) names.push_back("patch-" + std::to_string(p));
      const std::string stem = "pair-" + std::to_string(i);
      mm::write_obj(out / (stem + "-source.obj"), layouts.source.region.mesh(), names, layouts.source.face_patch);
      mm::write_obj(out / (stem + "-target.obj"), layouts.target.region.mesh(), names, layouts.target.face_patch);
      std::printf("%s (%s): %zu patches; corners per patch:", stem.c_str(), input.name.c_str(),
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
