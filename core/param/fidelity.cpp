#include "core/param/fidelity.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <optional>

#include "core/base/error.h"
#include "core/base/two_threads.h"

namespace mm {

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

bool point_triangle_within(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c, double tolerance) {
  for (int k = 0; k < 3; ++k)
    if (p[k] < std::min({a[k], b[k], c[k]}) - tolerance || p[k] > std::max({a[k], b[k], c[k]}) + tolerance) return false;
  // point_triangle_distance's cases, in squared distances, each answering as soon as it can.
  const double t2 = tolerance * tolerance;
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double nn = n.squaredNorm();
  if (nn > 0) {
    const double s = n.dot(p - a);
    // Farther than the tolerance from the plane: not within. Only where the plane is well defined
    // (an angle at a over about 0.06 degrees); a sliver's normal is rounding noise.
    if (nn >= 1e-6 * (b - a).squaredNorm() * (c - a).squaredNorm() && s * s > t2 * nn) return false;
    const Eigen::Vector3d q = p - s / nn * n;
    auto inside = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& y) { return (y - x).cross(q - x).dot(n) >= 0; };
    if (inside(a, b) && inside(b, c) && inside(c, a)) return (p - q).squaredNorm() <= t2;
  }
  auto near_segment = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
    const double len = (y - x).squaredNorm();
    const double t = len > 0 ? std::clamp((p - x).dot(y - x) / len, 0.0, 1.0) : 0.0;
    return (p - (x + t * (y - x))).squaredNorm() <= t2;
  };
  return near_segment(a, b) || near_segment(b, c) || near_segment(c, a);
}

namespace {

// The Morton code of p in the box [lo, lo + (2^21 - 1) / scale]: 21 bits per axis, interleaved, so
// that sorting by it puts nearby points next to each other.
std::uint64_t morton_code(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Array3d& scale) {
  std::uint64_t code = 0;
  for (int a = 0; a < 3; ++a) {
    const auto q = static_cast<std::uint64_t>(std::clamp((p[a] - lo[a]) * scale[a], 0.0, double((1 << 21) - 1)));
    for (int bit = 0; bit < 21; ++bit) code |= ((q >> bit) & 1u) << (3 * bit + a);
  }
  return code;
}

Eigen::Array3d morton_scale(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return double((1 << 21) - 1) / (hi - lo).cwiseMax(Eigen::Vector3d::Constant(1e-300)).array();
}

// A bounding-volume hierarchy of a mesh's triangles: axis-aligned boxes over the triangles sorted
// by the Morton code of their centroids, each range split at its middle, at most kLeafSize
// triangles per leaf. Building costs one sort, O(n log n); a nearest-triangle query visits
// O(log n) nodes on a well-shaped surface. It keeps the triangles' vertex indices (not copies of their corners) and reads the
// positions from the mesh, which must outlive it: fresh memory costs more than the build on these
// machines (shared/MEASURED.md), so the tree holds 20 bytes per triangle besides its nodes.
class TriangleBvh {
 public:
  // `slack`: how much farther than the best distance so far a box must be to be skipped (an upper
  // bound of point_triangle_distance's rounding error, in the mesh's units).
  TriangleBvh(const TriMesh& mesh, const double* positions, double slack) : points_(positions), slack_(slack) {
    const int n = static_cast<int>(mesh.n_faces());
    std::vector<std::array<int, 3>> corners(n);
    for (auto f : mesh.faces()) {
      int k = 0;
      for (auto v : mesh.fv_range(f)) corners[f.idx()][k++] = v.idx();
    }
    // Triangles in Morton order of their centroids (21 bits per axis, in the box of the vertices):
    // splitting every range at its middle then gives spatially coherent halves without a pass over
    // each level.
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (size_t v = 0; v < mesh.n_vertices(); ++v) lo = lo.cwiseMin(point(static_cast<int>(v))), hi = hi.cwiseMax(point(static_cast<int>(v)));
    const Eigen::Array3d scale = morton_scale(lo, hi);
    std::vector<std::pair<std::uint64_t, int>> prims(n);  // Morton code, face
    for (int f = 0; f < n; ++f)
      prims[f] = {morton_code((point(corners[f][0]) + point(corners[f][1]) + point(corners[f][2])) / 3, lo, scale), f};
    std::sort(prims.begin(), prims.end());
    nodes_.reserve(2 * (static_cast<size_t>(n) / kLeafSize + 1));
    nodes_.resize(1);
    tris_.reserve(n);
    for (const auto& p : prims) tris_.push_back(corners[p.second]);
    build(0, 0, n);
  }

