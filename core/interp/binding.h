// Vertex binding (thesis 5.4.2, 5.4.3): a vertex's position relative to a meta-bone, as the relative
// length `ratio` of its skeletal point along the bone and its local coordinates in the frame at that
// point, and back.
//
// Single binding (Algorithms 5.1, 5.2): the skeletal point p is the point of the bone nearest to the
// vertex; the frame at p is the frame of p's segment translated along the segment's X axis; at an
// intermediate frame the ratio and the local coordinates are interpolated and the vertex is placed
// from the bone's pose at that frame.
// Double binding (Algorithms 5.3, 5.4): a second binding to the secondary segment, the segment before
// the primary one when p lies on the first half of it and the one after when on the second half (the
// second or second-last for the first and last segments); the two placements are blended with Step 8's
// weight, 0.5 at a joint, 1 at the middle of a segment and on the outer halves of the end segments.
//
// A bone of zero length (a null-bone, or any bone at a frame where it has shrunk to a point) has no
// nearest point: there the caller supplies the ratio (the vertex's ratio at the other end frame), and
// the segment holding it is found from the bone's relative-length partition (MetaBone::ratios).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <optional>
#include <span>
#include <vector>

#include "core/skeleton/morph.h"

// Forced inlining for the per-vertex placement functions: out of line, or inlined only in part, their
// locations come back through the stack and the reload stalls on store forwarding, which cost frame
// evaluation a third of its time.
#if defined(__GNUC__)
#define MM_VERTEX_INLINE inline __attribute__((always_inline))
#else
#define MM_VERTEX_INLINE inline
#endif

