// JSON view of the local stage for `metamorph-cli correspond` (the "local" key) and other front
// ends. Vertices are 0-based OBJ indices of the input files (Project's convention).
//
//   {"pairs": [{"pair": "body ↔ body", "source": [names], "target": [names],
//               "merged_source": [names], "merged_target": [names],
//               "features": [{"origin": "implied", "rule": "connection-pair", "reason": "...",
//                             "user_pair": null | 1-based index, "type": "loop",
//                             "source": {"type": "loop", "vertices": [...], "path": [...]},
//                             "target": {...}}, ...],
//               "potential": [{"mesh": "source", "across": [names], "loop": [...], "note": "...",
//                              "blocks_layout": false}],
//               "counts": {"user": 0, "implied": 6, "assumed": 12}}, ...],
//    "null": [{"mesh": "source", "components": [names], "status": "constructed" | "merged back into P",
//              "boundaries": [{"adjacent": name, "pair": P, "loop": [...], "counterpart": feature | null,
//                              "reason": "..."}]}],
//    "inactive": [{"user_pair": n, "reason": "..."}],
//    "counts": {"user": n, "implied": n, "assumed": n}}
// A feature's "vertices" are the picked vertices for user features, the vertex for a vertex, the
// ends for a line, and the feature vertices on it for a loop; "path" is the whole path of a line or
// loop (absent for a vertex).
#pragma once

#include <nlohmann/json.hpp>

#include "core/local/correspondence.h"

namespace mm::local {

nlohmann::ordered_json local_json(const Document& doc, const LocalStage& stage);

}  // namespace mm::local
