#include "core/param/remesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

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

using Mat32 = Eigen::Matrix<double, 3, 2>;
using Corners = std::array<MetaCharts::Corner, 3>;

// Twice the signed area of a triangle of a chart's domain.
double orient2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d u = b - a, v = c - a;
  return u.x() * v.y() - u.y() * v.x();
}

class Remesher {
 public:
  Remesher(const MetaMesh& exact, const std::vector<char>& null_node, const RemeshOptions& options)
      : exact_(exact), m_(exact.mesh), n_exact_(static_cast<int>(exact.n_vertices())) {
    const size_t nv = exact.n_vertices(), nf = exact.n_faces();
    pos_[0] = exact.source_position;
    pos_[1] = exact.target_position;
    on_feature_ = exact.on_feature;
    moved_.assign(nv, 0);
    locked_.assign(nv, 0);
    null_face_.assign(nf, 0);
    component_ = exact.face_component;
    points_.resize(nf);
    const MetaCharts* charts = exact.charts.get();
    if (charts && charts->face_chart.size() == nf && charts->face_corners.size() == nf) {
      charts_ = charts;
      chart_ = charts->face_chart;
      corner_ = charts->face_corners;
      for (const auto& c : charts->charts)
        for (int e = 0; e < 2; ++e) locator_[e].push_back(std::make_unique<PointLocator>(c.map[e]));
    } else {
      chart_.assign(nf, -1);
      corner_.resize(nf);
    }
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
    // Where a region is larger at one end (relative to that end's whole area) than at the other,
    // its edges are longer there, and at the budget's target length the mesh would need more
    // vertices than the budget: the lengths grow by the density the two ends need together.
    double need = 0;
    for (auto f : m_.faces()) {
      const auto t = corners(f);
      double a[2];
      for (int e = 0; e < 2; ++e)
        a[e] = 0.5 * normal(pos_[e][t[0]], pos_[e][t[1]], pos_[e][t[2]]).norm() / (area[e] > 0 ? area[e] : 1.0);
      need += std::max(a[0], a[1]);
    }
    for (int e = 0; e < 2; ++e) length_[e] *= std::sqrt(std::max(1.0, need));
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
    for (int v : options.keep)
      if (v >= 0 && v < static_cast<int>(nv)) locked_[v] = 1;
    budget_ = options.vertices;
    alive_ = static_cast<int>(nv);
  }

  RemeshResult run() {
    RemeshResult out;
    // Down to the budget from the overlay's resolution, then rounds in the manner of isotropic
    // remeshing (Botsch and Kobbelt 2004), every operation judged at both ends: long edges split
    // inside a chart, short ones collapsed, flips towards larger angles, tangential relaxation
    // inside each chart's domain (the target length already allows for the density both ends
    // need, see the constructor).
    collapse_pass(out, true);
    // Where the two ends differ in scale or stretch, an edge short enough at one end is long at the
    // other, and the mesh stays above the budget: the target length grows until the budget is met
    // (a few times at most).
    for (int k = 0; k < 4 && alive_ > budget_ + budget_ / 10; ++k) {
      const double grow = std::sqrt(static_cast<double>(alive_) / budget_);
      length_[0] *= grow;
      length_[1] *= grow;
      collapse_pass(out, true);
    }
    for (int round = 0; round < 4; ++round) {
      if (charts_) out.splits += split_pass();
      collapse_pass(out, false);
      sliver_pass(out);
      out.flips += flip_pass();
      if (charts_)
        for (int k = 0; k < 2; ++k) out.relaxed += relax_pass();
    }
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

  // The point of vertex v among a face's corners, or null if it is not one of them.
  static const Eigen::Vector2d* uv_in(const Corners& corners, int v) {
    for (const auto& c : corners)
      if (c.vertex == v) return &c.uv;
    return nullptr;
  }
  // The point of vertex v in face f's chart (f has v as a corner).
  const Eigen::Vector2d* uv_of(int f, int v) const { return uv_in(corner_[f], v); }
  // The point of vertex v in face f's chart, from f or else from a face of `from` in the same chart.
  const Eigen::Vector2d* uv_in_chart(int f, int v, std::initializer_list<int> from) const {
    if (const auto* uv = uv_of(f, v)) return uv;
    for (int g : from)
      if (chart_[g] == chart_[f])
        if (const auto* uv = uv_of(g, v)) return uv;
    return nullptr;
  }

  // The corners in its chart of face `f` about to hold the vertices `t`, each taken from f or from
  // a face of `from` in the same chart that has it.
  bool chart_corners(int f, const std::array<int, 3>& t, std::initializer_list<int> from, Corners& c) const {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d* uv = uv_in_chart(f, t[k], from);
      if (!uv) return false;
      c[k] = {t[k], *uv};
    }
    return true;
  }

