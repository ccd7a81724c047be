#include "core/interp/binding.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/base/error.h"

namespace mm {

BoneRows bone_rows(const BonePose& pose, std::span<const double> partition, SegmentRow* rows) {
  const size_t m = pose.frames.size();
  MM_ASSERT(partition.size() == m + 1, "a partition of ", partition.size(), " ratios for ", m, " segments");
  for (size_t j = 0; j < m; ++j) {
    rows[j].origin = pose.points[j];
    rows[j].frame = pose.frames[j];
    rows[j].rotation = Eigen::Quaterniond(pose.frames[j]).normalized();
    rows[j].start = pose.cumulative[j];
    rows[j].length = pose.cumulative[j + 1] - pose.cumulative[j];
  }
  return {rows, static_cast<int>(m), pose.length(), partition.data()};
}

BoneRows bone_rows(const BonePose& pose, std::span<const double> partition, std::vector<SegmentRow>& rows) {
  rows.resize(pose.frames.size());
  return bone_rows(pose, partition, rows.data());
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

double nearest_ratio(const BoneRows& bone, const Eigen::Vector3d& x) {
  MM_ASSERT(bone.length > 0, "the nearest skeletal point of a bone without length");
  double best = std::numeric_limits<double>::infinity(), ratio = 0;
  for (int s = 0; s < bone.count; ++s) {
    const SegmentRow& row = bone.rows[s];
    const double d = std::clamp((x - row.origin).dot(row.frame.col(0)), 0.0, row.length);
    const double dist2 = (x - (row.origin + d * row.frame.col(0))).squaredNorm();
    if (dist2 < best) {
      best = dist2;
      ratio = std::clamp((row.start + d) / bone.length, 0.0, 1.0);
    }
  }
  return ratio;
}

BindingParameters bind_single(const BoneRows& bone, const Eigen::Vector3d& x, double ratio, double toward) {
  BindingParameters p;
  p.ratio = ratio;
  const SegmentLocation at = locate(bone, ratio, toward < ratio - 1e-12);
  p.local = bone.rows[at.segment].frame.transpose() * (x - origin_at(bone, at));
  return p;
}

DoubleBindingParameters bind_double(const BoneRows& bone, const Eigen::Vector3d& x, double ratio, double toward) {
  DoubleBindingParameters p;
  p.primary = bind_single(bone, x, ratio, toward);
  const SegmentLocation at = locate(bone, ratio, toward < ratio - 1e-12);
  const int s = secondary_segment(bone, at);
  if (s < 0) {
    p.secondary = p.primary;
    return p;
  }
  // Step 4: the skeletal point of the secondary segment nearest to x; Step 5: local coordinates in
  // the secondary segment's frame moved to that point (Alg 5.4 Step 6 rebuilds exactly this frame).
  p.secondary.ratio = bone.length > 0 ? nearest_ratio_on(bone, s, x) : ratio;
  const SegmentLocation at2 = locate(bone, p.secondary.ratio);
  p.secondary.local = bone.rows[s].frame.transpose() * (x - origin_at(bone, at2));
  return p;
}

BindingParameters bind_single(const BoneRows& bone, const Eigen::Vector3d& x) {
  const double r = nearest_ratio(bone, x);
  return bind_single(bone, x, r, r);
}

DoubleBindingParameters bind_double(const BoneRows& bone, const Eigen::Vector3d& x) {
  const double r = nearest_ratio(bone, x);
  return bind_double(bone, x, r, r);
}

BindingParameters bind_smooth(const BoneRows& bone, const Eigen::Vector3d& x, double ratio) {
  const SegmentLocation at = locate(bone, ratio);
  return {ratio, smooth_frame(bone, at).transpose() * (x - origin_at(bone, at))};
}

BindingParameters bind_smooth(const BoneRows& bone, const Eigen::Vector3d& x) {
  return bind_smooth(bone, x, nearest_ratio(bone, x));
}

std::vector<KeyBinding> bind_keys(std::span<const BoneRows> bones, std::span<const Eigen::Vector3d> x, BindingKind kind) {
  const size_t n = bones.size();
  MM_ASSERT(n >= 2 && x.size() == n, "binding keys: ", n, " bones for ", x.size(), " positions");
  std::vector<double> ratio(n, 0.0);
  std::vector<char> known(n, 0);
  for (size_t i = 0; i < n; ++i)
    if (bones[i].length > 0) {
      ratio[i] = nearest_ratio(bones[i], x[i]);
      known[i] = 1;
    }
  for (size_t i = 0; i < n; ++i) {
    if (known[i]) continue;
    for (size_t k = 1; k < n; ++k) {
      if (i >= k && known[i - k]) {
        ratio[i] = ratio[i - k];
        break;
      }
      if (i + k < n && known[i + k]) {
        ratio[i] = ratio[i + k];
        break;
      }
    }
  }
  auto bind = [&](size_t i, double toward) {
    if (kind == BindingKind::kDouble) return bind_double(bones[i], x[i], ratio[i], toward);
    const auto p = kind == BindingKind::kSmooth ? bind_smooth(bones[i], x[i], ratio[i]) : bind_single(bones[i], x[i], ratio[i], toward);
    return DoubleBindingParameters{p, p};
  };
  std::vector<KeyBinding> keys(n);
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) keys[i].before = bind(i, ratio[i - 1]);
    if (i + 1 < n) keys[i].after = bind(i, ratio[i + 1]);
  }
  return keys;
}

}  // namespace mm