  // The smallest point-triangle distance from p over all triangles, unless it is at most
  // `enough`: then some distance at most `enough` (the caller only needs to know it is not larger).
  // `hint` is a triangle (index in leaf order) tried first, updated to the nearest one found.
  // `known`: the distance from p to some triangle, found by the caller (infinity if none).
  double nearest(const Eigen::Vector3d& p, double enough, int& hint, double known) const {
    double best = known;
    if (hint >= 0) best = std::min(best, distance(p, hint));
    if (best <= enough) return best;
    // A box is skipped only when it is farther than the best distance by more than the rounding
    // error of point_triangle_distance, so that the minimum found is the minimum over all triangles.
    std::array<int, 64> stack;
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes_[stack[--top]];
      if (box_distance2(node, p) > square(best + slack_)) continue;
      if (node.count > 0) {
        for (int t = node.first; t < node.first + node.count; ++t) {
          // A triangle is no nearer than its plane: skip it (without the edge distances) when the
          // plane is farther than the best distance, with the same slack as the boxes.
          const Eigen::Vector3d a = point(tris_[t][0]), b = point(tris_[t][1]), c = point(tris_[t][2]);
          const Eigen::Vector3d n = (b - a).cross(c - a);
          const double h = n.dot(p - a);
          if (h * h > square(best + slack_) * n.squaredNorm()) continue;
          const double d = point_triangle_distance(p, a, b, c);
          if (d < best) best = d, hint = t;
        }
        if (best <= enough) return best;
        continue;
      }
      // Visit the nearer child first (pushed last).
      const int a = node.first, b = node.first + 1;
      const double da = box_distance2(nodes_[a], p), db = box_distance2(nodes_[b], p);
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

  Eigen::Vector3d point(int v) const { return Eigen::Vector3d(points_ + 3 * static_cast<size_t>(v)); }
  double distance(const Eigen::Vector3d& p, int t) const {
    return point_triangle_distance(p, point(tris_[t][0]), point(tris_[t][1]), point(tris_[t][2]));
  }

  // The squared distance from p to a node's box (compared with squares of distances: no root).
  static double box_distance2(const Node& node, const Eigen::Vector3d& p) {
    return (node.lo - p).cwiseMax(p - node.hi).cwiseMax(0.0).squaredNorm();
  }
  static double square(double x) { return x * x; }

  // Fills nodes_[index] with the subtree of the triangles [begin, end) (leaf order, already
  // sorted): a leaf's box is its triangles', an inner node's the union of its children's.
  void build(int index, int begin, int end) {
    if (end - begin <= kLeafSize) {
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
      for (int t = begin; t < end; ++t)
        for (int v : tris_[t]) lo = lo.cwiseMin(point(v)), hi = hi.cwiseMax(point(v));
      nodes_[index] = {lo, hi, begin, end - begin};
      return;
    }
    const int mid = begin + (end - begin) / 2;
    const int children = static_cast<int>(nodes_.size());
    nodes_.resize(nodes_.size() + 2);  // the two children side by side
    build(children, begin, mid);
    build(children + 1, mid, end);
    nodes_[index] = {nodes_[children].lo.cwiseMin(nodes_[children + 1].lo),
                     nodes_[children].hi.cwiseMax(nodes_[children + 1].hi), children, 0};
  }

  const double* points_;  // x, y, z per vertex of the mesh
  std::vector<Node> nodes_;
  std::vector<std::array<int, 3>> tris_;  // vertex indices, in leaf order
  double slack_;
};

}  // namespace

namespace {

static_assert(sizeof(TriMesh::Point) == 3 * sizeof(double) && sizeof(Eigen::Vector3d) == 3 * sizeof(double),
              "positions are read as x, y, z triples");

// max_distance_to_surface on the connectivity of `mesh` with the vertex positions `positions`
// (x, y, z per vertex), so that a frame of the meta-mesh needs no copy of the mesh.
double max_distance_impl(const std::vector<Eigen::Vector3d>& points, const TriMesh& mesh, const double* positions,
                         const std::vector<int>& near_vertex) {
  if (points.empty() || mesh.n_faces() == 0) return 0;
  auto position = [&](int v) { return Eigen::Vector3d(positions + 3 * static_cast<size_t>(v)); };
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (size_t v = 0; v < mesh.n_vertices(); ++v)
    lo = lo.cwiseMin(position(static_cast<int>(v))), hi = hi.cwiseMax(position(static_cast<int>(v)));
  for (const auto& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  // point_triangle_distance's rounding error is a few ulps of the coordinates' magnitude; 1e-12 of
  // the extent of points and mesh together is far above it and far below any distance of interest.
  const double scale = std::max((hi - lo).norm(), std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff()));
  // Built on the first point that its near vertex does not settle.
  std::optional<TriangleBvh> bvh;
  // Without hints, the points in Morton order: consecutive queries walk the same part of the tree
  // (cache) and the last nearest triangle is a good first guess. With hints, most points never
  // reach the tree and are taken as they come. The maximum does not depend on the order.
  std::vector<int> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  if (near_vertex.empty()) {
    const Eigen::Array3d morton = morton_scale(lo, hi);
    std::vector<std::pair<std::uint64_t, int>> coded(points.size());
    for (size_t i = 0; i < points.size(); ++i) coded[i] = {morton_code(points[i], lo, morton), static_cast<int>(i)};
    std::sort(coded.begin(), coded.end());
    for (size_t i = 0; i < coded.size(); ++i) order[i] = coded[i].second;
  }
  double worst = 0;
  int hint = -1;
  for (const int i : order) {
    const Eigen::Vector3d& p = points[i];
    // The triangles around the point's near vertex: distances no smaller than the point's own, so
    // the first one that cannot raise the maximum settles the point.
    double known = std::numeric_limits<double>::infinity();
    if (static_cast<size_t>(i) < near_vertex.size() && near_vertex[i] >= 0) {
      for (auto f : mesh.vf_range(mesh.vertex_handle(near_vertex[i]))) {
        Eigen::Vector3d c[3];
        int k = 0;
        for (auto v : mesh.fv_range(f)) c[k++] = position(v.idx());
        known = std::min(known, point_triangle_distance(p, c[0], c[1], c[2]));
        if (known <= worst) break;
      }
      if (known <= worst) continue;
    }
    if (!bvh) bvh.emplace(mesh, positions, 1e-12 * scale);
    worst = std::max(worst, bvh->nearest(p, worst, hint, known));
  }
  return worst;
}

double area_of(const TriMesh& mesh, const std::vector<Eigen::Vector3d>& positions, FaceHandle f) {
  Eigen::Vector3d p[3];
  int k = 0;
  for (auto v : mesh.fv_range(f)) p[k++] = positions[v.idx()];
  return 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();  // as face_area
}

}  // namespace

double max_distance_to_surface(const std::vector<Eigen::Vector3d>& points, const TriMesh& mesh) {
  return max_distance_impl(points, mesh, reinterpret_cast<const double*>(mesh.points()), {});
}

double max_distance_to_surface(const std::vector<Eigen::Vector3d>& points, const TriMesh& mesh,
                               const std::vector<int>& near_vertex) {
  return max_distance_impl(points, mesh, reinterpret_cast<const double*>(mesh.points()), near_vertex);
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
  // Near vertices: a meta-vertex that coincides with an original vertex is near it, and the other
  // way round (they only shorten the search; the distances are the same).
  std::vector<int> near_source(meta.n_vertices(), -1), near_target(meta.n_vertices(), -1);
  std::vector<int> near_meta_of_source(source.n_vertices(), -1), near_meta_of_target(target.n_vertices(), -1);
  for (size_t v = 0; v < meta.n_vertices(); ++v) {
    const int s = v < meta.source_vertex.size() ? meta.source_vertex[v] : -1;
    const int t = v < meta.target_vertex.size() ? meta.target_vertex[v] : -1;
    if (s >= 0 && s < static_cast<int>(source.n_vertices())) near_source[v] = s, near_meta_of_source[s] = static_cast<int>(v);
    if (t >= 0 && t < static_cast<int>(target.n_vertices())) near_target[v] = t, near_meta_of_target[t] = static_cast<int>(v);
  }
  // Every other meta-vertex (a crossing, a refinement vertex) is near the original vertex of the
  // closest such meta-vertex in edges (a breadth-first search from all of them): usually an end of
  // the original edge or a corner of the original triangle it lies on.
  auto spread = [&](std::vector<int>& near) {
    std::vector<int> queue;
    for (size_t v = 0; v < near.size(); ++v)
      if (near[v] >= 0) queue.push_back(static_cast<int>(v));
    for (size_t q = 0; q < queue.size(); ++q)
      for (auto w : meta.mesh.vv_range(meta.mesh.vertex_handle(queue[q])))
        if (near[w.idx()] < 0) near[w.idx()] = near[queue[q]], queue.push_back(w.idx());
  };
  // Frames 0 and 1 are the meta-mesh with the source and target positions (exactly those of
  // linear_frame at 0 and 1), read in place instead of copying the mesh twice.
  MM_ASSERT(meta.source_position.size() == meta.n_vertices() && meta.target_position.size() == meta.n_vertices(),
            "meta-mesh positions do not match its vertices");
  auto vertices_of = [](const TriMesh& m) {
    std::vector<Eigen::Vector3d> out;
    for (auto v : m.vertices()) out.push_back(to_eigen(m.point(v)));
    return out;
  };
  // Each side's two distances (the meta-mesh at that end to the input, and back), the source side on
  // this thread and the target side on a second one: four maxima, each the same whichever thread
  // computes it (issue 19).
  auto side = [&](const TriMesh& mesh, const std::vector<Eigen::Vector3d>& position, std::vector<int>& near,
                  const std::vector<int>& near_meta, double diagonal, double& max_distance, double& coverage) {
    spread(near);
    const double d = diagonal > 0 ? diagonal : 1;
    max_distance = max_distance_to_surface(position, mesh, near) / d;
    coverage = max_distance_impl(vertices_of(mesh), meta.mesh, reinterpret_cast<const double*>(position.data()), near_meta) / d;
  };
  on_two_threads(
      [&] { side(source, meta.source_position, near_source, near_meta_of_source, ds, c.source_max_distance, c.source_coverage_error); },
      [&] { side(target, meta.target_position, near_target, near_meta_of_target, dt, c.target_max_distance, c.target_coverage_error); });
  for (auto f : meta.mesh.faces()) {
    const double a0 = area_of(meta.mesh, meta.source_position, f), a1 = area_of(meta.mesh, meta.target_position, f);
    c.source_area += a0;
    c.target_area += a1;
    c.degenerate_source += a0 == 0.0;
    c.degenerate_target += a1 == 0.0;
  }
  return c;
}

}  // namespace mm