  // Whether the triangle t, in this vertex order (the mesh's), is counter-clockwise in the chart.
  // `moved`/`to`: a vertex of t placed elsewhere.
  bool ccw_in_chart(int f, const std::array<int, 3>& t, int moved = -1, const Eigen::Vector2d* to = nullptr,
                    std::initializer_list<int> from = {}) const {
    Eigen::Vector2d p[3];
    for (int k = 0; k < 3; ++k) {
      if (t[k] == moved) {
        p[k] = *to;
        continue;
      }
      const Eigen::Vector2d* uv = uv_in_chart(f, t[k], from);
      if (!uv) return false;
      p[k] = *uv;
    }
    const double scale = std::max({(p[1] - p[0]).squaredNorm(), (p[2] - p[1]).squaredNorm(), (p[0] - p[2]).squaredNorm()});
    return orient2(p[0], p[1], p[2]) > 1e-12 * scale;
  }

  // The point `uv` of a chart on both surfaces, with the map's derivative there (per end).
  bool evaluate(int chart, const Eigen::Vector2d& uv, Eigen::Vector3d x[2], Mat32 jacobian[2]) const {
    if (!(std::abs(uv.x()) <= 1.0) || !(std::abs(uv.y()) <= 1.0)) return false;
    const auto p = exact::snap(uv.x(), uv.y());
    for (int e = 0; e < 2; ++e) {
      const auto loc = locator_[e][chart]->locate(p);
      if (loc.vertices[0] < 0 || loc.vertices[1] < 0 || loc.vertices[2] < 0) return false;
      const auto& c = charts_->charts[chart];
      x[e].setZero();
      for (int k = 0; k < 3; ++k) x[e] += loc.weights[k] * c.position[e][loc.vertices[k]];
      auto q = [&](int k) {
        const auto& a = c.map[e].points[loc.vertices[k]];
        return Eigen::Vector2d(exact::unsnap(a.x), exact::unsnap(a.y));
      };
      Eigen::Matrix2d Q;
      Q.col(0) = q(1) - q(0);
      Q.col(1) = q(2) - q(0);
      Mat32 P;
      P.col(0) = c.position[e][loc.vertices[1]] - c.position[e][loc.vertices[0]];
      P.col(1) = c.position[e][loc.vertices[2]] - c.position[e][loc.vertices[0]];
      if (!(std::abs(Q.determinant()) > 0)) return false;
      jacobian[e] = P * Q.inverse();
    }
    return true;
  }

  // The edge's length against the target, in the end where it is longer.
  double relative_length(int a, int b) const {
    return std::max((pos_[0][a] - pos_[0][b]).norm() / length_[0], (pos_[1][a] - pos_[1][b]).norm() / length_[1]);
  }

  // Whether a triangle of the new shape `n` may stand where face `f` (its overlay normal) was, at
  // both ends: not degenerate and turned by at most 45 degrees.
  bool turns_little(const std::array<int, 3>& n, int f) const {
    for (int e = 0; e < 2; ++e) {
      const Eigen::Vector3d nn = normal(pos_[e][n[0]], pos_[e][n[1]], pos_[e][n[2]]);
      if (!(nn.norm() > 0) || nn.normalized().dot(original_normal_[e][f]) < kMaxTurn) return false;
    }
    return true;
  }

  double smallest_of(const std::array<int, 3>& t) const {
    double s = M_PI;
    for (int e = 0; e < 2; ++e) s = std::min(s, smallest_angle(pos_[e][t[0]], pos_[e][t[1]], pos_[e][t[2]]));
    return s;
  }

