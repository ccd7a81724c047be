#include "core/interp/binding.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/base/error.h"

namespace mm {

SegmentLocation locate(const BoneRows& bone, double ratio) {
  SegmentLocation at;
  const int m = bone.count;
  if (bone.length > 0) {
    const double s = ratio * bone.length;
    int j = 0;
    while (j < m - 1 && bone.rows[j + 1].start <= s) ++j;
    at.segment = j;
    at.distance = s - bone.rows[j].start;
    at.fraction = bone.rows[j].length > 0 ? at.distance / bone.rows[j].length : 0.0;
    return at;
  }
  int j = 0;
  while (j < m - 1 && bone.partition[j + 1] <= ratio) ++j;
  at.segment = j;
  const double span = bone.partition[j + 1] - bone.partition[j];
  at.fraction = span > 0 ? std::clamp((ratio - bone.partition[j]) / span, 0.0, 1.0) : 0.0;
  return at;
}

BoneRows bone_rows(const BonePose& pose, std::span<const double> partition, std::vector<SegmentRow>& rows) {
  const size_t m = pose.frames.size();
  MM_ASSERT(partition.size() == m + 1, "a partition of ", partition.size(), " ratios for ", m, " segments");
  rows.resize(m);
  for (size_t j = 0; j < m; ++j) {
    rows[j].origin = pose.points[j];
    rows[j].frame = pose.frames[j];
    rows[j].start = pose.cumulative[j];
    rows[j].length = pose.cumulative[j + 1] - pose.cumulative[j];
  }
  return {rows.data(), static_cast<int>(m), pose.length(), partition.data()};
}

namespace {

Eigen::Vector3d origin_at(const BoneRows& bone, const SegmentLocation& at) {
  const SegmentRow& row = bone.rows[at.segment];
  return row.origin + at.distance * row.frame.col(0);
}

// The relative length of the point of segment `s` nearest to x.
double nearest_ratio_on(const BoneRows& bone, int s, const Eigen::Vector3d& x) {
  const SegmentRow& row = bone.rows[s];
  const double d = std::clamp((x - row.origin).dot(row.frame.col(0)), 0.0, row.length);
  return std::clamp((row.start + d) / bone.length, 0.0, 1.0);
}

}  // namespace

BindingParameters bind_single(const BoneRows& bone, const Eigen::Vector3d& x, double ratio_if_no_length) {
  BindingParameters p;
  if (bone.length > 0) {
    // Step 1: the nearest skeletal point (ties to the earlier segment).
    double best = std::numeric_limits<double>::infinity();
    for (int s = 0; s < bone.count; ++s) {
      const SegmentRow& row = bone.rows[s];
      const double d = std::clamp((x - row.origin).dot(row.frame.col(0)), 0.0, row.length);
      const double dist2 = (x - (row.origin + d * row.frame.col(0))).squaredNorm();
      if (dist2 < best) {
        best = dist2;
        p.ratio = std::clamp((row.start + d) / bone.length, 0.0, 1.0);
      }
    }
  } else {
    p.ratio = ratio_if_no_length;
  }
  // Steps 2-3 in the frame that placement will use at this ratio, so that binding and placement
  // are inverse to each other also where the skeletal point is a joint.
  const SegmentLocation at = locate(bone, p.ratio);
  p.local = bone.rows[at.segment].frame.transpose() * (x - origin_at(bone, at));
  return p;
}

DoubleBindingParameters bind_double(const BoneRows& bone, const Eigen::Vector3d& x, const DoubleBindingParameters& if_no_length) {
  DoubleBindingParameters p;
  p.primary = bind_single(bone, x, if_no_length.primary.ratio);
  const SegmentLocation at = locate(bone, p.primary.ratio);
  const int s = secondary_segment(bone, at);
  if (s < 0) {
    p.secondary = p.primary;
    return p;
  }
  // Step 4: the skeletal point of the secondary segment nearest to x; Step 5: local coordinates in
  // the secondary segment's frame moved to that point (Alg 5.4 Step 6 rebuilds exactly this frame).
  p.secondary.ratio = bone.length > 0 ? nearest_ratio_on(bone, s, x) : if_no_length.secondary.ratio;
  const SegmentLocation at2 = locate(bone, p.secondary.ratio);
  p.secondary.local = bone.rows[s].frame.transpose() * (x - origin_at(bone, at2));
  return p;
}

}  // namespace mm
