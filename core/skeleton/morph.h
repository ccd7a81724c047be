// The skeleton morph (thesis 5.2 "Bone Parameterization", 5.3.2 "Skeleton Transformation", 5.5):
// the meta-skeleton is described by the moving local frame's parameters (translations, rotations,
// segment lengths) at frames 0 and 1 and at the user's keyframes, and a frame f in between is the
// pose rebuilt from the interpolated parameters. A bone that swings keeps its length, unlike
// interpolated positions.
//
// Moving local frame. Each bone segment has a frame (columns X, Y, Z) whose X axis runs along the
// segment from its starting skeletal vertex. The anchor bone's first frame is placed in the world;
// along a bone each segment's frame is the previous one turned by the minimum rotation that takes its
// X axis onto the new segment; a bone's first frame is its reference bone's last frame turned the same
// way. Per bone, relative to its reference bone (BoneParameters):
//   translation  from the reference's last skeletal vertex to this bone's first one, in the
//                reference's last segment frame (for the anchor: the world position of the anchor point)
//   rotation     this bone's first segment frame relative to the reference's last (anchor: world)
//   segment_rotations[j]  frame j relative to frame j-1 (j >= 1; [0] is the identity)
//   lengths[j]   length of segment j
// A segment of zero length (a null-bone, a repeated skeletal vertex) has no direction of its own: its
// rotation is taken from the other end frame where the segment has length there, else the identity, so
// that a growing bone grows in place along the direction it will have.
//
// The anchor's first frame: X along its first segment; at frame 0 the minimum rotation from the
// world X axis, at frame 1 that frame turned by the minimum rotation between the anchor's first
// segments at the two ends (so the anchor does not roll about itself unless the frame evaluator
// fits a roll to the vertex correspondence, see parameterize's `end_rolls`).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <span>
#include <string>
#include <vector>

#include "core/skeleton/curves.h"
#include "core/skeleton/meta_skeleton.h"
#include "core/skeleton/spec.h"

namespace mm {

struct BoneParameters {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  std::vector<Eigen::Quaterniond> segment_rotations;  // one per segment; [0] is the identity
  std::vector<double> lengths;                        // one per segment
};
using SkeletonParameters = std::vector<BoneParameters>;  // indexed like MetaSkeleton::bones

// A rebuilt pose of every meta-bone.
struct BonePose {
  std::vector<Eigen::Vector3d> points;  // skeletal vertices
  std::vector<Eigen::Matrix3d> frames;  // per segment: columns X (along the segment), Y, Z
  std::vector<double> cumulative;       // arc length at each skeletal vertex; back() is the length
  Eigen::Quaterniond last_rotation = Eigen::Quaterniond::Identity();  // frames.back() as a quaternion
  double length() const { return cumulative.empty() ? 0.0 : cumulative.back(); }
  // Its first segment has a direction of its own (positive length).
  bool has_direction() const { return cumulative.size() > 1 && cumulative[1] > 0; }
};
struct SkeletonPose {
  std::vector<BonePose> bones;
};

// Parameters of the meta-skeleton at frame 0 (index 0) and frame 1 (index 1), computed for both ends in
// lockstep so that zero-length segments can borrow their rotation from the other end. `end_rolls`
// (empty, or one angle per bone, radians) turns each bone's frames at frame 1 about the bone's own
// first segment (its X axis) before its segments and the bones measured from it are parameterised:
// the roll that minimum-rotation frames leave undetermined, fitted to the vertex correspondence by the
// frame evaluator (docs/interpolation.md).
std::array<SkeletonParameters, 2> parameterize(const MetaSkeleton& skeleton, std::span<const double> end_rolls = {});

// The moving-frame traversal: rebuilds the pose of every bone from parameters. `out` is reused
// (no allocation once sized).
void build_pose(const Traversal& traversal, const SkeletonParameters& parameters, SkeletonPose& out);

struct SkeletonMorphOptions {
  CurveKind translation = CurveKind::kLinear;  // translations and lengths: linear or spline
  CurveKind rotation = CurveKind::kLinear;     // rotations: SLERP or the quaternion spline
};

// Precomputes the parameter tracks of a meta-skeleton (frames 0 and 1 and the keyframes); evaluates a
// pose per frame. warnings() starts with the meta-skeleton's own (MetaSkeleton::warnings). Keyframes naming a meta-bone that G_st no longer has, or giving a segment list of the
// wrong length, are ignored with a warning; a meta-bone whose first segment turns by more than
// kLargeTurnDegrees between the ends is named in a warning (issue 17). At a keyframe's frame the
// keyed parameters are reproduced exactly, and at frames 0 and 1 the source and target skeletons (up
// to rounding).
inline constexpr double kLargeTurnDegrees = 120;

class SkeletonMorph {
 public:
  SkeletonMorph(MetaSkeleton skeleton, const KeyframeSpec& keyframes, SkeletonMorphOptions options = {},
                std::vector<double> end_rolls = {});
  // The same morph with other rolls at frame 1 (see parameterize).
  SkeletonMorph with_end_rolls(std::vector<double> end_rolls) const;
  // The same morph (options, rolls) through other keyframes: the editor's preview of a keyframe
  // being dragged.
  SkeletonMorph with_keyframes(const KeyframeSpec& keyframes) const;
  const std::vector<double>& end_rolls() const { return end_rolls_; }
  const KeyframeSpec& keyframes() const { return keyframes_; }

  const MetaSkeleton& skeleton() const { return skeleton_; }
  const std::vector<std::string>& warnings() const { return warnings_; }
  size_t bone_count() const { return skeleton_.bones.size(); }

  // All bones at frame f in [0, 1].
  SkeletonParameters parameters(double f) const;
  void pose(double f, SkeletonPose& out) const;
  // Bone b at its own frame frames[b] (per-component time warps); one frame per bone.
  void parameters(std::span<const double> frames, SkeletonParameters& out) const;
  void pose(std::span<const double> frames, SkeletonPose& out) const;

  // Keyframe helpers for the editor (5.5): a keyframe of bone `bone` at frame f that turns it, and
  // everything measured from it, by the world rotation `rotation` about its first skeletal vertex; that
  // moves it by the world offset `offset`; and one that fixes all its parameters as they are at f.
  BoneKeyframe rotate_key(int bone, double f, const Eigen::Quaterniond& rotation) const;
  BoneKeyframe move_key(int bone, double f, const Eigen::Vector3d& offset) const;
  BoneKeyframe pose_key(int bone, double f) const;

 private:
  struct Track {
    VectorCurve translation;
    RotationCurve rotation;
    std::vector<RotationCurve> segment_rotations;
    std::vector<ScalarCurve> lengths;
  };
  void evaluate_bone(int b, double f, BoneParameters& out) const;

  MetaSkeleton skeleton_;
  KeyframeSpec keyframes_;
  SkeletonMorphOptions options_;
  std::vector<double> end_rolls_;
  std::vector<Track> tracks_;
  std::vector<std::string> warnings_;
};

}  // namespace mm