  // Whether every overlay vertex of `pts` (a sample of both inputs, at its exact position) lies
  // within the tolerance of one of the triangles `tris` at both ends; `owner` gets that triangle
  // (the nearest by the sum of relative distances).
  // `hint` (empty, or per point a triangle index or -1): a triangle to try first, usually the one
  // that replaces the point's owner; it keeps the point when it holds it.
  bool within_tolerance(const std::vector<int>& pts, const std::vector<std::array<int, 3>>& tris,
                        std::vector<int>& owner, const std::vector<int>& hint = {}) const {
    // One triangle must hold the point at both ends: it owns the point, and any later change of
    // that triangle checks the point again (nearest per end could be two triangles, and a change
    // of the one that does not own it would go unchecked).
    const std::vector<Eigen::Vector3d>* sample[2] = {&exact_.source_position, &exact_.target_position};
    owner.assign(pts.size(), -1);
    auto holds = [&](int i, const std::array<int, 3>& t) {
      return point_triangle_within((*sample[0])[pts[i]], pos_[0][t[0]], pos_[0][t[1]], pos_[0][t[2]], tolerance_[0]) &&
             point_triangle_within((*sample[1])[pts[i]], pos_[1][t[0]], pos_[1][t[1]], pos_[1][t[2]], tolerance_[1]);
    };
    for (size_t i = 0; i < pts.size(); ++i) {
      if (i < hint.size() && hint[i] >= 0 && holds(static_cast<int>(i), tris[hint[i]])) {
        owner[i] = hint[i];
        continue;
      }
      double best_sum = INFINITY;
      for (size_t k = 0; k < tris.size(); ++k) {
        // The target end only where the source end is within the tolerance.
        const auto& t = tris[k];
        double d[2];
        if (!point_triangle_within((*sample[0])[pts[i]], pos_[0][t[0]], pos_[0][t[1]], pos_[0][t[2]], tolerance_[0]) ||
            !point_triangle_within((*sample[1])[pts[i]], pos_[1][t[0]], pos_[1][t[1]], pos_[1][t[2]], tolerance_[1]))
          continue;
        d[0] = point_triangle_distance((*sample[0])[pts[i]], pos_[0][t[0]], pos_[0][t[1]], pos_[0][t[2]]);
        d[1] = point_triangle_distance((*sample[1])[pts[i]], pos_[1][t[0]], pos_[1][t[1]], pos_[1][t[2]]);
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

  // The overlay vertex v as a sample still to cover, if it is one: an overlay vertex that has not
  // moved (a moved one was handed to a face when it moved).
  bool is_sample(int v) const { return v < n_exact_ && !moved_[v]; }

  // Half-edge collapse of h (its start vertex into its end vertex), if every check passes.
  bool try_collapse(OpenMesh::HalfedgeHandle h, double longest = 4.0 / 3.0) {
    const auto u = m_.from_vertex_handle(h), v = m_.to_vertex_handle(h);
    if (locked_[u.idx()]) return false;
    if (on_feature_[u.idx()]) {
      // Along its side only: into one of exactly two feature neighbours (the side's own).
      if (!on_feature_[v.idx()]) return false;
      int along = 0;
      for (auto w : m_.vv_range(u)) along += on_feature_[w.idx()];
      if (along != 2) return false;
    }
    const int gone[2] = {m_.face_handle(h).idx(), m_.face_handle(m_.opposite_halfedge_handle(h)).idx()};
    // The cheap checks first, face by face of the new fan: edge lengths, turning, orientation in
    // the chart.
    auto& fan = scratch_.fan;
    auto& fan_faces = scratch_.fan_faces;
    fan.clear();
    fan_faces.clear();
    for (auto f : m_.vf_range(u)) {
      if (f.idx() == gone[0] || f.idx() == gone[1]) continue;  // removed by the collapse
      auto n = corners(f);
      for (auto& x : n)
        if (x == u.idx()) x = v.idx();
      for (int k = 0; k < 3; ++k)
        if (n[k] == v.idx() && relative_length(n[k], n[(k + 1) % 3]) > longest) return false;
      if (!turns_little(n, f.idx())) return false;
      if (charts_ && !ccw_in_chart(f.idx(), n, -1, nullptr, {gone[0], gone[1]})) return false;
      fan.push_back(n);
      fan_faces.push_back(f.idx());
    }
    if (fan.empty()) return false;
    // Angles of the new fan under the floor only where the old fan had smaller ones.
    for (int e = 0; e < 2; ++e) {
      double smallest = M_PI;
      for (const auto& n : fan) smallest = std::min(smallest, smallest_angle(pos_[e][n[0]], pos_[e][n[1]], pos_[e][n[2]]));
      if (smallest >= kAngleFloor) continue;
      double old_smallest = M_PI;
      for (auto f : m_.vf_range(u)) {
        const auto t = corners(f);
        old_smallest = std::min(old_smallest, smallest_angle(pos_[e][t[0]], pos_[e][t[1]], pos_[e][t[2]]));
      }
      if (smallest < old_smallest) return false;
    }
    // The topological test (OpenMesh's link condition) after the cheap geometric ones, which reject
    // most candidates and only read the mesh.
    if (!m_.is_collapse_ok(h)) return false;
    // The samples of the old fan (and u itself), each first tried against the face that replaces
    // its owner.
    auto& pts = scratch_.pts;
    auto& hint = scratch_.hint;
    pts.clear();
    hint.clear();
    if (is_sample(u.idx())) pts.push_back(u.idx()), hint.push_back(-1);
    int k = 0;
    for (auto f : m_.vf_range(u)) {
      const bool removed = f.idx() == gone[0] || f.idx() == gone[1];
      pts.insert(pts.end(), points_[f.idx()].begin(), points_[f.idx()].end());
      hint.resize(pts.size(), removed ? -1 : k);
      k += !removed;
    }
    auto& owner = scratch_.owner;
    if (!within_tolerance(pts, fan, owner, hint)) return false;
    // The fan's corners in its charts (v's point from the faces the collapse removes), all found
    // before anything changes.
    auto& fan_corners = scratch_.corners;
    fan_corners.resize(fan.size());
    if (charts_)
      for (size_t i = 0; i < fan.size(); ++i)
        if (!chart_corners(fan_faces[i], fan[i], {gone[0], gone[1]}, fan_corners[i])) return false;
    if (charts_)
      for (size_t i = 0; i < fan.size(); ++i) corner_[fan_faces[i]] = fan_corners[i];
    m_.collapse(h);
    --alive_;
    for (int f : fan_faces) points_[f].clear();
    for (size_t i = 0; i < pts.size(); ++i) points_[fan_faces[owner[i]]].push_back(pts[i]);
    return true;
  }

  // Collapses edges shorter than 0.8 of the target, shortest first: the first time (`to_budget`)
  // until the budget is reached, later all of them.
  void collapse_pass(RemeshResult& out, bool to_budget) {
    // Shortest first, by buckets of 1/1024 of the range (an exact heap of millions of entries spent
    // most of the pass's own time in cache misses); entries carry the stamp of their start vertex.
    constexpr int kBuckets = 1024;
    constexpr double kShort = 0.8;
    std::vector<std::vector<std::pair<int, int>>> bucket(kBuckets);
    int lowest = kBuckets;
    std::vector<int> stamp(m_.n_vertices(), 0);
    auto push = [&](OpenMesh::HalfedgeHandle h) {
      const auto a = m_.from_vertex_handle(h), b = m_.to_vertex_handle(h);
      const double l = relative_length(a.idx(), b.idx());
      if (!(l < kShort)) return;
      const int k = std::min(kBuckets - 1, static_cast<int>(l * (kBuckets / kShort)));
      bucket[k].emplace_back(h.idx(), stamp[a.idx()]);
      bucket[k].emplace_back(m_.opposite_halfedge_handle(h).idx(), stamp[b.idx()]);
      lowest = std::min(lowest, k);
    };
    for (auto e : m_.edges())
      if (!m_.status(e).deleted()) push(m_.halfedge_handle(e, 0));
    while (!to_budget || alive_ > budget_) {
      while (lowest < kBuckets && bucket[lowest].empty()) ++lowest;
      if (lowest == kBuckets) break;
      const auto [hi, s] = bucket[lowest].back();
      bucket[lowest].pop_back();
      const auto h = m_.halfedge_handle(hi);
      if (m_.status(m_.edge_handle(h)).deleted()) continue;
      const auto u = m_.from_vertex_handle(h), v = m_.to_vertex_handle(h);
      if (m_.status(u).deleted() || stamp[u.idx()] != s) continue;
      if (!try_collapse(h)) continue;
      ++out.collapses;
      // The edges around v changed length; entries of other edges stay valid (a collapse there
      // that was refused is tried again only when it becomes an edge around a later v).
      ++stamp[v.idx()];
      for (auto g : m_.voh_range(v)) push(g);
    }
  }

  // Slivers, whatever their edges' lengths: a triangle with an angle under 10 degrees at either end
  // loses its shortest edge there by a collapse (either way), under the usual checks, except that
  // the new edges may reach twice the target length.
  int sliver_pass(RemeshResult& out) {
    int removed = 0;
    const double sliver = 10.0 * M_PI / 180.0;
    const size_t n_faces = m_.n_faces();
    for (size_t fi = 0; fi < n_faces; ++fi) {
      const auto f = m_.face_handle(static_cast<int>(fi));
      if (m_.status(f).deleted() || null_face_[fi]) continue;
      const auto t = corners(f);
      for (int e = 0; e < 2; ++e) {
        if (smallest_angle(pos_[e][t[0]], pos_[e][t[1]], pos_[e][t[2]]) >= sliver) continue;
        OpenMesh::HalfedgeHandle shortest;  // at this end
        double best = INFINITY;
        for (auto h : m_.fh_range(f)) {
          const double l = (pos_[e][m_.from_vertex_handle(h).idx()] - pos_[e][m_.to_vertex_handle(h).idx()]).norm();
          if (l < best) best = l, shortest = h;
        }
        if (try_collapse(shortest, 2.0) || try_collapse(m_.opposite_halfedge_handle(shortest), 2.0)) {
          ++removed;
          ++out.collapses;
        }
        break;
      }
    }
    return removed;
  }

  // Splits edges longer than 4/3 of the target at the midpoint of their chart (a point of the map,
  // on both surfaces), while the mesh stays under 1.25 times the budget.
  int split_pass() {
    int splits = 0;
    const int limit = budget_ + budget_ / 4;
    const size_t n_edges = m_.n_edges();
    for (size_t ei = 0; ei < n_edges && alive_ < limit; ++ei) {
      const auto e = m_.edge_handle(static_cast<int>(ei));
      if (m_.status(e).deleted() || m_.is_boundary(e)) continue;
      const auto h = m_.halfedge_handle(e, 0), o = m_.halfedge_handle(e, 1);
      const int a = m_.from_vertex_handle(h).idx(), b = m_.to_vertex_handle(h).idx();
      if (relative_length(a, b) <= 4.0 / 3.0) continue;
      const int f0 = m_.face_handle(h).idx(), f1 = m_.face_handle(o).idx();
      const int chart = chart_[f0];
      if (chart < 0 || chart_[f1] != chart || null_face_[f0] || null_face_[f1]) continue;
      const int c = m_.to_vertex_handle(m_.next_halfedge_handle(h)).idx();
      const int d = m_.to_vertex_handle(m_.next_halfedge_handle(o)).idx();
      const Eigen::Vector2d* ua = uv_of(f0, a);
      const Eigen::Vector2d* ub = uv_of(f0, b);
      if (!ua || !ub) continue;
      const Eigen::Vector2d mid = 0.5 * (*ua + *ub);
      Eigen::Vector3d x[2];
      Mat32 jacobian[2];
      if (!evaluate(chart, mid, x, jacobian)) continue;
      // (a, b, c) and (b, a, d) become (a, n, c), (n, b, c), (b, n, d), (n, a, d).
      const int n = static_cast<int>(pos_[0].size());
      for (int k = 0; k < 2; ++k) pos_[k].push_back(x[k]);
      const std::array<std::array<int, 3>, 4> tris = {{{a, n, c}, {n, b, c}, {b, n, d}, {n, a, d}}};
      const int from[4] = {f0, f0, f1, f1};
      bool ok = true;
      for (int k = 0; k < 4 && ok; ++k) ok = turns_little(tris[k], from[k]);
      std::vector<int> pts = points_[f0], owner;
      pts.insert(pts.end(), points_[f1].begin(), points_[f1].end());
      ok = ok && within_tolerance(pts, {tris.begin(), tris.end()}, owner);
      if (!ok) {
        for (int k = 0; k < 2; ++k) pos_[k].pop_back();
        continue;
      }
      const auto corners_before = std::array<Corners, 2>{corner_[f0], corner_[f1]};
      const auto vh = m_.add_vertex(to_om(x[0]));
      MM_ASSERT(vh.idx() == n, "split vertex out of order");
      m_.split(e, vh);
      on_feature_.push_back(0);
      moved_.push_back(1);
      locked_.push_back(0);
      ++alive_;
      ++splits;
      const size_t nf = m_.n_faces();
      for (int k = 0; k < 2; ++k) original_normal_[k].resize(nf);
      null_face_.resize(nf, 0);
      component_.resize(nf, component_[f0]);
      chart_.resize(nf, chart);
      corner_.resize(nf);
      points_.resize(nf);
      const Eigen::Vector3d normal_of[2][2] = {{original_normal_[0][f0], original_normal_[1][f0]},
                                               {original_normal_[0][f1], original_normal_[1][f1]}};
      points_[f0].clear();
      points_[f1].clear();
      for (auto g : m_.vf_range(vh)) {
        const auto t = corners(g);
        // Which of the four it is: rotate to start at n and compare.
        int which = -1;
        for (int k = 0; k < 4; ++k)
          for (int r = 0; r < 3; ++r)
            if (t[r] == tris[k][0] && t[(r + 1) % 3] == tris[k][1] && t[(r + 2) % 3] == tris[k][2]) which = k;
        MM_ASSERT(which >= 0, "edge split gave an unexpected face");
        const int side = which < 2 ? 0 : 1;
        for (int k = 0; k < 2; ++k) original_normal_[k][g.idx()] = normal_of[side][k];
        null_face_[g.idx()] = 0;
        component_[g.idx()] = component_[from[which]];
        chart_[g.idx()] = chart;
        Corners cs;
        for (int k = 0; k < 3; ++k) {
          if (t[k] == n) {
            cs[k] = {n, mid};
            continue;
          }
          const Eigen::Vector2d* uv = uv_in(corners_before[side], t[k]);
          MM_ASSERT(uv, "edge split lost a corner's chart point");
          cs[k] = {t[k], *uv};
        }
        corner_[g.idx()] = cs;
        points_[g.idx()].clear();
        for (size_t i = 0; i < pts.size(); ++i)
          if (owner[i] == which) points_[g.idx()].push_back(pts[i]);
      }
    }
    return splits;
  }

  // Shape energy of a triangle at one end: (|ab|^2 + |bc|^2 + |ca|^2) / (4 sqrt 3 area), 1 for an
  // equilateral triangle, growing without bound as an angle closes; with its gradient with respect
  // to corner a when `gradient` is given.
  static double shape_energy(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                             Eigen::Vector3d* gradient = nullptr) {
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double area = 0.5 * n.norm();
    if (!(area > 0)) return INFINITY;
    const double sum = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
    const double k = 1.0 / (4.0 * std::sqrt(3.0));
    if (gradient) {
      const Eigen::Vector3d d_sum = 2.0 * (a - b) + 2.0 * (a - c);
      const Eigen::Vector3d d_area = 0.5 * n.normalized().cross(c - b);
      *gradient = k * (d_sum * area - sum * d_area) / (area * area);
    }
    return k * sum / area;
  }

  // The ring's shape energy at both ends with vertex v where pos_ has it (each triangle in the
  // mesh's order), and its gradient with respect to v's position per end.
  double ring_energy(int v, const std::vector<std::array<int, 3>>& tris, Eigen::Vector3d* gradient = nullptr) const {
    double total = 0;
    for (int e = 0; e < 2; ++e) {
      if (gradient) gradient[e].setZero();
      for (const auto& t : tris) {
        int k = 0;
        while (t[k] != v) ++k;
        Eigen::Vector3d g;
        total += shape_energy(pos_[e][t[k]], pos_[e][t[(k + 1) % 3]], pos_[e][t[(k + 2) % 3]], gradient ? &g : nullptr);
        if (gradient) gradient[e] += g;
      }
    }
    return total;
  }

  // Tangential relaxation (the smoothing step of isotropic remeshing, here towards well-shaped
  // triangles at both ends): each vertex inside a chart moves in the chart's domain down the
  // gradient of its ring's shape energy at both ends (through the map's derivatives, scaled by the
  // metric they induce), by at most a fifth of its shortest ring edge; kept where the energy drops,
  // the ring stays counter-clockwise in the domain, turns little and keeps every sample within the
  // tolerance.
  int relax_pass() {
    int moved = 0;
    std::vector<int> ring;
    std::vector<std::array<int, 3>> tris;
    for (auto vh : m_.vertices()) {
      const int v = vh.idx();
      if (m_.status(vh).deleted() || locked_[v] || on_feature_[v]) continue;
      int chart = -1;
      bool ok = true;
      ring.clear();
      for (auto f : m_.vf_range(vh)) {
        const int c = chart_[f.idx()];
        if (c < 0 || null_face_[f.idx()] || (chart >= 0 && c != chart)) ok = false;
        chart = c;
        ring.push_back(f.idx());
      }
      if (!ok || chart < 0 || ring.size() < 3) continue;
      const Eigen::Vector2d* at = uv_of(ring[0], v);
      if (!at) continue;
      const Eigen::Vector2d p0 = *at;
      Eigen::Vector3d x[2];
      Mat32 jacobian[2];
      if (!evaluate(chart, p0, x, jacobian)) continue;
      tris.clear();
      for (int f : ring) tris.push_back(corners(m_.face_handle(f)));
      Eigen::Vector3d gradient[2];
      const double before = ring_energy(v, tris, gradient);
      if (!std::isfinite(before)) continue;
      Eigen::Matrix2d metric = Eigen::Matrix2d::Zero();
      Eigen::Vector2d g = Eigen::Vector2d::Zero();
      double shortest = INFINITY;
      for (int e = 0; e < 2; ++e) {
        const double w = 1.0 / (length_[e] * length_[e]);
        metric += w * jacobian[e].transpose() * jacobian[e];
        g += jacobian[e].transpose() * gradient[e];
      }
      for (auto w : m_.vv_range(vh))
        for (int e = 0; e < 2; ++e) shortest = std::min(shortest, (pos_[e][w.idx()] - pos_[e][v]).norm() / length_[e]);
      if (!(std::abs(metric.determinant()) > 1e-30 * metric.squaredNorm())) continue;
      Eigen::Vector2d dir = -(metric.inverse() * g);
      // The step's length in the metric (relative to the target length at both ends).
      const double len = std::sqrt(dir.dot(metric * dir));
      if (!(len > 0)) continue;
      dir *= 0.2 * shortest / len;
      std::vector<int> pts, owner, hint;
      if (is_sample(v)) pts.push_back(v), hint.push_back(-1);
      for (size_t i = 0; i < ring.size(); ++i) {
        pts.insert(pts.end(), points_[ring[i]].begin(), points_[ring[i]].end());
        hint.resize(pts.size(), static_cast<int>(i));
      }
      const Eigen::Vector3d keep[2] = {pos_[0][v], pos_[1][v]};
      for (const double s : {1.0, 0.5, 0.25}) {
        const Eigen::Vector2d p1 = p0 + s * dir;
        bool fine = true;
        for (size_t i = 0; i < ring.size() && fine; ++i) fine = ccw_in_chart(ring[i], tris[i], v, &p1);
        if (!fine || !evaluate(chart, p1, x, jacobian)) continue;
        for (int e = 0; e < 2; ++e) pos_[e][v] = x[e];
        for (size_t i = 0; i < ring.size() && fine; ++i) fine = turns_little(tris[i], ring[i]);
        fine = fine && ring_energy(v, tris) < before && within_tolerance(pts, tris, owner, hint);
        if (!fine) {
          for (int e = 0; e < 2; ++e) pos_[e][v] = keep[e];
          continue;
        }
        for (int f : ring) {
          points_[f].clear();
          for (auto& c : corner_[f])
            if (c.vertex == v) c.uv = p1;
        }
        for (size_t i = 0; i < pts.size(); ++i) points_[ring[owner[i]]].push_back(pts[i]);
        moved_[v] = 1;
        ++moved;
        break;
      }
    }
    return moved;
  }

  int flip_pass() {
    int flips = 0;
    for (auto e : m_.edges()) {
      if (m_.status(e).deleted() || m_.is_boundary(e) || !m_.is_flip_ok(e)) continue;
      const auto h = m_.halfedge_handle(e, 0), o = m_.halfedge_handle(e, 1);
      const int a = m_.from_vertex_handle(h).idx(), b = m_.to_vertex_handle(h).idx();
      if (locked_[a] && locked_[b]) continue;
      const auto f0 = m_.face_handle(h), f1 = m_.face_handle(o);
      if (null_face_[f0.idx()] || null_face_[f1.idx()] || component_[f0.idx()] != component_[f1.idx()]) continue;
      // Within one chart; without charts, never an edge between two feature vertices (it may be a
      // patch side).
      if (charts_ ? chart_[f0.idx()] != chart_[f1.idx()] : on_feature_[a] && on_feature_[b]) continue;
      const int c = m_.to_vertex_handle(m_.next_halfedge_handle(h)).idx();
      const int d = m_.to_vertex_handle(m_.next_halfedge_handle(o)).idx();
      // (a, b, c) and (b, a, d) become (a, d, c) and (d, b, c).
      const std::array<int, 3> n0 = {a, d, c}, n1 = {d, b, c};
      if (charts_ && !(ccw_in_chart(f0.idx(), n0, -1, nullptr, {f1.idx()}) &&
                       ccw_in_chart(f0.idx(), n1, -1, nullptr, {f1.idx()})))
        continue;
      // Both new triangles turn little from the quad's overlay normal at both ends, and the smallest
      // angle over both ends grows.
      bool turns = true;
      for (int x = 0; x < 2 && turns; ++x) {
        const auto& p = pos_[x];
        const Eigen::Vector3d reference = original_normal_[x][f0.idx()] + original_normal_[x][f1.idx()];
        for (const auto& n : {n0, n1}) {
          const Eigen::Vector3d nn = normal(p[n[0]], p[n[1]], p[n[2]]);
          if (!(nn.norm() > 0) || !(reference.norm() > 0) || nn.normalized().dot(reference.normalized()) < kMaxTurn)
            turns = false;
        }
      }
      if (!turns) continue;
      const double before = std::min(smallest_of({a, b, c}), smallest_of({b, a, d}));
      if (std::min(smallest_of(n0), smallest_of(n1)) <= before + 1e-6) continue;
      std::vector<int> pts = points_[f0.idx()];
      pts.insert(pts.end(), points_[f1.idx()].begin(), points_[f1.idx()].end());
      std::vector<int> owner;
      if (!within_tolerance(pts, {n0, n1}, owner)) continue;
      const auto corners0 = corner_[f0.idx()], corners1 = corner_[f1.idx()];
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
      if (charts_) {
        auto find = [&](int v) {
          const Eigen::Vector2d* uv = uv_in(corners0, v);
          if (!uv) uv = uv_in(corners1, v);
          MM_ASSERT(uv, "edge flip lost a corner's chart point");
          return *uv;
        };
        for (int k = 0; k < 2; ++k) {
          const auto& n = k == 0 ? n0 : n1;
          for (int q = 0; q < 3; ++q) corner_[face_of[k].idx()][q] = {n[q], find(n[q])};
        }
      }
      points_[g0.idx()].clear();
      points_[g1.idx()].clear();
      for (size_t i = 0; i < pts.size(); ++i) points_[face_of[owner[i]].idx()].push_back(pts[i]);
      ++flips;
    }
    return flips;
  }

  // The surviving vertices and faces as a new mesh, with the overlay's attributes; a vertex that
  // moved or was added by a split is a refinement vertex of no input.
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
      const bool same = o < n_exact_ && !moved_[o];
      out.origin.push_back(same ? exact_.origin[o] : MetaVertexOrigin::kRefinement);
      out.source_vertex.push_back(same ? exact_.source_vertex[o] : -1);
      out.target_vertex.push_back(same ? exact_.target_vertex[o] : -1);
      out.on_feature.push_back(on_feature_[o]);
    }
    for (auto f : m_.faces()) {
      if (m_.status(f).deleted()) continue;
      const auto t = corners(f);
      const auto added = out.mesh.add_face(out.mesh.vertex_handle(index[t[0]]), out.mesh.vertex_handle(index[t[1]]),
                                           out.mesh.vertex_handle(index[t[2]]));
      MM_ASSERT(added.is_valid(), "the remesh is not a manifold surface");
      out.face_component.push_back(component_[f.idx()]);
    }
    return out;
  }

  const MetaMesh& exact_;
  TriMesh m_;
  const int n_exact_;
  const MetaCharts* charts_ = nullptr;
  std::array<std::vector<std::unique_ptr<PointLocator>>, 2> locator_;  // per end, per chart
  std::array<std::vector<Eigen::Vector3d>, 2> pos_;  // per vertex, at each end (splits append)
  std::array<std::vector<Eigen::Vector3d>, 2> original_normal_;
  std::vector<char> locked_, on_feature_, moved_;    // per vertex
  std::vector<char> null_face_;                      // per face
  std::vector<int> component_, chart_;               // per face
  std::vector<Corners> corner_;  // per face: its corners in its chart
  std::vector<std::vector<int>> points_;  // per face: the overlay vertices (samples) it must stay near
  double tolerance_[2] = {0, 0}, length_[2] = {1, 1};
  int budget_ = 0, alive_ = 0;
  // Buffers of try_collapse, kept between calls.
  struct {
    std::vector<std::array<int, 3>> fan;
    std::vector<int> fan_faces, pts, hint, owner;
    std::vector<Corners> corners;
  } scratch_;
};

}  // namespace

RemeshResult remesh_meta_mesh(const MetaMesh& exact, const std::vector<char>& null_node, const RemeshOptions& options) {
  if (options.vertices <= 0) throw Error(cat("the remesh's vertex budget must be positive (got ", options.vertices, ")"));
  if (!(options.tolerance > 0)) throw Error(cat("the remesh's tolerance must be positive (got ", options.tolerance, ")"));
  if (exact.n_vertices() == 0) return {exact};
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