namespace mm {

struct BindingParameters {
  double ratio = 0;                                   // relative length of the skeletal point, in [0, 1]
  Eigen::Vector3d local = Eigen::Vector3d::Zero();    // local coordinates (X along the segment)
};
struct DoubleBindingParameters {
  BindingParameters primary, secondary;
};

// One segment of a bone pose, flattened for per-vertex evaluation.
struct SegmentRow {
  Eigen::Vector3d origin;  // starting skeletal vertex
  Eigen::Matrix3d frame;   // columns X (along the segment), Y, Z
  double start = 0;        // arc length of `origin` along the bone
  double length = 0;
};
// A bone pose as rows; `partition` is the relative-length partition used where the bone has no length.
struct BoneRows {
  const SegmentRow* rows = nullptr;
  int count = 0;
  double length = 0;
  const double* partition = nullptr;  // count + 1 entries
};

// Where a relative length falls on a bone: segment, distance from its start, fraction of it. At a
// joint the later segment is taken (distance 0), or with `earlier` the segment ending there.
struct SegmentLocation {
  int segment = 0;
  double distance = 0;
  double fraction = 0;
};
MM_VERTEX_INLINE SegmentLocation locate(const BoneRows& bone, double ratio, bool earlier = false) {
  SegmentLocation at;
  const int m = bone.count;
  if (bone.length > 0) {
    // Within a relative 1e-12 of a joint the ratio is at the joint (the same skeletal point reached
    // through either segment's arithmetic).
    const double s = ratio * bone.length, tol = 1e-12 * bone.length;
    int j = 0;
    if (earlier)
      while (j < m - 1 && bone.rows[j + 1].start < s - tol) ++j;
    else
      while (j < m - 1 && bone.rows[j + 1].start <= s + tol) ++j;
    at.segment = j;
    at.distance = s - bone.rows[j].start;
    at.fraction = bone.rows[j].length > 0 ? at.distance / bone.rows[j].length : 0.0;
    return at;
  }
  int j = 0;
  if (earlier)
    while (j < m - 1 && bone.partition[j + 1] < ratio - 1e-12) ++j;
  else
    while (j < m - 1 && bone.partition[j + 1] <= ratio + 1e-12) ++j;
  at.segment = j;
  const double span = bone.partition[j + 1] - bone.partition[j];
  at.fraction = span > 0 ? std::clamp((ratio - bone.partition[j]) / span, 0.0, 1.0) : 0.0;
  return at;
}

// Alg 5.3 Step 3 / Alg 5.4 Step 5: the secondary segment of a primary location (-1 for a bone of one
// segment).
MM_VERTEX_INLINE int secondary_segment(const BoneRows& bone, const SegmentLocation& at) {
  if (bone.count < 2) return -1;
  if (at.segment == 0) return 1;
  if (at.segment == bone.count - 1) return bone.count - 2;
  return at.fraction < 0.5 ? at.segment - 1 : at.segment + 1;
}
// Alg 5.4 Step 8: the weight of the primary placement.
MM_VERTEX_INLINE double primary_weight(const BoneRows& bone, const SegmentLocation& at) {
  if (at.fraction <= 0.5 && at.segment != 0) return 0.5 + at.fraction;
  if (at.fraction > 0.5 && at.segment != bone.count - 1) return 1.5 - at.fraction;
  return 1.0;
}

// Alg 5.2 Steps 3-5: the world position from binding parameters; `at`, if given, receives the
// primary location.
// `earlier`: at a joint, use the segment ending there (as bind_single does toward a smaller ratio).
MM_VERTEX_INLINE Eigen::Vector3d place_single(const BoneRows& bone, const BindingParameters& p, SegmentLocation* at = nullptr,
                                    bool earlier = false) {
  const SegmentLocation loc = locate(bone, p.ratio, earlier);
  if (at) *at = loc;
  const SegmentRow& row = bone.rows[loc.segment];
  // (Not p.local + Vector3d(distance, 0, 0): that temporary goes through memory, and reading it back
  // as a packet stalls.)
  Eigen::Vector3d local = p.local;
  local.x() += loc.distance;
  return row.origin + row.frame * local;
}

// Alg 5.4 Steps 2, 5-9.
MM_VERTEX_INLINE Eigen::Vector3d place_double(const BoneRows& bone, const DoubleBindingParameters& p, bool earlier = false) {
  SegmentLocation at;
  const Eigen::Vector3d x = place_single(bone, p.primary, &at, earlier);
  const double w = primary_weight(bone, at);
  if (w >= 1.0) return x;
  const int s = secondary_segment(bone, at);
  // Step 6: the frame of the secondary segment, moved to the skeletal point of ratio'.
  const SegmentLocation at2 = locate(bone, p.secondary.ratio);
  const SegmentRow& row2 = bone.rows[at2.segment];
  const Eigen::Vector3d origin = row2.origin + at2.distance * row2.frame.col(0);
  const Eigen::Vector3d x2 = origin + bone.rows[s].frame * p.secondary.local;
  return w * x + (1.0 - w) * x2;
}

// Flattens a bone pose into rows (reusing `rows`).
BoneRows bone_rows(const BonePose& pose, std::span<const double> partition, std::vector<SegmentRow>& rows);

// Alg 5.1 Step 1: the relative length of the skeletal point nearest to x (ties to the earlier
// segment). The bone must have length.
double nearest_ratio(const BoneRows& bone, const Eigen::Vector3d& x);

// Alg 5.1 Steps 2-3 at one frame: the local coordinates of x at the skeletal point of relative length
// `ratio`, in the frame that placement uses for the ratios next to it: those toward `toward` (the
// vertex's ratio at the neighbouring keyframe). This matters where the skeletal point is a joint (every
// vertex in the wedge outside a bend projects onto the joint): placement at the frames next to this
// one uses the segment on the side the ratio comes from, and the local coordinates must be in that
// segment's frame, or the vertex jumps.
BindingParameters bind_single(const BoneRows& bone, const Eigen::Vector3d& x, double ratio, double toward);
// Alg 5.3 Steps 1-5 at one frame, likewise; the secondary binding's ratio is its nearest point on the
// secondary segment (the primary ratio where the bone has no length).
DoubleBindingParameters bind_double(const BoneRows& bone, const Eigen::Vector3d& x, double ratio, double toward);
// The binding at one frame with the nearest ratio (bones with length).
BindingParameters bind_single(const BoneRows& bone, const Eigen::Vector3d& x);
DoubleBindingParameters bind_double(const BoneRows& bone, const Eigen::Vector3d& x);

// The bindings of one vertex at a sequence of keyframes (frames 0 and 1 and any vertex keyframes in
// between): x[i] on bone pose bones[i]. Per key, the parameters for the interval before it (`before`,
// toward the previous key) and after it (`after`). A key where the bone has no length takes the ratio
// of the nearest key (earlier first) where it has.
struct KeyBinding {
  DoubleBindingParameters before, after;
};
std::vector<KeyBinding> bind_keys(std::span<const BoneRows> bones, std::span<const Eigen::Vector3d> x, bool twice);

// Linear interpolation of binding parameters (Alg 5.2 Step 2, Alg 5.4 Steps 1, 4), exact at u = 0, 1.
MM_VERTEX_INLINE BindingParameters lerp(const BindingParameters& a, const BindingParameters& b, double u) {
  return {(1.0 - u) * a.ratio + u * b.ratio, (1.0 - u) * a.local + u * b.local};
}
MM_VERTEX_INLINE DoubleBindingParameters lerp(const DoubleBindingParameters& a, const DoubleBindingParameters& b, double u) {
  return {lerp(a.primary, b.primary, u), lerp(a.secondary, b.secondary, u)};
}

}  // namespace mm
