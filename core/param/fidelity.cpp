#include "core/param/fidelity.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace mm {

namespace {

double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double nn = n.squaredNorm();
  auto segment = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
    const double len = (y - x).squaredNorm();
    const double t = len > 0 ? std::clamp((p - x).dot(y - x) / len, 0.0, 1.0) : 0.0;
    return (p - (x + t * (y - x))).norm();
  };
  if (nn > 0) {
    const Eigen::Vector3d q = p - n.dot(p - a) / nn * n;
    auto inside = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& y) { return (y - x).cross(q - x).dot(n) >= 0; };
    if (inside(a, b) && inside(b, c) && inside(c, a)) return (p - q).norm();
  }
  return std::min({segment(a, b), segment(b, c), segment(c, a)});
}

}  // namespace

double max_distance_to_surface(const std::vector<Eigen::Vector3d>& points, const TriMesh& mesh) {
  if (points.empty() || mesh.n_faces() == 0) return 0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (auto v : mesh.vertices()) lo = lo.cwiseMin(to_eigen(mesh.point(v))), hi = hi.cwiseMax(to_eigen(mesh.point(v)));
  const int n = std::max(1, static_cast<int>(std::cbrt(static_cast<double>(mesh.n_faces()))));
  const Eigen::Vector3d size = ((hi - lo) / n).cwiseMax(Eigen::Vector3d::Constant(1e-12));
  auto cell = [&](const Eigen::Vector3d& p, int k) { return std::clamp(static_cast<int>((p[k] - lo[k]) / size[k]), 0, n - 1); };
  std::vector<std::vector<int>> grid(static_cast<size_t>(n) * n * n);
  std::vector<std::array<Eigen::Vector3d, 3>> tris;
  for (auto f : mesh.faces()) {
    std::array<Eigen::Vector3d, 3> t;
    int k = 0;
    for (auto v : mesh.fv_range(f)) t[k++] = to_eigen(mesh.point(v));
    const int id = static_cast<int>(tris.size());
    tris.push_back(t);
    int c0[3], c1[3];
    for (int a = 0; a < 3; ++a) {
      c0[a] = std::min({cell(t[0], a), cell(t[1], a), cell(t[2], a)});
      c1[a] = std::max({cell(t[0], a), cell(t[1], a), cell(t[2], a)});
    }
    for (int x = c0[0]; x <= c1[0]; ++x)
      for (int y = c0[1]; y <= c1[1]; ++y)
        for (int z = c0[2]; z <= c1[2]; ++z) grid[(static_cast<size_t>(x) * n + y) * n + z].push_back(id);
  }
  double worst = 0;
  for (const auto& p : points) {
    double best = std::numeric_limits<double>::infinity();
    // Search growing shells of cells until the best distance is within the searched radius.
    const int cx = cell(p, 0), cy = cell(p, 1), cz = cell(p, 2);
    for (int r = 0; r <= n; ++r) {
      for (int x = std::max(0, cx - r); x <= std::min(n - 1, cx + r); ++x)
        for (int y = std::max(0, cy - r); y <= std::min(n - 1, cy + r); ++y)
          for (int z = std::max(0, cz - r); z <= std::min(n - 1, cz + r); ++z) {
            if (std::max({std::abs(x - cx), std::abs(y - cy), std::abs(z - cz)}) != r) continue;
            for (int t : grid[(static_cast<size_t>(x) * n + y) * n + z])
              best = std::min(best, point_triangle_distance(p, tris[t][0], tris[t][1], tris[t][2]));
          }
      if (best <= r * size.minCoeff()) break;
    }
    worst = std::max(worst, best);
  }
  return worst;
}

TriMesh linear_frame(const MetaMesh& meta, double f) {
  TriMesh m = meta.mesh;
  for (size_t v = 0; v < meta.n_vertices(); ++v)
    m.set_point(m.vertex_handle(static_cast<int>(v)), to_om((1 - f) * meta.source_position[v] + f * meta.target_position[v]));
  return m;
}

MetaMeshCheck check_meta_mesh(const MetaMesh& meta, const TriMesh& source, const TriMesh& target) {
  MetaMeshCheck c;
  c.vertices = static_cast<int>(meta.n_vertices());
  c.triangles = static_cast<int>(meta.n_faces());
  const auto topo = topology_summary(meta.mesh);
  c.closed = topo.closed();
  c.genus = topo.genus;
  c.manifold = topo.pieces == 1;
  for (auto v : meta.mesh.vertices()) c.manifold &= meta.mesh.is_manifold(v);
  const double ds = bounding_box_diagonal(source), dt = bounding_box_diagonal(target);
  c.source_max_distance = max_distance_to_surface(meta.source_position, source) / (ds > 0 ? ds : 1);
  c.target_max_distance = max_distance_to_surface(meta.target_position, target) / (dt > 0 ? dt : 1);
  const TriMesh f0 = linear_frame(meta, 0), f1 = linear_frame(meta, 1);
  auto vertices_of = [](const TriMesh& m) {
    std::vector<Eigen::Vector3d> out;
    for (auto v : m.vertices()) out.push_back(to_eigen(m.point(v)));
    return out;
  };
  c.source_coverage_error = max_distance_to_surface(vertices_of(source), f0) / (ds > 0 ? ds : 1);
  c.target_coverage_error = max_distance_to_surface(vertices_of(target), f1) / (dt > 0 ? dt : 1);
  c.source_area = total_area(f0);
  c.target_area = total_area(f1);
  for (auto f : f0.faces()) c.degenerate_source += face_area(f0, f) == 0.0;
  for (auto f : f1.faces()) c.degenerate_target += face_area(f1, f) == 0.0;
  return c;
}

}  // namespace mm
