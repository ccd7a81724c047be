#include "core/skeleton/bone.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/base/error.h"

namespace mm {

double Bone::length() const {
  double l = 0;
  for (size_t i = 0; i + 1 < points.size(); ++i) l += segment_length(i);
  return l;
}

std::vector<double> Bone::ratios() const {
  const size_t m = segments();
  std::vector<double> r(points.size(), 0.0);
  if (m == 0) return r;
  const double total = length();
  if (!(total > 0)) {
    for (size_t i = 0; i <= m; ++i) r[i] = static_cast<double>(i) / static_cast<double>(m);
    return r;
  }
  double acc = 0;
  for (size_t i = 0; i < m; ++i) {
    acc += segment_length(i);
    r[i + 1] = acc / total;
  }
  r[m] = 1.0;
  return r;
}

Eigen::Vector3d Bone::point_at(double ratio) const {
  MM_ASSERT(points.size() >= 2, "a bone has two skeletal vertices");
  const auto r = ratios();
  ratio = std::clamp(ratio, 0.0, 1.0);
  if (ratio <= 0) return points.front();
  if (ratio >= 1) return points.back();
  size_t i = static_cast<size_t>(std::upper_bound(r.begin(), r.end(), ratio) - r.begin());
  i = std::clamp<size_t>(i, 1, r.size() - 1) - 1;
  const double span = r[i + 1] - r[i];
  const double u = span > 0 ? (ratio - r[i]) / span : 0.0;
  return (1.0 - u) * points[i] + u * points[i + 1];
}

NearestSkeletalPoint nearest_point_on_segment(const Bone& bone, size_t segment, const Eigen::Vector3d& p) {
  MM_ASSERT(segment < bone.segments(), "segment ", segment, " of a bone with ", bone.segments());
  const Eigen::Vector3d a = bone.points[segment], b = bone.points[segment + 1];
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  NearestSkeletalPoint n;
  n.segment = segment;
  double u = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  n.fraction = u;
  n.distance = u * std::sqrt(len2);
  n.point = a + u * ab;
  const double total = bone.length();
  if (total > 0) {
    double before = 0;
    for (size_t j = 0; j < segment; ++j) before += bone.segment_length(j);
    n.ratio = std::clamp((before + n.distance) / total, 0.0, 1.0);
  } else {
    n.ratio = (static_cast<double>(segment) + u) / static_cast<double>(bone.segments());
  }
  return n;
}

NearestSkeletalPoint nearest_skeletal_point(const Bone& bone, const Eigen::Vector3d& p) {
  MM_ASSERT(bone.points.size() >= 2, "a bone has two skeletal vertices");
  NearestSkeletalPoint best;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (size_t s = 0; s < bone.segments(); ++s) {
    const auto n = nearest_point_on_segment(bone, s, p);
    const double d2 = (p - n.point).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = n;
    }
  }
  return best;
}

void check_bone(const Bone& bone, const std::string& what) {
  if (bone.points.size() < 2)
    throw Error(cat(what, ": a bone needs at least two skeletal vertices (it has ", bone.points.size(), ")"));
  for (size_t i = 0; i < bone.points.size(); ++i)
    if (!bone.points[i].allFinite()) throw Error(cat(what, ": skeletal vertex ", i, " is not a finite point"));
}

Bone apply_bone_edit(const Bone& bone, const BoneEdit& edit) {
  Bone out = bone;
  const size_t n = bone.points.size();
  std::visit(
      [&](const auto& e) {
        using T = std::decay_t<decltype(e)>;
        if constexpr (std::is_same_v<T, MoveSkeletalVertex>) {
          if (e.index >= n) throw Error(cat("no skeletal vertex ", e.index, "; the bone has vertices 0 to ", n - 1));
          if (!e.position.allFinite()) throw Error("a skeletal vertex must be a finite point");
          out.points[e.index] = e.position;
        } else if constexpr (std::is_same_v<T, InsertSkeletalVertex>) {
          if (e.index > n) throw Error(cat("cannot insert before skeletal vertex ", e.index, "; use 0 to ", n));
          if (!e.position.allFinite()) throw Error("a skeletal vertex must be a finite point");
          out.points.insert(out.points.begin() + static_cast<long>(e.index), e.position);
        } else if constexpr (std::is_same_v<T, DeleteSkeletalVertex>) {
          if (e.index >= n) throw Error(cat("no skeletal vertex ", e.index, "; the bone has vertices 0 to ", n - 1));
          if (n <= 2) throw Error("a bone keeps at least two skeletal vertices; move this one instead");
          out.points.erase(out.points.begin() + static_cast<long>(e.index));
        } else if constexpr (std::is_same_v<T, ReverseBone>) {
          std::reverse(out.points.begin(), out.points.end());
        } else {
          out.points = e.points;
        }
      },
      edit);
  check_bone(out, "the edited bone");
  return out;
}

std::string describe(const BoneEdit& edit) {
  return std::visit(
      [](const auto& e) -> std::string {
        using T = std::decay_t<decltype(e)>;
        if constexpr (std::is_same_v<T, MoveSkeletalVertex>) {
          return cat("move skeletal vertex ", e.index);
        } else if constexpr (std::is_same_v<T, InsertSkeletalVertex>) {
          return cat("insert a skeletal vertex at ", e.index);
        } else if constexpr (std::is_same_v<T, DeleteSkeletalVertex>) {
          return cat("delete skeletal vertex ", e.index);
        } else if constexpr (std::is_same_v<T, ReverseBone>) {
          return "reverse bone";
        } else {
          return "set bone";
        }
      },
      edit);
}

}  // namespace mm
