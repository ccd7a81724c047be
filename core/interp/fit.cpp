#include "core/interp/fit.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

#include "core/base/error.h"

namespace mm {

Similarity best_similarity(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& q,
                           const std::vector<double>& weights) {
  MM_ASSERT(p.size() == q.size() && (weights.empty() || weights.size() == p.size()), "one weight per point pair");
  Similarity out;
  if (p.size() < 3) return out;
  auto weight = [&](size_t i) { return weights.empty() ? 1.0 : weights[i]; };
  double total = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    out.source_centroid += weight(i) * p[i];
    out.target_centroid += weight(i) * q[i];
    total += weight(i);
  }
  if (!(total > 0)) return out;
  out.source_centroid /= total;
  out.target_centroid /= total;
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  double sp = 0, sq = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector3d a = p[i] - out.source_centroid, b = q[i] - out.target_centroid;
    h += weight(i) * a * b.transpose();
    sp += weight(i) * a.squaredNorm();
    sq += weight(i) * b.squaredNorm();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(sp > 0 && sq > 0) || s(1) < 1e-9 * std::sqrt(sp * sq)) return out;
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  out.rotation = svd.matrixV() * d * svd.matrixU().transpose();
  out.scale = std::sqrt(sq / sp);
  out.spans_plane = true;
  return out;
}

}  // namespace mm
