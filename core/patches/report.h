// JSON view of compatible layouts for `metamorph-cli correspond` (issue 5): per patch its corner
// feature-vertex pairs, per side the vertex sequence on both meshes, the refinement counts.
#pragma once

#include <nlohmann/json.hpp>

#include "core/patches/layout.h"

namespace mm {

// {"status": "compatible", "patches": [{"corners": [[s, t], ...]}], "sides": [{"kind", "from", "to",
//  "source": [...], "target": [...]}], "refinement_vertices": {"source", "target"}, "links": {...}}.
// Vertices are 0-based OBJ indices of the input meshes; a vertex added by refinement is written as
// its position [x, y, z] instead.
nlohmann::ordered_json layout_json(const CompatibleLayouts& layouts);

}  // namespace mm
