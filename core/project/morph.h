// The whole correspondence pipeline of a document, from the project to the meta-mesh M_st:
// global stage (4.1) -> local stage (4.2.1-4.2.3) -> compatible layouts (4.2.4) -> patch maps and
// overlays (4.2.5) -> null components (4.2.6). Used by `metamorph-cli morph` and the editor.
#pragma once

#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "core/local/correspondence.h"
#include "core/param/build.h"
#include "core/param/fidelity.h"
#include "core/project/pipeline.h"

namespace mm {

struct MorphTimings {
  double load = 0, global = 0, local = 0, patches = 0, param = 0, merge = 0, frames = 0;  // milliseconds
};

struct MorphStage {
  GlobalStage global;
  local::LocalStage local;
  MetaMeshResult result;
  MorphTimings timings;
  std::vector<std::string> node_names;  // per G_st node, "source ↔ target" names
};

// Runs every stage. `progress(stage, done, total)` reports the meta-mesh stage per component pair.
// Throws mm::Error naming the stage and the component pair that failed.
MorphStage compute_morph(const Document& doc, const std::function<void(const std::string&, int, int)>& progress = {},
                         MetaMeshMode mode = MetaMeshMode::kOverlay);

// report.json of `metamorph-cli morph` (issue 6): meta_mesh, param, fidelity, features, components
// and timings_ms.
nlohmann::ordered_json morph_report(const Document& doc, const MorphStage& stage, const MetaMeshCheck& check);

}  // namespace mm
