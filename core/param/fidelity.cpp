#include "core/param/fidelity.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>

#include "core/base/error.h"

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

// A bounding-volume hierarchy of a mesh's triangles: axis-aligned boxes, split at the median of the
// triangle centroids along the box's longest axis, at most kLeafSize triangles per leaf. Building
// costs O(n log n); a nearest-triangle query visits O(log n) nodes on a well-shaped surface.
class TriangleBvh {
 public:
  // `slack`: how much farther than the best distance so far a box must be to be skipped (an upper
  // bound of point_triangle_distance's rounding error, in the mesh's units).
  TriangleBvh(const TriMesh& mesh, double slack) : slack_(slack) {
    const int n = static_cast<int>(mesh.n_faces());
    std::vector<std::array<Eigen::Vector3d, 3>> input(n);
    std::vector<Eigen::Vector3d> centroid(n);
    for (auto f : mesh.faces()) {
      int k = 0;
      for (auto v : mesh.fv_range(f)) input[f.idx()][k++] = to_eigen(mesh.point(v));
      centroid[f.idx()] = (input[f.idx()][0] + input[f.idx()][1] + input[f.idx()][2]) / 3;
    }
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    nodes_.reserve(2 * (static_cast<size_t>(n) / kLeafSize + 1));
    nodes_.resize(1);
    build(0, order, 0, n, input, centroid);
    tris_.reserve(n);
    for (int t : order) tris_.push_back(input[t]);
  }

  // The smallest point-triangle distance from p over all triangles, unless it is at most
  // `enough`: then some distance at most `enough` (the caller only needs to know it is not larger).
  // `hint` is a triangle (index in leaf order) tried first, updated to the nearest one found.
  double nearest(const Eigen::Vector3d& p, double enough, int& hint) const {
    double best = std::numeric_limits<double>::infinity();
    if (hint >= 0) best = distance(p, hint);
    if (best <= enough) return best;
    // A box is skipped only when it is farther than the best distance by more than the rounding
    // error of point_triangle_distance, so that the minimum found is the minimum over all triangles.
    std::array<int, 64> stack;
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes_[stack[--top]];
      if (box_distance(node, p) > best + slack_) continue;
      if (node.count > 0) {
        for (int t = node.first; t < node.first + node.count; ++t) {
          const double d = distance(p, t);
          if (d < best) best = d, hint = t;
        }
        if (best <= enough) return best;
        continue;
      }
      // Visit the nearer child first (pushed last).
      const int a = node.first, b = node.first + 1;
      const double da = box_distance(nodes_[a], p), db = box_distance(nodes_[b], p);
      MM_ASSERT(top + 2 <= static_cast<int>(stack.size()), "BVH deeper than its traversal stack");
      if (da <= db) {
        stack[top++] = b;
        stack[top++] = a;
      } else {
        stack[top++] = a;
        stack[top++] = b;
      }
    }
    return best;
  }

 private:
  static constexpr int kLeafSize = 4;
  struct Node {
    Eigen::Vector3d lo, hi;
    int first = 0;  // a leaf's first triangle (leaf order); an inner node's first child (the second is first + 1)
    int count = 0;  // triangles of a leaf; 0 for an inner node
  };

  double distance(const Eigen::Vector3d& p, int t) const { return point_triangle_distance(p, tris_[t][0], tris_[t][1], tris_[t][2]); }

  static double box_distance(const Node& node, const Eigen::Vector3d& p) {
    return (node.lo - p).cwiseMax(p - node.hi).cwiseMax(0.0).norm();
  }

  // Fills nodes_[index] with the box of order[begin, end) (reordering that range) and its subtree.
  void build(int index, std::vector<int>& order, int begin, int end, const std::vector<std::array<Eigen::Vector3d, 3>>& tris,
             const std::vector<Eigen::Vector3d>& centroid) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    Eigen::Vector3d clo = lo, chi = hi;
    for (int i = begin; i < end; ++i) {
      for (const auto& x : tris[order[i]]) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
      clo = clo.cwiseMin(centroid[order[i]]), chi = chi.cwiseMax(centroid[order[i]]);
    }
    nodes_[index].lo = lo;
    nodes_[index].hi = hi;
    if (end - begin <= kLeafSize) {
      nodes_[index].first = begin;
      nodes_[index].count = end - begin;
      return;
    }
    int axis = 0;
    (chi - clo).maxCoeff(&axis);
    const int mid = begin + (end - begin) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](int a, int b) { return centroid[a][axis] < centroid[b][axis]; });
    const int children = static_cast<int>(nodes_.size());
    nodes_.resize(nodes_.size() + 2);  // the two children side by side
    nodes_[index].first = children;
    nodes_[index].count = 0;
    build(children, order, begin, mid, tris, centroid);
    build(children + 1, order, mid, end, tris, centroid);
  }

  std::vector<Node> nodes_;
  std::vector<std::array<Eigen::Vector3d, 3>> tris_;  // in leaf order
  double slack_;
};

}  // namespace

double max_distance_to_surface(const std::vector<Eigen::Vector3d>& points, const TriMesh& mesh) {
  if (points.empty() || mesh.n_faces() == 0) return 0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (auto v : mesh.vertices()) lo = lo.cwiseMin(to_eigen(mesh.point(v))), hi = hi.cwiseMax(to_eigen(mesh.point(v)));
  for (const auto& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  // point_triangle_distance's rounding error is a few ulps of the coordinates' magnitude; 1e-12 of
  // the extent of points and mesh together is far above it and far below any distance of interest.
  const double scale = std::max((hi - lo).norm(), std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff()));
  const TriangleBvh bvh(mesh, 1e-12 * scale);
  double worst = 0;
  int hint = -1;  // consecutive points are usually near each other: start from the last nearest triangle
  for (const auto& p : points) worst = std::max(worst, bvh.nearest(p, worst, hint));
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
