#include "core/param/remesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <queue>

#include "core/base/error.h"
#include "core/param/fidelity.h"

namespace mm {

namespace {

constexpr double kMaxTurn = 0.7071067811865476;  // cos 45 degrees
const double kAngleFloor = 1.0 * M_PI / 180.0;  // collapses may not make a fan's angles smaller than this

// The smallest angle lies opposite the shortest edge.
double smallest_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  auto angle = [](const Eigen::Vector3d& x, const Eigen::Vector3d& y, const Eigen::Vector3d& z) {
    const Eigen::Vector3d u = y - x, v = z - x;
    return std::atan2(u.cross(v).norm(), u.dot(v));
  };
  const double ab = (b - a).squaredNorm(), bc = (c - b).squaredNorm(), ca = (a - c).squaredNorm();
  if (bc <= ab && bc <= ca) return angle(a, b, c);
  if (ca <= ab) return angle(b, c, a);
  return angle(c, a, b);
}

Eigen::Vector3d normal(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return (b - a).cross(c - a);
}

class Remesher {
 public:
  Remesher(const MetaMesh& exact, const std::vector<char>& null_node, const RemeshOptions& options)
      : exact_(exact), m_(exact.mesh) {
    const size_t nv = exact.n_vertices(), nf = exact.n_faces();
    pos_[0] = exact.source_position;
    pos_[1] = exact.target_position;
    locked_.assign(nv, 0);
    null_face_.assign(nf, 0);
    points_.resize(nf);
    for (int e = 0; e < 2; ++e) {
      Eigen::Vector3d lo = pos_[e][0], hi = lo;
      for (const auto& p : pos_[e]) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      tolerance_[e] = options.tolerance * (hi - lo).norm();
      original_normal_[e].resize(nf);
    }
    double area[2] = {0, 0};
    for (auto f : m_.faces()) {
      const auto t = corners(f);
      const int node = exact.face_component[f.idx()];
      null_face_[f.idx()] = node >= 0 && node < static_cast<int>(null_node.size()) && null_node[node];
      for (int e = 0; e < 2; ++e) {
        const Eigen::Vector3d n = normal(pos_[e][t[0]], pos_[e][t[1]], pos_[e][t[2]]);
        area[e] += 0.5 * n.norm();
        original_normal_[e][f.idx()] = n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero();
      }
    }
    // The target edge length of an equilateral mesh with the budget's vertex count (2 triangles
    // per vertex), per end.
    for (int e = 0; e < 2; ++e) length_[e] = std::sqrt(2 * area[e] / (std::sqrt(3.0) * std::max(options.vertices, 4)));
    for (auto v : m_.vertices()) {
      int component = -2;
      bool several = false, null = false;
      for (auto f : m_.vf_range(v)) {
        const int c = exact.face_component[f.idx()];
        if (component != -2 && c != component) several = true;
        component = c;
        null = null || null_face_[f.idx()];
      }
      // A vertex where a source and a target vertex meet on a feature is a patch corner (a feature
      // vertex among them): kept. Other feature vertices lie on a patch side or a component
      // boundary and may only slide along it (try_collapse).
      const bool corner = exact.on_feature[v.idx()] && exact.origin[v.idx()] == MetaVertexOrigin::kBothVertices;
      locked_[v.idx()] = corner || (several && !exact.on_feature[v.idx()]) || null || m_.is_boundary(v);
    }
    budget_ = options.vertices;
  }

  RemeshResult run() {
    RemeshResult out;
    collapse_pass(out);
    for (int round = 0; round < 3; ++round) {
      const int flips = flip_pass();
      out.flips += flips;
      if (flips == 0) break;
    }
    out.meta = finish();
    return out;
  }

 private:
  std::array<int, 3> corners(FaceHandle f) const {
    std::array<int, 3> t;
    int k = 0;
    for (auto v : m_.fv_range(f)) t[k++] = v.idx();
    return t;
  }

  // The edge's length against the target, in the end where it is longer.
  double relative_length(int a, int b) const {
    return std::max((pos_[0][a] - pos_[0][b]).norm() / length_[0], (pos_[1][a] - pos_[1][b]).norm() / length_[1]);
  }

