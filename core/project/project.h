// The project document (DESIGN.md, "the one idea"): everything the user specified and nothing
// derived. Saved as JSON (*.mmproj):
//
//   {"format": "metamorph-project", "version": 1,
//    "source": {"mesh": "cow.obj",                       // relative to the project file
//               "decomposition": [edit, ...],            // applied in order to the initial groups
//               "colours": {"head": [0.8, 0.2, 0.1]}},   // optional user colours by component name
//    "target": {..., "placement": {"rotation": [w, x, y, z], "scale": s, "translation": [x, y, z]}},
//                                                      // optional; see MeshSpec::placement
//    "constraints": [{"source": ["head"], "target": ["head"]}, ...],   // in the order given
//    "features": [{"source": {"type": "vertex", "vertices": [12]},
//                  "target": {"type": "vertex", "vertices": [40]}}, ...],
//    "layout_links": [...],                                            // optional, see LayoutLinkSpec
//    "skeleton": {...}, "keyframes": [...], "interpolation": {...}}     // kept for later stages
//
// Vertices are 0-based indices of the vertices in the mesh file. Components are named by their OBJ
// group names unless renamed. Missing optional sections mean "nothing specified". Decomposition
// edits (see DecompositionEdit) reference components by name as they are at that point of the list.
// Constraints always name the components as they are after all edits: the editor rewrites them
// when a split or merge changes the components (thesis 4.1.4.2).
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/base/side.h"
#include "core/mesh/placement.h"

namespace mm {


// Algorithm A.1: cut `component` by a plane. `above` names the part on the normal's side (with the
// crossed triangles), `below` the rest. `seed` picks which crossing of the plane to cut along; without
// one (JSON: no "seed" key) every crossing is cut, as cutting a handle off needs.
struct CutEdit {
  std::string component;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  std::optional<Eigen::Vector3d> seed = Eigen::Vector3d::Zero();
  std::string above, below;
  bool operator==(const CutEdit&) const = default;
};
// Algorithm A.2: the loop through `vertices` (file indices) bounds `inside`; the rest is `outside`.
struct AssignEdit {
  std::string component;
  std::vector<int> vertices;
  std::string inside, outside;
  bool operator==(const AssignEdit&) const = default;
};
struct MergeEdit {
  std::string first, second, name;
  bool operator==(const MergeEdit&) const = default;
};
// Passing triangles: `vertices` (file indices) clicked counter-clockwise inside `component`, first
// and last on the boundary with the component that receives the triangles.
struct PassEdit {
  std::string component;
  std::vector<int> vertices;
  bool operator==(const PassEdit&) const = default;
};
struct SplitEdit {
  std::string component;
  bool operator==(const SplitEdit&) const = default;
};
struct RenameEdit {
  std::string component, name;
  bool operator==(const RenameEdit&) const = default;
};
using DecompositionEdit = std::variant<CutEdit, AssignEdit, MergeEdit, PassEdit, SplitEdit, RenameEdit>;

using Colour = std::array<float, 3>;  // linear RGB in [0, 1]

struct MeshSpec {
  std::string mesh;  // path as written in the project file (relative to it, or absolute)
  std::vector<DecompositionEdit> decomposition;
  std::map<std::string, Colour> colours;
  // Where the mesh lies in the morph's space (issue 18: the target's automatic or edited alignment
  // onto the source): its points are placed by it right after loading, and everything derived
  // (components' statistics, maps, the morph, every view and export) sees the placed mesh. A cut's
  // plane and seed stay in the file's coordinates (apply_edit places them), so a change of placement
  // keeps the components. Written only when it is not the identity.
  Placement placement;
  bool operator==(const MeshSpec&) const = default;
};

// A global-level constraint <X, Y> (thesis 4.1.2): groups of component names.
struct Constraint {
  std::vector<std::string> source, target;
  bool operator==(const Constraint&) const = default;
};

enum class FeatureType { kVertex, kLine, kLoop };
// A local feature (thesis 4.2.1) as the user picked it: for a line or loop, the picked vertices; the
// path between them is recomputed.
struct FeatureSpec {
  FeatureType type = FeatureType::kVertex;
  std::vector<int> vertices;  // file indices, 0-based
  bool operator==(const FeatureSpec&) const = default;
};
// The rule every feature obeys (a vertex has one vertex, a line at least 2, a loop at least 3), as a
// message, or nothing if `f` obeys it. The project reader and AddFeaturePairCommand share it, so that
// every project the editor saves can be opened again.
std::optional<std::string> feature_shape_problem(const FeatureSpec& f);
// "vertex", "line" or "loop": the project file's word for a feature type, used in messages too.
const char* feature_type_name(FeatureType t);
struct FeaturePairSpec {
  FeatureSpec source, target;
  bool operator==(const FeaturePairSpec&) const = default;
};

// A user adjustment of one component pair's patch layout (thesis 4.2.4, last paragraph; the editor's
// layout tools): the inter-link between the two feature vertices whose source-mesh file indices are
// `from` and `to`, routed through `source_via` on the source mesh and `target_via` on the target mesh
// (file indices, in order from `from` to `to`; empty: the cheapest path). The pair is named by the
// components of its G_st node on each side. The layout stage honours the links it can and reports the
// others (LayoutLinkHint, core/patches/layout.h); SetLayoutLinkCommand refuses a link that would break
// the compatible layout. JSON (only when there are any):
//   "layout_links": [{"source": ["body"], "target": ["body"], "from": 12, "to": 40,
//                     "source_via": [17], "target_via": []}, ...]
struct LayoutLinkSpec {
  std::vector<std::string> source, target;
  int from = -1, to = -1;
  std::vector<int> source_via, target_via;
  bool operator==(const LayoutLinkSpec&) const = default;
};

struct Project {
  MeshSpec source, target;
  std::vector<Constraint> constraints;
  std::vector<FeaturePairSpec> features;
  std::vector<LayoutLinkSpec> layout_links;
  // Patch maps (issue 15): "low-distortion" (default) optimises each pair's target maps and then its
  // source maps for the distortion of the map between the two surfaces; "harmonic" keeps the
  // convex-combination maps of 4.2.5 (spread where they crowd beyond the exact grid). The default
  // since 2026-12-22: the peer pairs' median distortion fell from 6.0 to 2.3 on the remesh, and the
  // demos' mid-frames fold no more than with harmonic maps (docs/performance.md).
  std::string maps = "low-distortion";
  // The mesh the morph uses (issue 16): "remeshed" (default), the compatible remesh of the overlay
  // of 4.2.5 at about `vertices` (0: the larger input's vertex count) within `tolerance` of each
  // end's bounding-box diagonal (core/param/remesh.h), or "exact", the overlay itself, exact at both
  // ends. The remesh became the default on 2026-12-20: mid-frames fold far less on it
  // (docs/performance.md).
  struct MetaMeshSpec {
    std::string mesh = "remeshed";
    int vertices = 0;
    double tolerance = 0.002;
    bool operator==(const MetaMeshSpec&) const = default;
  } meta_mesh;
  // Sections filled by later stages (skeletons, keyframes, interpolation settings); kept verbatim so
  // that a project round-trips even when this build does not interpret them yet.
  nlohmann::json skeleton, keyframes, interpolation;

