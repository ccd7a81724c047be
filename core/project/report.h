// JSON reports of meshes and decompositions, shared by `metamorph-cli info` and the editor.
#pragma once

#include <nlohmann/json.hpp>

#include "core/project/document.h"

namespace mm {

// {"file", "vertices", "triangles", "genus", "closed", "boundaries", "repairs": [{kind, count, message}],
//  "notes": [...], "components": [{name, triangles, boundaries, genus, area, centroid}],
//  "connections": [{id, components: [a, b], edges, closed}], "problems": [...]}
nlohmann::json mesh_report(const MeshModel& model);

}  // namespace mm