  // Whether every removed vertex of `pts` lies within the tolerance of one of the triangles `tris`
  // at both ends; `owner` gets that triangle (the nearest by the sum of relative distances).
  bool within_tolerance(const std::vector<int>& pts, const std::vector<std::array<int, 3>>& tris,
                        std::vector<int>& owner) const {
    // One triangle must hold the point at both ends: it owns the point, and any later change of
    // that triangle checks the point again (nearest per end could be two triangles, and a change
    // of the one that does not own it would go unchecked).
    owner.assign(pts.size(), -1);
    for (size_t i = 0; i < pts.size(); ++i) {
      double best_sum = INFINITY;
      for (size_t k = 0; k < tris.size(); ++k) {
        // The target end only where the source end is within the tolerance.
        const auto& t = tris[k];
        double d[2];
        d[0] = point_triangle_distance(pos_[0][pts[i]], pos_[0][t[0]], pos_[0][t[1]], pos_[0][t[2]]);
        if (!(d[0] <= tolerance_[0])) continue;
        d[1] = point_triangle_distance(pos_[1][pts[i]], pos_[1][t[0]], pos_[1][t[1]], pos_[1][t[2]]);
        if (!(d[1] <= tolerance_[1])) continue;
        const double sum = d[0] / tolerance_[0] + d[1] / tolerance_[1];
        if (sum < best_sum) {
          best_sum = sum;
          owner[i] = static_cast<int>(k);
        }
      }
      if (owner[i] < 0) return false;
    }
    return true;
  }

  // Half-edge collapse of h (its start vertex into its end vertex), if every check passes.
  bool try_collapse(OpenMesh::HalfedgeHandle h) {
    const auto u = m_.from_vertex_handle(h), v = m_.to_vertex_handle(h);
    if (locked_[u.idx()] || !m_.is_collapse_ok(h)) return false;
    if (exact_.on_feature[u.idx()]) {
      // Along its side only: into one of exactly two feature neighbours (the side's own).
      if (!exact_.on_feature[v.idx()]) return false;
      int along = 0;
      for (auto w : m_.vv_range(u)) along += exact_.on_feature[w.idx()];
      if (along != 2) return false;
    }
    std::vector<std::array<int, 3>> fan;
    std::vector<FaceHandle> fan_faces;
    std::vector<int> pts = {u.idx()};
    double old_smallest[2] = {M_PI, M_PI};
    for (auto f : m_.vf_range(u)) {
      const auto t = corners(f);
      pts.insert(pts.end(), points_[f.idx()].begin(), points_[f.idx()].end());
      for (int e = 0; e < 2; ++e)
        old_smallest[e] = std::min(old_smallest[e], smallest_angle(pos_[e][t[0]], pos_[e][t[1]], pos_[e][t[2]]));
      if (std::find(t.begin(), t.end(), v.idx()) != t.end()) continue;  // removed by the collapse
      auto n = t;
      for (auto& x : n)
        if (x == u.idx()) x = v.idx();
      for (int k = 0; k < 3; ++k)
        if (n[k] == v.idx() && relative_length(n[k], n[(k + 1) % 3]) > 4.0 / 3.0) return false;
      for (int e = 0; e < 2; ++e) {
        const Eigen::Vector3d nn = normal(pos_[e][n[0]], pos_[e][n[1]], pos_[e][n[2]]);
        if (!(nn.norm() > 0) || nn.normalized().dot(original_normal_[e][f.idx()]) < kMaxTurn) return false;
      }
      fan.push_back(n);
      fan_faces.push_back(f);
    }
    // Angles of the new fan against the whole old fan.
    for (const auto& n : fan)
      for (int e = 0; e < 2; ++e)
        if (smallest_angle(pos_[e][n[0]], pos_[e][n[1]], pos_[e][n[2]]) < std::min(old_smallest[e], kAngleFloor))
          return false;
    if (fan.empty()) return false;
    std::vector<int> owner;
    if (!within_tolerance(pts, fan, owner)) return false;
    m_.collapse(h);
    for (auto f : fan_faces) points_[f.idx()].clear();
    for (size_t i = 0; i < pts.size(); ++i) points_[fan_faces[owner[i]].idx()].push_back(pts[i]);
    return true;
  }