  MeshSpec& mesh(Side s) { return s == Side::kSource ? source : target; }
  const MeshSpec& mesh(Side s) const { return s == Side::kSource ? source : target; }
  bool operator==(const Project&) const = default;
};

// The rules of the patch-map and meta-mesh settings (`maps`, `meta_mesh`), as a message naming the
// setting, or nothing if they hold. The project reader and SetMetaMeshSettingsCommand share them.
std::optional<std::string> maps_problem(const std::string& maps);
std::optional<std::string> meta_mesh_problem(const Project::MetaMeshSpec& spec);
// The rule of a placement (a unit rotation quaternion, a finite scale in [1e-9, 1e9], a finite
// translation), as a message, or nothing if it holds. The reader and SetPlacementCommand share it.
std::optional<std::string> placement_problem(const Placement& placement);

inline constexpr int kProjectVersion = 1;

// JSON conversion. Parsing throws mm::Error naming the file and the JSON path of the problem, e.g.
// "demo.mmproj: source.decomposition[2].normal: expected an array of 3 numbers".
nlohmann::json project_to_json(const Project& project);
Project project_from_json(const nlohmann::json& json, const std::string& file_name);
// Reads and parses a project file (no mesh loading).
Project read_project_file(const std::filesystem::path& path);
// The JSON text exactly as save writes it (stable key order, 2-space indent, trailing newline).
std::string project_text(const Project& project);

nlohmann::json edit_to_json(const DecompositionEdit& edit);
// {"rotation": [w, x, y, z], "scale": s, "translation": [x, y, z]}, as the project file writes it.
nlohmann::json placement_to_json(const Placement& placement);
// A one-line description of an edit for messages and the undo menu.
std::string describe(const DecompositionEdit& edit);

// Writes `text` to `path` atomically: a temporary file beside it, flushed to disk, then renamed over
// the old file, so that a crash leaves either the old or the new file, never a torn one.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

}  // namespace mm
