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
                           std::span<const Eigen::Vector3d> target, std::span<const int> face_labels)
    : n_vertices_(topology.n_vertices()), faces_(triangle_indices(topology)) {
  if (source.size() != n_vertices_ || target.size() != n_vertices_)
    throw Error(cat("quality: ", n_vertices_, " vertices but ", source.size(), " source and ", target.size(), " target positions"));
  if (!face_labels.empty()) {
    if (face_labels.size() != faces_.size())
      throw Error(cat("quality: ", face_labels.size(), " face labels for ", faces_.size(), " faces"));
    face_label_.assign(face_labels.begin(), face_labels.end());
    for (const int l : face_label_) {
      if (l < 0) throw Error(cat("quality: a negative face label (", l, ")"));
      labels_ = std::max(labels_, l + 1);
    }
  }
  source_volume_ = signed_volume(faces_, source);
  target_volume_ = signed_volume(faces_, target);
  for (const auto& t : faces_) {
    source_normal_.push_back(normal(t, source).normalized());  // Eigen leaves a zero vector zero
    target_normal_.push_back(normal(t, target).normalized());
  }
  const double calm = 0.0;  // cos 90 degrees
  for (auto e : topology.edges()) {
    auto h = topology.halfedge_handle(e, 0);
    const int a = topology.from_vertex_handle(h).idx(), b = topology.to_vertex_handle(h).idx();
    edges_.push_back({a, b});
    if (!face_label_.empty()) {
      const auto face = topology.face_handle(h).is_valid() ? topology.face_handle(h) : topology.opposite_face_handle(h);
      edge_label_.push_back(face_label_[face.idx()]);
    }
    source_length_.push_back((source[b] - source[a]).norm());
    target_length_.push_back((target[b] - target[a]).norm());
    if (topology.is_boundary(e)) continue;
    const int f = topology.face_handle(h).idx(), g = topology.opposite_face_handle(h).idx();
    if (source_normal_[f].dot(source_normal_[g]) >= calm && target_normal_[f].dot(target_normal_[g]) >= calm &&
        source_normal_[f].squaredNorm() > 0 && source_normal_[g].squaredNorm() > 0 &&
        target_normal_[f].squaredNorm() > 0 && target_normal_[g].squaredNorm() > 0)
      calm_edges_.push_back({f, g});
  }
}

FrameQuality QualityMeter::measure(std::span<const Eigen::Vector3d> p, double f, std::span<const Eigen::Vector3d> previous) const {
  if (p.size() != n_vertices_) throw Error(cat("quality: ", p.size(), " positions for ", n_vertices_, " vertices"));
  FrameQuality q;
  q.volume = signed_volume(faces_, p);
  q.volume_blend = (1.0 - f) * source_volume_ + f * target_volume_;
  std::vector<Eigen::Vector3d> n(faces_.size());
  // Per label: folds and facing-away triangles, and the edge-length deviation's sum and count.
  std::vector<int> bad(labels_, 0);
  std::vector<double> deviation(labels_, 0.0);
  std::vector<int> edges(labels_, 0);
  for (size_t i = 0; i < faces_.size(); ++i) {
    const Eigen::Vector3d raw = normal(faces_[i], p);
    const double length = raw.norm();
    q.area += 0.5 * length;
    n[i] = length > 0 ? Eigen::Vector3d(raw / length) : Eigen::Vector3d::Zero();
    if (length > 0 && source_normal_[i].squaredNorm() > 0 && target_normal_[i].squaredNorm() > 0 &&
        n[i].dot(source_normal_[i]) < 0 && n[i].dot(target_normal_[i]) < 0) {
      ++q.flipped;
      if (labels_) ++bad[face_label_[i]];
    }
  }
  const double fold = std::cos(150.0 * M_PI / 180.0);
  for (const auto& [a, b] : calm_edges_)
    if (n[a].squaredNorm() > 0 && n[b].squaredNorm() > 0 && n[a].dot(n[b]) < fold) {
      ++q.folds;
      if (labels_) ++bad[face_label_[a]];
    }
  double sum = 0;
  size_t counted = 0;
  for (size_t i = 0; i < edges_.size(); ++i) {
    const double expected = (1.0 - f) * source_length_[i] + f * target_length_[i];
    if (!(expected > 0)) continue;
    const double dev = std::abs((p[edges_[i][1]] - p[edges_[i][0]]).norm() - expected) / expected;
    sum += dev;
    q.max_edge_deviation = std::max(q.max_edge_deviation, dev);
    ++counted;
    if (labels_) deviation[edge_label_[i]] += dev, ++edges[edge_label_[i]];
  }
  if (labels_) {
    const auto most = std::max_element(bad.begin(), bad.end());
    if (*most > 0) {
      q.worst_component = static_cast<int>(most - bad.begin());
    } else {
      double worst = -1;
      for (int l = 0; l < labels_; ++l)
        if (edges[l] && deviation[l] / edges[l] > worst) worst = deviation[l] / edges[l], q.worst_component = l;
    }
  }
  q.mean_edge_deviation = counted ? sum / static_cast<double>(counted) : 0.0;
  if (!previous.empty()) {
    if (previous.size() != n_vertices_) throw Error("quality: the previous frame has a different number of vertices");
    q.normal_flips = flips(faces_, previous, p);
  }
  return q;
}

}  // namespace mm
