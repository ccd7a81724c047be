// Bones (thesis 5.2, "Bone shape"): a bone is a polyline of skeletal vertices; its bone segments
// join consecutive skeletal vertices, and it is directed from its first skeletal vertex to its last.
// One bone per component; the bones of adjacent components are adjacent but need not touch (Fig 5.3).
//
// Units are those of the mesh. A bone has at least two skeletal vertices; it may have zero length
// (a null-bone, 5.3.1), and a segment may have zero length.
#pragma once

#include <Eigen/Core>
#include <string>
#include <variant>
#include <vector>

namespace mm {

struct Bone {
  std::vector<Eigen::Vector3d> points;  // skeletal vertices, first to last (the bone's direction)

  size_t segments() const { return points.empty() ? 0 : points.size() - 1; }
  double segment_length(size_t i) const { return (points[i + 1] - points[i]).norm(); }
  double length() const;
  // Relative lengths (thesis 5.3.1): ratio(s_i) = sum_{j<=i} length(s_j) / length(b), one per
  // skeletal vertex (0 for the first, 1 for the last). A bone of zero length gets i / segments().
  std::vector<double> ratios() const;
  // The skeletal point at relative length `ratio` in [0, 1] (clamped).
  Eigen::Vector3d point_at(double ratio) const;
  bool operator==(const Bone&) const = default;
};

// The skeletal point of a bone nearest to a point (thesis 5.4.2, Alg 5.1 Step 1): on segment
// `segment`, at distance `distance` from its starting skeletal vertex; `ratio` is its relative
// length along the bone, `fraction` its relative position on the segment (0 on a zero-length
// segment). Ties go to the earlier segment.
struct NearestSkeletalPoint {
  size_t segment = 0;
  double distance = 0;
  double fraction = 0;
  double ratio = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};
NearestSkeletalPoint nearest_skeletal_point(const Bone& bone, const Eigen::Vector3d& p);
// The nearest point on one segment only (Alg 5.3 Step 4).
NearestSkeletalPoint nearest_point_on_segment(const Bone& bone, size_t segment, const Eigen::Vector3d& p);

// Bone editing (the object view's bone tools). Indices are skeletal vertex indices (0-based).
struct MoveSkeletalVertex {
  size_t index = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  bool operator==(const MoveSkeletalVertex&) const = default;
};
// Inserts a skeletal vertex before `index` (index == points.size() appends).
struct InsertSkeletalVertex {
  size_t index = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  bool operator==(const InsertSkeletalVertex&) const = default;
};
// Removes a skeletal vertex; a bone keeps at least two.
struct DeleteSkeletalVertex {
  size_t index = 0;
  bool operator==(const DeleteSkeletalVertex&) const = default;
};
// Reverses the bone's direction.
struct ReverseBone {
  bool operator==(const ReverseBone&) const = default;
};
// Replaces all skeletal vertices.
struct SetBone {
  std::vector<Eigen::Vector3d> points;
  bool operator==(const SetBone&) const = default;
};
using BoneEdit = std::variant<MoveSkeletalVertex, InsertSkeletalVertex, DeleteSkeletalVertex, ReverseBone, SetBone>;

// The bone after `edit`. Throws mm::Error (naming the valid range) for an index out of range, a
// non-finite position, or a result with fewer than two skeletal vertices.
Bone apply_bone_edit(const Bone& bone, const BoneEdit& edit);
std::string describe(const BoneEdit& edit);

// Throws mm::Error unless the bone has at least two skeletal vertices, all finite. `what` names the
// bone in the message.
void check_bone(const Bone& bone, const std::string& what);

}  // namespace mm
