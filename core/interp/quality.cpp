#include "core/interp/quality.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>

#include "core/base/error.h"

namespace mm {

namespace {

Eigen::Vector3d normal(const std::array<int, 3>& t, std::span<const Eigen::Vector3d> p) {
  return (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]);
}

int flips(std::span<const std::array<int, 3>> faces, std::span<const Eigen::Vector3d> a, std::span<const Eigen::Vector3d> b) {
  int count = 0;
  for (const auto& t : faces) {
    const Eigen::Vector3d na = normal(t, a), nb = normal(t, b);
    if (na.squaredNorm() > 0 && nb.squaredNorm() > 0 && na.dot(nb) < 0) ++count;
  }
  return count;
}

}  // namespace

double signed_volume(std::span<const std::array<int, 3>> faces, std::span<const Eigen::Vector3d> p) {
  double v = 0;
  for (const auto& t : faces) v += p[t[0]].dot(p[t[1]].cross(p[t[2]]));
  return v / 6.0;
}

int count_flipped(const TriMesh& topology, std::span<const Eigen::Vector3d> a, std::span<const Eigen::Vector3d> b) {
  MM_ASSERT(a.size() == topology.n_vertices() && b.size() == topology.n_vertices(), "positions per vertex");
  const auto faces = triangle_indices(topology);
  return flips(faces, a, b);
}

QualityMeter::QualityMeter(const TriMesh& topology, std::span<const Eigen::Vector3d> source,
                           std::span<const Eigen::Vector3d> target)
    : n_vertices_(topology.n_vertices()), faces_(triangle_indices(topology)) {
  if (source.size() != n_vertices_ || target.size() != n_vertices_)
    throw Error(cat("quality: ", n_vertices_, " vertices but ", source.size(), " source and ", target.size(), " target positions"));
  for (auto e : topology.edges()) {
    auto h = topology.halfedge_handle(e, 0);
    const int a = topology.from_vertex_handle(h).idx(), b = topology.to_vertex_handle(h).idx();
    edges_.push_back({a, b});
    source_length_.push_back((source[b] - source[a]).norm());
    target_length_.push_back((target[b] - target[a]).norm());
  }
}

FrameQuality QualityMeter::measure(std::span<const Eigen::Vector3d> p, double f, std::span<const Eigen::Vector3d> previous) const {
  if (p.size() != n_vertices_) throw Error(cat("quality: ", p.size(), " positions for ", n_vertices_, " vertices"));
  FrameQuality q;
  q.volume = signed_volume(faces_, p);
  for (const auto& t : faces_) q.area += 0.5 * normal(t, p).norm();
  double sum = 0;
  size_t counted = 0;
  for (size_t i = 0; i < edges_.size(); ++i) {
    const double expected = (1.0 - f) * source_length_[i] + f * target_length_[i];
    if (!(expected > 0)) continue;
    const double dev = std::abs((p[edges_[i][1]] - p[edges_[i][0]]).norm() - expected) / expected;
    sum += dev;
    q.max_edge_deviation = std::max(q.max_edge_deviation, dev);
    ++counted;
  }
  q.mean_edge_deviation = counted ? sum / static_cast<double>(counted) : 0.0;
  if (!previous.empty()) {
    if (previous.size() != n_vertices_) throw Error("quality: the previous frame has a different number of vertices");
    q.normal_flips = flips(faces_, previous, p);
  }
  return q;
}

}  // namespace mm
