// The whole correspondence pipeline of a document, from the project to the meta-mesh M_st:
// global stage (4.1) -> local stage (4.2.1-4.2.3) -> compatible layouts (4.2.4) -> patch maps and
// overlays (4.2.5) -> null components (4.2.6). Used by `metamorph-cli morph` and the editor.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/local/correspondence.h"
#include "core/param/build.h"
#include "core/param/fidelity.h"
#include "core/project/pipeline.h"

namespace mm {

struct MorphTimings {
  double load = 0, global = 0, local = 0, patches = 0, param = 0, merge = 0, remesh = 0, frames = 0;  // milliseconds
};

// A component pair that the morph treats as null components (ours, issue 21), and why.
struct RefusedPair {
  std::vector<ComponentId> source, target;  // the pair's components (ids of G_s and G_t)
  std::string name;                         // "tail ↔ tail-1"
  std::string reason;                       // the local stage's note or the layout error
  std::string warning;                      // the whole warning: the pair, the reason and the fix
};

struct MorphStage {
  GlobalStage global;
  local::LocalStage local;
  MetaMeshResult result;
  MorphTimings timings;
  std::vector<std::string> node_names;   // per G_st node, "source ↔ target" names
  std::vector<std::string> group_names;  // per G_st node, for OBJ and glTF groups: ASCII, no spaces ("left__left")
  // What the user must know about this morph (report.json "warnings", stderr, the editor): pairs the
  // local stage refused, nulled for the morph (issue 21), and a correspondence that is a guess.
  std::vector<std::string> warnings;
  std::vector<RefusedPair> refused;  // in the order they were nulled; their warnings are in `warnings`
  // report.json "remesh" (issue 16): the setting, the exact overlay's size and shape, and, when the
  // project's meta_mesh is "remeshed", the remesh's (which then replaced result.meta).
  nlohmann::ordered_json remesh;
};

// The local stage of `global` after nulling, one by one, every component pair with a boundary that
// blocks its patch layout (a boundary without counterpart, local::PotentialFeature::blocks_layout):
// what compute_morph does before it builds any layout, and cheap enough for the editor to run after
// every edit. `global` and `local` end as the morph uses them; returns the pairs nulled.
std::vector<RefusedPair> null_refused_pairs(const Document& doc, GlobalStage& global, local::LocalStage& local);

// An OBJ/glTF group name for a G_st node name: "left ↔ left" -> "left__left", "central ↔ (none)" ->
// "central__none"; other characters that are not ASCII letters, digits, '+', '-', '.' or '_' become '_'.
std::string group_name(const std::string& node_name);

// Runs every stage. `progress(stage, done, total)` reports the meta-mesh stage per component pair
// ("meta-mesh") and the remesh in thousandths ("remesh"); an exception it throws stops the morph
// there (the editor's cancel).
// A component pair that the local stage refuses (a boundary without counterpart that blocks its
// patch layout) or whose compatible layouts cannot be built does not block the morph (ours, issue
// 21): its components become null components for this morph (global::with_pairs_nulled) and a
// warning names the pair, the reason and the fix. Throws mm::Error naming the stage and the
// component pair for any other failure.
MorphStage compute_morph(const Document& doc, const std::function<void(const std::string&, int, int)>& progress = {},
                         MetaMeshMode mode = MetaMeshMode::kOverlay);
// The same from a given global stage (tests give one with pairs nulled).
MorphStage compute_morph(const Document& doc, GlobalStage global,
                         const std::function<void(const std::string&, int, int)>& progress = {},
                         MetaMeshMode mode = MetaMeshMode::kOverlay);

// What build_meta_mesh builds from the stage's local stage: every component pair's layout input and
// every null component not merged into a neighbour's pair (compute_morph's meta-mesh; tests build the
// overlay with its charts from it).
std::pair<std::vector<PairJob>, std::vector<NullJob>> meta_mesh_jobs(const Document& doc, const MorphStage& stage);

// Per meta-mesh face (empty when there are none): whether it lies on a small null component that
// the local stage merged into its neighbour's pair. Its faces belong to that pair, but it has no
// counterpart and shrinks to its attachment at the other end, so the map's distortion figure leaves
// it out as it leaves out the other null components (issue 15). A face lies on it where its centre,
// at the null component's end, is nearer to one of the component's triangles than to any other.
std::vector<char> merged_null_faces(const Document& doc, const MorphStage& stage);

// report.json of `metamorph-cli morph` (issue 6): meta_mesh, param, fidelity, features, components
// and timings_ms.
nlohmann::ordered_json morph_report(const Document& doc, const MorphStage& stage, const MetaMeshCheck& check);

}  // namespace mm
