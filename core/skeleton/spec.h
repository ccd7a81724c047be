// What the user specified about skeletons and trajectories (thesis 5.2, 5.5): typed views of the
// project file's `skeleton` and `keyframes` sections. The Project keeps these sections as JSON (so a
// project round-trips byte for byte and files written before this module existed still load); these
// functions read them, with errors naming the JSON path, and write them back.
//
//   "skeleton": {
//     "bones": {"source": {"left": [[-0.5, 2.5, 0], [-1.5, 2.5, 0]]},   // user-edited bones by
//               "target": {}},                                           // component name; all
//                                                                        // others are automatic
//     "anchor": {"source": ["left"], "target": ["left"]},   // optional anchor meta-bone (5.2)
//     "traversal": "breadth-first"}                         // or "depth-first"
//   "keyframes": {
//     "bones": [{"frame": 0.5, "bone": {"source": ["left"], "target": ["left"]},
//                "translation": [x, y, z], "rotation": [w, x, y, z],
//                "segments": [{"rotation": [w, x, y, z], "length": 1.2}, ...]}],
//     "vertices": [{"frame": 0.5, "side": "source", "vertex": 12, "position": [x, y, z]}]}
//
// A bone keyframe sets, at frame f strictly between 0 and 1, some of the meta-bone's parameters
// relative to its reference bone (docs/interpolation.md): `translation` from the reference bone's
// last skeletal vertex to this bone's first, in the reference's last segment frame; `rotation` of
// this bone's first segment frame relative to that frame; `segments` the rotation of each segment
// frame relative to the previous one (the first: identity) and each segment's length. For the anchor
// bone, translation and rotation are in world coordinates. Each parameter present adds a key to that
// parameter's track only. A vertex keyframe is the position of a meta-mesh vertex at frame f,
// named by the original vertex (0-based file index) of one side that the meta-vertex coincides with.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/base/side.h"
#include "core/skeleton/bone.h"

namespace mm {

struct Project;

// A meta-bone named by the components of its correspondence node in G_st (thesis 5.3.1): the source
// and target component names, each sorted; an empty side is the null component.
struct BoneRef {
  std::vector<std::string> source, target;
  bool operator==(const BoneRef&) const = default;
};
// "left|left", "central|-" (for messages, OBJ group names and the CLI).
std::string describe(const BoneRef& ref);

enum class TraversalOrder { kBreadthFirst, kDepthFirst };

struct SkeletonSpec {
  // User-edited bones by component name, indexed by side_index(Side). Components not listed have
  // their automatic bone.
  std::array<std::map<std::string, Bone>, 2> bones;
  std::optional<BoneRef> anchor;  // none: chosen automatically (docs/interpolation.md)
  TraversalOrder traversal = TraversalOrder::kBreadthFirst;
  bool operator==(const SkeletonSpec&) const = default;
};

struct SegmentKey {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  double length = 0;
};

struct BoneKeyframe {
  double frame = 0.5;  // in (0, 1)
  BoneRef bone;
  std::optional<Eigen::Vector3d> translation;
  std::optional<Eigen::Quaterniond> rotation;
  std::optional<std::vector<SegmentKey>> segments;
};

struct VertexKeyframe {
  double frame = 0.5;  // in (0, 1)
  Side side = Side::kSource;
  int vertex = 0;  // 0-based file index of a vertex of that side's mesh
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

struct KeyframeSpec {
  std::vector<BoneKeyframe> bones;       // at most one per (bone, frame)
  std::vector<VertexKeyframe> vertices;  // at most one per (side, vertex, frame)
  bool empty() const { return bones.empty() && vertices.empty(); }
};
bool operator==(const SegmentKey& a, const SegmentKey& b);
bool operator==(const BoneKeyframe& a, const BoneKeyframe& b);
bool operator==(const VertexKeyframe& a, const VertexKeyframe& b);
bool operator==(const KeyframeSpec& a, const KeyframeSpec& b);

// Reading (throwing mm::Error "<file>: skeleton.bones.source.left[1]: ..." for malformed input;
// null JSON means nothing specified) and writing (null when nothing is specified).
SkeletonSpec skeleton_spec_from_json(const nlohmann::json& section, const std::string& file);
nlohmann::json skeleton_spec_to_json(const SkeletonSpec& spec);
KeyframeSpec keyframe_spec_from_json(const nlohmann::json& section, const std::string& file);
nlohmann::json keyframe_spec_to_json(const KeyframeSpec& spec);

// The typed views of a project's sections; `file` names the project in messages.
SkeletonSpec skeleton_spec(const Project& project, const std::string& file = "project");
KeyframeSpec keyframe_spec(const Project& project, const std::string& file = "project");

// Index of the keyframe of `bone` at `frame` (exact match), if any.
std::optional<size_t> find_bone_keyframe(const KeyframeSpec& spec, const BoneRef& bone, double frame);
std::optional<size_t> find_vertex_keyframe(const KeyframeSpec& spec, Side side, int vertex, double frame);

}  // namespace mm