  void collapse_pass(RemeshResult& out) {
    using Item = std::tuple<double, int, int>;  // relative length, halfedge, stamp of its start vertex
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    std::vector<int> stamp(m_.n_vertices(), 0);
    auto push_around = [&](VertexHandle v) {
      for (auto h : m_.voh_range(v)) {
        const auto a = m_.from_vertex_handle(h), b = m_.to_vertex_handle(h);
        const double l = relative_length(a.idx(), b.idx());
        if (l >= 0.8) continue;
        queue.emplace(l, h.idx(), stamp[a.idx()]);
        queue.emplace(l, m_.opposite_halfedge_handle(h).idx(), stamp[b.idx()]);
      }
    };
    for (auto v : m_.vertices()) push_around(v);
    int alive = static_cast<int>(m_.n_vertices());
    while (!queue.empty() && alive > budget_) {
      const auto [l, hi, s] = queue.top();
      queue.pop();
      const auto h = m_.halfedge_handle(hi);
      if (m_.status(m_.edge_handle(h)).deleted()) continue;
      const auto u = m_.from_vertex_handle(h), v = m_.to_vertex_handle(h);
      if (m_.status(u).deleted() || stamp[u.idx()] != s) continue;
      if (!try_collapse(h)) continue;
      ++out.collapses;
      --alive;
      // The edges around v changed length; entries of other edges stay valid (a collapse there
      // that was refused is tried again only when it becomes an edge around a later v).
      ++stamp[v.idx()];
      push_around(v);
    }
  }

  int flip_pass() {
    int flips = 0;
    for (auto e : m_.edges()) {
      if (m_.status(e).deleted() || m_.is_boundary(e) || !m_.is_flip_ok(e)) continue;
      const auto h = m_.halfedge_handle(e, 0), o = m_.halfedge_handle(e, 1);
      const int a = m_.from_vertex_handle(h).idx(), b = m_.to_vertex_handle(h).idx();
      if (locked_[a] && locked_[b]) continue;
      const auto f0 = m_.face_handle(h), f1 = m_.face_handle(o);
      if (null_face_[f0.idx()] || null_face_[f1.idx()] ||
          exact_.face_component[f0.idx()] != exact_.face_component[f1.idx()])
        continue;
      const int c = m_.to_vertex_handle(m_.next_halfedge_handle(h)).idx();
      const int d = m_.to_vertex_handle(m_.next_halfedge_handle(o)).idx();
      // (a, b, c) and (b, a, d) become (a, d, c) and (d, b, c).
      const std::array<int, 3> n0 = {a, d, c}, n1 = {d, b, c};
      bool better = true;
      double before = M_PI, after = M_PI;
      for (int x = 0; x < 2 && better; ++x) {
        const auto& p = pos_[x];
        before = std::min({before, smallest_angle(p[a], p[b], p[c]), smallest_angle(p[b], p[a], p[d])});
        after = std::min({after, smallest_angle(p[n0[0]], p[n0[1]], p[n0[2]]), smallest_angle(p[n1[0]], p[n1[1]], p[n1[2]])});
        const Eigen::Vector3d reference = original_normal_[x][f0.idx()] + original_normal_[x][f1.idx()];
        for (const auto& n : {n0, n1}) {
          const Eigen::Vector3d nn = normal(p[n[0]], p[n[1]], p[n[2]]);
          if (!(nn.norm() > 0) || !(reference.norm() > 0) || nn.normalized().dot(reference.normalized()) < kMaxTurn)
            better = false;
        }
      }
      if (!better || after <= before + 1e-6) continue;
      std::vector<int> pts = points_[f0.idx()];
      pts.insert(pts.end(), points_[f1.idx()].begin(), points_[f1.idx()].end());
      std::vector<int> owner;
      if (!within_tolerance(pts, {n0, n1}, owner)) continue;
      m_.flip(e);
      // The face handles stay; find which one is now (a, d, c).
      const auto g0 = m_.face_handle(m_.halfedge_handle(e, 0)), g1 = m_.face_handle(m_.halfedge_handle(e, 1));
      const auto t0 = corners(g0);
      const bool first = std::find(t0.begin(), t0.end(), a) != t0.end();
      const FaceHandle face_of[2] = {first ? g0 : g1, first ? g1 : g0};
      // The flipped faces keep the originals' normals for later checks: both now cover the same quad.
      for (int x = 0; x < 2; ++x) {
        const Eigen::Vector3d r = (original_normal_[x][f0.idx()] + original_normal_[x][f1.idx()]).normalized();
        original_normal_[x][g0.idx()] = original_normal_[x][g1.idx()] = r;
      }
      points_[g0.idx()].clear();
      points_[g1.idx()].clear();
      for (size_t i = 0; i < pts.size(); ++i) points_[face_of[owner[i]].idx()].push_back(pts[i]);
      ++flips;
    }
    return flips;
  }

