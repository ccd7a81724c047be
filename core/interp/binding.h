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
#include <Eigen/Geometry>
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

// Single and double binding are the thesis's (Algorithms 5.1-5.4). Smooth binding is ours: one
// binding, like single, but to the bone's continuous frame field (smooth_frame below) instead of the
// frame of the segment holding the skeletal point.
enum class BindingKind { kSingle, kDouble, kSmooth };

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
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // `frame` as a unit quaternion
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

// Smooth binding: the frame field along a bone that turns continuously from one segment's frame to
// the next. On the outer halves of the end segments and at the middle of each segment it is that
// segment's frame; from the middle of a segment to the joint it turns halfway towards the next
// segment's frame (normalised linear blend of the quaternions, weight growing linearly with the
// distance from the middle), and on from the joint to the next segment's middle. The skeletal
// point's origin is the point of the polyline. Frame and origin are continuous in the relative
// length, so a vertex whose interpolated ratio crosses a joint between the end frames does not jump
// (with single binding its local coordinates, bound in one segment's frame at an end, are applied in
// the other segment's frame there: the vertex swings by the bend angle), and the two end bindings
// mean the same thing at every frame. The same weights as Alg 5.4 Step 8, applied to the frames
// rather than to two placements.

// The neighbour segment whose frame the field turns towards at `at`, and its weight (-1 and 0 where
// the field is the segment's own frame).
MM_VERTEX_INLINE void smooth_neighbour(const BoneRows& bone, const SegmentLocation& at, int& other, double& w) {
  other = -1;
  w = 0;
  if (at.fraction < 0.5 && at.segment > 0) {
    other = at.segment - 1;
    w = 0.5 - at.fraction;
  } else if (at.fraction > 0.5 && at.segment < bone.count - 1) {
    other = at.segment + 1;
    w = at.fraction - 0.5;
  }
  if (!(w > 0)) other = -1;
}

// The field's rotation at `at` as an unnormalised quaternion (x, y, z, w), and as a matrix.
MM_VERTEX_INLINE Eigen::Vector4d smooth_rotation(const BoneRows& bone, const SegmentLocation& at, int other, double w) {
  const Eigen::Vector4d a = bone.rows[at.segment].rotation.coeffs(), o = bone.rows[other].rotation.coeffs();
  return (1.0 - w) * a + (a.dot(o) < 0 ? -w : w) * o;
}
MM_VERTEX_INLINE Eigen::Matrix3d smooth_frame(const BoneRows& bone, const SegmentLocation& at) {
  int other;
  double w;
  smooth_neighbour(bone, at, other, w);
  if (other < 0) return bone.rows[at.segment].frame;
  const Eigen::Vector4d b = smooth_rotation(bone, at, other, w);
  return Eigen::Quaterniond(b / b.norm()).toRotationMatrix();
}

MM_VERTEX_INLINE Eigen::Vector3d place_smooth(const BoneRows& bone, const BindingParameters& p) {
  const SegmentLocation at = locate(bone, p.ratio);
  const SegmentRow& row = bone.rows[at.segment];
  const Eigen::Vector3d origin = row.origin + at.distance * row.frame.col(0);
  int other;
  double w;
  smooth_neighbour(bone, at, other, w);
  if (other < 0) return origin + row.frame * p.local;
  // The local coordinates turned by the blended quaternion b = (u, s) without normalising it:
  // v' = v + 2 / |b|^2 (s (u x v) + u x (u x v)).
  const Eigen::Vector4d b = smooth_rotation(bone, at, other, w);
  const double ux = b[0], uy = b[1], uz = b[2], s = b[3];
  const double k = 2.0 / (ux * ux + uy * uy + uz * uz + s * s);
  const double vx = p.local.x(), vy = p.local.y(), vz = p.local.z();
  const double tx = uy * vz - uz * vy, ty = uz * vx - ux * vz, tz = ux * vy - uy * vx;
  const double rx = vx + k * (s * tx + uy * tz - uz * ty);
  const double ry = vy + k * (s * ty + uz * tx - ux * tz);
  const double rz = vz + k * (s * tz + ux * ty - uy * tx);
  return Eigen::Vector3d(origin.x() + rx, origin.y() + ry, origin.z() + rz);
}

// Flattens a bone pose into rows (reusing `rows`, or writing `out`, pose.frames.size() rows).
BoneRows bone_rows(const BonePose& pose, std::span<const double> partition, std::vector<SegmentRow>& rows);
BoneRows bone_rows(const BonePose& pose, std::span<const double> partition, SegmentRow* out);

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
// Smooth binding at the skeletal point of relative length `ratio` (no side to choose: the frame field
// is continuous), and at the nearest one.
BindingParameters bind_smooth(const BoneRows& bone, const Eigen::Vector3d& x, double ratio);
BindingParameters bind_smooth(const BoneRows& bone, const Eigen::Vector3d& x);
DoubleBindingParameters bind_double(const BoneRows& bone, const Eigen::Vector3d& x);

// The bindings of one vertex at a sequence of keyframes (frames 0 and 1 and any vertex keyframes in
// between): x[i] on bone pose bones[i]. Per key, the parameters for the interval before it (`before`,
// toward the previous key) and after it (`after`). A key where the bone has no length takes the ratio
// of the nearest key (earlier first) where it has.
struct KeyBinding {
  DoubleBindingParameters before, after;
};
// With single or smooth binding, secondary = primary.
std::vector<KeyBinding> bind_keys(std::span<const BoneRows> bones, std::span<const Eigen::Vector3d> x, BindingKind kind);

// Linear interpolation of binding parameters (Alg 5.2 Step 2, Alg 5.4 Steps 1, 4), exact at u = 0, 1.
MM_VERTEX_INLINE BindingParameters lerp(const BindingParameters& a, const BindingParameters& b, double u) {
  return {(1.0 - u) * a.ratio + u * b.ratio, (1.0 - u) * a.local + u * b.local};
}
MM_VERTEX_INLINE DoubleBindingParameters lerp(const DoubleBindingParameters& a, const DoubleBindingParameters& b, double u) {
  return {lerp(a.primary, b.primary, u), lerp(a.secondary, b.secondary, u)};
}

}  // namespace mm