  // The surviving vertices and faces as a new mesh, with the overlay's attributes.
  MetaMesh finish() {
    MetaMesh out;
    out.mesh.reserve(m_.n_vertices(), m_.n_edges(), m_.n_faces());
    std::vector<int> index(m_.n_vertices(), -1);
    for (auto v : m_.vertices()) {
      if (m_.status(v).deleted()) continue;
      const int o = v.idx();
      index[o] = static_cast<int>(out.source_position.size());
      out.mesh.add_vertex(to_om(pos_[0][o]));
      out.source_position.push_back(pos_[0][o]);
      out.target_position.push_back(pos_[1][o]);
      out.origin.push_back(exact_.origin[o]);
      out.source_vertex.push_back(exact_.source_vertex[o]);
      out.target_vertex.push_back(exact_.target_vertex[o]);
      out.on_feature.push_back(exact_.on_feature[o]);
    }
    for (auto f : m_.faces()) {
      if (m_.status(f).deleted()) continue;
      const auto t = corners(f);
      const auto added = out.mesh.add_face(out.mesh.vertex_handle(index[t[0]]), out.mesh.vertex_handle(index[t[1]]),
                                           out.mesh.vertex_handle(index[t[2]]));
      MM_ASSERT(added.is_valid(), "the remesh is not a manifold surface");
      out.face_component.push_back(exact_.face_component[f.idx()]);
    }
    return out;
  }

  const MetaMesh& exact_;
  TriMesh m_;
  std::array<std::vector<Eigen::Vector3d>, 2> pos_;
  std::array<std::vector<Eigen::Vector3d>, 2> original_normal_;
  std::vector<char> locked_, null_face_;
  std::vector<std::vector<int>> points_;  // per face: the overlay vertices removed into it
  double tolerance_[2] = {0, 0}, length_[2] = {1, 1};
  int budget_ = 0;
};

}  // namespace

RemeshResult remesh_meta_mesh(const MetaMesh& exact, const std::vector<char>& null_node, const RemeshOptions& options) {
  if (options.vertices <= 0) throw Error(cat("the remesh's vertex budget must be positive (got ", options.vertices, ")"));
  if (!(options.tolerance > 0)) throw Error(cat("the remesh's tolerance must be positive (got ", options.tolerance, ")"));
  if (exact.n_vertices() == 0) return {exact, 0, 0};
  return Remesher(exact, null_node, options).run();
}

AngleStats angle_stats(const MetaMesh& meta, int end, const std::vector<char>& null_node) {
  const auto& p = end == 0 ? meta.source_position : meta.target_position;
  AngleStats s;
  s.smallest = 180;
  int count = 0, under = 0;
  for (auto f : meta.mesh.faces()) {
    const int node = meta.face_component[f.idx()];
    if (node >= 0 && node < static_cast<int>(null_node.size()) && null_node[node]) continue;
    std::array<int, 3> t;
    int k = 0;
    for (auto v : meta.mesh.fv_range(f)) t[k++] = v.idx();
    const double a = smallest_angle(p[t[0]], p[t[1]], p[t[2]]) * 180.0 / M_PI;
    ++count;
    under += a < 20;
    s.smallest = std::min(s.smallest, a);
  }
  s.under_20 = count > 0 ? static_cast<double>(under) / count : 0.0;
  if (count == 0) s.smallest = 0;
  return s;
}

}  // namespace mm
