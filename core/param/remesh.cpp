#include "core/param/remesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <atomic>
#include <functional>
#include <memory>
#include <optional>

#include "core/base/error.h"
#include "core/base/two_threads.h"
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

// What the pieces of one remesh share, read-only (the two regions remeshed on two threads and the
// seam between them read it at once): the overlay, its charts and their point locators, the
// tolerance and the target lengths of both ends, and per overlay element what the pieces start
// from.
struct Shared {
  Shared(const MetaMesh& exact, const std::vector<char>& null_node, const RemeshOptions& options) : exact(exact) {
    const size_t nv = exact.n_vertices(), nf = exact.n_faces();
    const MetaCharts* c = exact.charts.get();
    if (c && c->face_chart.size() == nf && c->face_corners.size() == nf) {
      charts = c;
      for (const auto& chart : c->charts)
        for (int e = 0; e < 2; ++e) locator[e].push_back(std::make_unique<PointLocator>(chart.map[e]));
    }
    const std::vector<Eigen::Vector3d>* pos[2] = {&exact.source_position, &exact.target_position};
    for (int e = 0; e < 2; ++e) {
      Eigen::Vector3d lo = (*pos[e])[0], hi = lo;
      for (const auto& p : *pos[e]) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      tolerance[e] = options.tolerance * (hi - lo).norm();
      normal[e].resize(nf);
    }
    null_face.assign(nf, 0);
    need.assign(nf, 0);
    double area[2] = {0, 0};
    std::vector<std::array<double, 2>> face_area(nf);
    for (auto f : exact.mesh.faces()) {
      std::array<int, 3> t;
      int k = 0;
      for (auto v : exact.mesh.fv_range(f)) t[k++] = v.idx();
      const int node = exact.face_component[f.idx()];
      null_face[f.idx()] = node >= 0 && node < static_cast<int>(null_node.size()) && null_node[node];
      for (int e = 0; e < 2; ++e) {
        const Eigen::Vector3d n = mm::normal((*pos[e])[t[0]], (*pos[e])[t[1]], (*pos[e])[t[2]]);
        face_area[f.idx()][e] = 0.5 * n.norm();
        area[e] += face_area[f.idx()][e];
        normal[e][f.idx()] = n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero();
      }
    }
    // The target edge length of an equilateral mesh with the budget's vertex count (2 triangles
    // per vertex), per end.
    for (int e = 0; e < 2; ++e) length[e] = std::sqrt(2 * area[e] / (std::sqrt(3.0) * std::max(options.vertices, 4)));
    // Where a region is larger at one end (relative to that end's whole area) than at the other,
    // its edges are longer there, and at the budget's target length the mesh would need more
    // vertices than the budget: the lengths grow by the density the two ends need together.
    double total_need = 0;
    for (size_t f = 0; f < nf; ++f) {
      for (int e = 0; e < 2; ++e) need[f] = std::max(need[f], face_area[f][e] / (area[e] > 0 ? area[e] : 1.0));
      total_need += need[f];
    }
    for (int e = 0; e < 2; ++e) length[e] *= std::sqrt(std::max(1.0, total_need));
    keep.assign(nv, 0);
    for (int v : options.keep)
      if (v >= 0 && v < static_cast<int>(nv)) keep[v] = 1;
  }

  const MetaMesh& exact;
  const MetaCharts* charts = nullptr;
  std::array<std::vector<std::unique_ptr<PointLocator>>, 2> locator;  // per end, per chart
  double tolerance[2] = {0, 0}, length[2] = {1, 1};
  std::vector<char> null_face;                         // per overlay face
  std::array<std::vector<Eigen::Vector3d>, 2> normal;  // per overlay face, per end: its unit normal
  std::vector<double> need;  // per overlay face: its share of the larger relative area of its two ends
  std::vector<char> keep;    // per overlay vertex: RemeshOptions::keep
  // Set when the progress callback threw (a cancel) on one thread: the other stops too.
  mutable std::atomic<bool> stop{false};
};

// What the region that did not cancel throws when the other did (remesh_meta_mesh rethrows the
// callback's own exception, which on_two_threads gives precedence).
struct Stopped {};

// One piece of the mesh being remeshed (the whole overlay, one of two regions of it, or the two
// regions' results glued back together), with what the operations track per vertex and per face.
struct Piece {
  TriMesh mesh;
  std::array<std::vector<Eigen::Vector3d>, 2> pos;  // per vertex, at each end
  std::vector<int> overlay;                          // per vertex: its overlay vertex, -1 if a split added it
  std::vector<char> on_feature, moved;               // per vertex
  std::vector<char> active;  // per vertex: operations may touch it (empty: all may); the seam's pass
  std::array<std::vector<Eigen::Vector3d>, 2> original_normal;  // per face: the overlay face it started as
  std::vector<char> null_face;                                  // per face
  std::vector<int> component, chart;                            // per face
  std::vector<Corners> corner;                                  // per face: its corners in its chart
  std::vector<std::vector<int>> points;  // per face: the overlay vertices (samples) it must stay near
};

// The whole overlay as one piece.
Piece whole_overlay(const Shared& s) {
  const MetaMesh& x = s.exact;
  const size_t nv = x.n_vertices(), nf = x.n_faces();
  Piece p;
  p.mesh = x.mesh;
  p.pos = {x.source_position, x.target_position};
  p.overlay.resize(nv);
  for (size_t v = 0; v < nv; ++v) p.overlay[v] = static_cast<int>(v);
  p.on_feature = x.on_feature;
  p.moved.assign(nv, 0);
  p.original_normal = s.normal;
  p.null_face = s.null_face;
  p.component = x.face_component;
  if (s.charts) {
    p.chart = s.charts->face_chart;
    p.corner = s.charts->face_corners;
  } else {
    p.chart.assign(nf, -1);
    p.corner.resize(nf);
  }
  p.points.resize(nf);
  return p;
}

// The overlay faces `faces` as a piece of their own: where it meets the rest of the mesh it has a
// boundary, whose vertices the Remesher keeps (so the two regions of a parallel remesh agree there).
// None if the faces do not make a surface OpenMesh takes (two fans of the region meeting at a vertex
// of the other, in an order it cannot link).
std::optional<Piece> overlay_region(const Shared& s, const std::vector<int>& faces) {
  const MetaMesh& x = s.exact;
  Piece p;
  std::vector<int> local(x.n_vertices(), -1);
  for (int f : faces)
    for (auto v : x.mesh.fv_range(x.mesh.face_handle(f)))
      if (local[v.idx()] < 0) {
        local[v.idx()] = static_cast<int>(p.overlay.size());
        p.overlay.push_back(v.idx());
      }
  const size_t nv = p.overlay.size(), nf = faces.size();
  p.mesh.reserve(nv, 3 * nf / 2 + nv, nf);
  for (int e = 0; e < 2; ++e) p.pos[e].reserve(nv), p.original_normal[e].reserve(nf);
  for (int o : p.overlay) {
    p.mesh.add_vertex(x.mesh.point(x.mesh.vertex_handle(o)));
    p.pos[0].push_back(x.source_position[o]);
    p.pos[1].push_back(x.target_position[o]);
    p.on_feature.push_back(x.on_feature[o]);
  }
  p.moved.assign(nv, 0);
  p.corner.resize(nf);
  p.points.resize(nf);
  for (size_t i = 0; i < nf; ++i) {
    const int f = faces[i];
    std::array<VertexHandle, 3> t;
    int k = 0;
    for (auto v : x.mesh.fv_range(x.mesh.face_handle(f))) t[k++] = p.mesh.vertex_handle(local[v.idx()]);
    const auto added = p.mesh.add_face(t[0], t[1], t[2]);
    if (!added.is_valid() || added.idx() != static_cast<int>(i)) return std::nullopt;
    for (int e = 0; e < 2; ++e) p.original_normal[e].push_back(s.normal[e][f]);
    p.null_face.push_back(s.null_face[f]);
    p.component.push_back(x.face_component[f]);
    p.chart.push_back(s.charts ? s.charts->face_chart[f] : -1);
    if (s.charts) {
      p.corner[i] = s.charts->face_corners[f];
      for (auto& c : p.corner[i])
        if (c.vertex >= 0) c.vertex = local[c.vertex];  // a face without a chart has no corners there
    }
  }
  return p;
}

class Remesher {
 public:
  // `budget`: this piece's share of the vertex budget. `region`: the piece is one of two remeshed
  // apart; its boundary, where it meets the other, stays as it is, and no edge joins two of its
  // boundary vertices that did not already (the other region could make the same edge, and the two
  // would not glue).
  Remesher(const Shared& shared, Piece piece, int budget, bool region)
      : region_(region), shared_(shared), exact_(shared.exact), charts_(shared.charts), locator_(shared.locator),
        m_(std::move(piece.mesh)), pos_(std::move(piece.pos)), original_normal_(std::move(piece.original_normal)),
        on_feature_(std::move(piece.on_feature)), moved_(std::move(piece.moved)), active_(std::move(piece.active)),
        null_face_(std::move(piece.null_face)), overlay_(std::move(piece.overlay)),
        component_(std::move(piece.component)), chart_(std::move(piece.chart)), corner_(std::move(piece.corner)),
        points_(std::move(piece.points)) {
    for (int e = 0; e < 2; ++e) {
      tolerance_[e] = shared.tolerance[e];
      length_[e] = shared.length[e];
    }
    locked_.assign(m_.n_vertices(), 0);
    for (auto v : m_.vertices()) {
      if (m_.status(v).deleted()) continue;
      int component = -2;
      bool several = false, null = false;
      for (auto f : m_.vf_range(v)) {
        const int c = component_[f.idx()];
        if (component != -2 && c != component) several = true;
        component = c;
        null = null || null_face_[f.idx()];
      }
      // A vertex where a source and a target vertex meet on a feature is a patch corner (a feature
      // vertex among them): kept. Other feature vertices lie on a patch side or a component
      // boundary and may only slide along it (try_collapse).
      const int o = overlay_[v.idx()];
      const bool corner = on_feature_[v.idx()] && o >= 0 && exact_.origin[o] == MetaVertexOrigin::kBothVertices;
      locked_[v.idx()] = corner || (several && !on_feature_[v.idx()]) || null || m_.is_boundary(v) ||
                         (o >= 0 && !moved_[v.idx()] && shared.keep[o]);
    }
    budget_ = budget;
    alive_ = 0;
    for (auto v : m_.vertices()) alive_ += !m_.status(v).deleted();
  }

  // The whole remesh of one piece: down to the budget, then the rounds.
  void run() {
    coarsen();
    for (int k = 0; k < 4 && alive_ > budget_ + budget_ / 10; ++k) grow(std::sqrt(static_cast<double>(alive_) / budget_));
    rounds(4);
  }

  // Down to the budget from the overlay's resolution, shortest edges first.
  void coarsen() { collapse_pass(true); }

  // Where the two ends differ in scale or stretch, an edge short enough at one end is long at the
  // other, and the mesh stays above the budget: the target length grows (by `factor`) and the
  // collapses go on (run() and the parallel remesh call this a few times at most).
  void grow(double factor) {
    length_[0] *= factor;
    length_[1] *= factor;
    collapse_pass(true);
  }

  // Rounds in the manner of isotropic remeshing (Botsch and Kobbelt 2004), every operation judged
  // at both ends: long edges split inside a chart, short ones collapsed, flips towards larger
  // angles, tangential relaxation inside each chart's domain (the target length already allows for
  // the density both ends need, see Shared); then flips until none is left (three rounds at most).
  void rounds(int n) {
    for (int round = 0; round < n; ++round) {
      done_ = 0.45 + 0.5 * round / n;
      if (charts_) result_.splits += split_pass();
      collapse_pass(false);
      sliver_pass();
      result_.flips += flip_pass();
      if (charts_)
        for (int k = 0; k < 2; ++k) result_.relaxed += relax_pass();
    }
    done_ = 0.95;
    for (int round = 0; round < 3; ++round) {
      const int flips = flip_pass();
      result_.flips += flips;
      if (flips == 0) break;
    }
    done_ = 1;
    tick(true);
  }

  // Progress (issue 19): `report` (called on this thread only; it may throw to cancel) gets this
  // piece's share of the whole remesh, [lo, hi], as the passes go.
  void report_to(const std::function<void(double)>* report, double lo, double hi) {
    report_ = report;
    report_lo_ = lo;
    report_hi_ = hi;
  }

  int alive() const { return alive_; }
  const double* length() const { return length_; }
  void set_length(const double* length) { length_[0] = length[0], length_[1] = length[1]; }
  const RemeshResult& counts() const { return result_; }
  void add_counts(const RemeshResult& r) {
    result_.collapses += r.collapses;
    result_.flips += r.flips;
    result_.splits += r.splits;
    result_.relaxed += r.relaxed;
  }

  // The remeshed piece as the meta-mesh.
  RemeshResult finish() {
    result_.meta = finish_mesh();
    return std::move(result_);
  }

  // Two regions remeshed apart, glued back into one piece along the boundary they share (its
  // vertices are overlay vertices that neither moved). The vertices within `rings` rings of that
  // seam are the glued piece's active ones: the seam's pass works there only.
  // None if they do not glue into a manifold surface (not expected: the regions keep their
  // boundary, and make no edge between two of its vertices; the caller then remeshes the whole).
  static std::optional<Piece> glue(const Remesher& a, const Remesher& b, int rings) {
    Piece p;
    const size_t n_overlay = a.exact_.n_vertices();
    std::vector<int> at(n_overlay, -1);
    std::vector<char> seam;
    std::vector<int> index;
    for (const Remesher* r : {&a, &b}) {
      const auto& m = r->m_;
      index.assign(m.n_vertices(), -1);
      for (auto v : m.vertices()) {
        if (m.status(v).deleted()) continue;
        const int i = v.idx(), o = r->overlay_[i];
        const bool fixed = o >= 0 && !r->moved_[i];
        if (fixed && at[o] >= 0) {
          index[i] = at[o];
          seam[at[o]] = 1;
          continue;
        }
        index[i] = static_cast<int>(p.overlay.size());
        if (fixed) at[o] = index[i];
        p.mesh.add_vertex(to_om(r->pos_[0][i]));
        for (int e = 0; e < 2; ++e) p.pos[e].push_back(r->pos_[e][i]);
        p.overlay.push_back(o);
        p.on_feature.push_back(r->on_feature_[i]);
        p.moved.push_back(r->moved_[i]);
        seam.push_back(0);
      }
      for (auto f : m.faces()) {
        if (m.status(f).deleted()) continue;
        const int i = f.idx();
        const auto t = r->corners(f);
        const auto added = p.mesh.add_face(p.mesh.vertex_handle(index[t[0]]), p.mesh.vertex_handle(index[t[1]]),
                                           p.mesh.vertex_handle(index[t[2]]));
        if (!added.is_valid()) return std::nullopt;
        for (int e = 0; e < 2; ++e) p.original_normal[e].push_back(r->original_normal_[e][i]);
        p.null_face.push_back(r->null_face_[i]);
        p.component.push_back(r->component_[i]);
        p.chart.push_back(r->chart_[i]);
        Corners c = r->corner_[i];
        for (auto& x : c)
          if (x.vertex >= 0) x.vertex = index[x.vertex];
        p.corner.push_back(c);
        p.points.push_back(r->points_[i]);
      }
    }
    // The seam's neighbourhood, ring by ring.
    p.active = seam;
    for (int ring = 0; ring < rings; ++ring) {
      const auto last = p.active;
      for (auto v : p.mesh.vertices())
        if (last[v.idx()])
          for (auto w : p.mesh.vv_range(v)) p.active[w.idx()] = 1;
    }
    return p;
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
  bool is_sample(int v) const { return overlay_[v] >= 0 && !moved_[v]; }
  // Every few thousand steps of a pass (or now, `force`): a cancel asked for through the progress
  // callback stops this piece, and with it the other region's at its next tick.
  void tick(bool force = false) {
    if (!force && (++ticks_ & 4095) != 0) return;
    if (shared_.stop.load(std::memory_order_relaxed)) throw Stopped{};
    if (!report_ || !*report_) return;
    try {
      (*report_)(report_lo_ + (report_hi_ - report_lo_) * std::min(1.0, done_));
    } catch (...) {
      shared_.stop = true;
      throw;
    }
  }

  // Whether the operations may touch vertex v (everywhere but in the seam's pass).
  bool active(int v) const { return active_.empty() || active_[v]; }

  // Half-edge collapse of h (its start vertex into its end vertex), if every check passes.
  bool try_collapse(OpenMesh::HalfedgeHandle h, double longest = 4.0 / 3.0) {
    const auto u = m_.from_vertex_handle(h), v = m_.to_vertex_handle(h);
    if (locked_[u.idx()] || !active(u.idx())) return false;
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
    if (region_ && m_.is_boundary(v))
      for (auto w : m_.vv_range(u))
        if (w != v && m_.is_boundary(w) && !m_.find_halfedge(v, w).is_valid()) return false;
    // The samples of the old fan (and u itself), each first tried against the face that replaces
    // its owner.
    auto& pts = scratch_.pts;
    auto& hint = scratch_.hint;
    pts.clear();
    hint.clear();
    if (is_sample(u.idx())) pts.push_back(overlay_[u.idx()]), hint.push_back(-1);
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
  void collapse_pass(bool to_budget) {
    // Shortest first, by buckets of 1/1024 of the range (an exact heap of millions of entries spent
    // most of the pass's own time in cache misses); entries carry the stamp of their start vertex.
    constexpr int kBuckets = 1024;
    constexpr double kShort = 0.8;
    std::vector<std::vector<std::pair<int, int>>> bucket(kBuckets);
    int lowest = kBuckets;
    std::vector<int> stamp(m_.n_vertices(), 0);
    auto push = [&](OpenMesh::HalfedgeHandle h) {
      const auto a = m_.from_vertex_handle(h), b = m_.to_vertex_handle(h);
      if (!active(a.idx()) && !active(b.idx())) return;
      const double l = relative_length(a.idx(), b.idx());
      if (!(l < kShort)) return;
      const int k = std::min(kBuckets - 1, static_cast<int>(l * (kBuckets / kShort)));
      bucket[k].emplace_back(h.idx(), stamp[a.idx()]);
      bucket[k].emplace_back(m_.opposite_halfedge_handle(h).idx(), stamp[b.idx()]);
      lowest = std::min(lowest, k);
    };
    for (auto e : m_.edges())
      if (!m_.status(e).deleted()) push(m_.halfedge_handle(e, 0));
    const int start = alive_;
    while (!to_budget || alive_ > budget_) {
      if (to_budget && start > budget_) done_ = std::max(done_, 0.4 * (start - alive_) / (start - budget_));
      tick();
      while (lowest < kBuckets && bucket[lowest].empty()) ++lowest;
      if (lowest == kBuckets) break;
      const auto [hi, s] = bucket[lowest].back();
      bucket[lowest].pop_back();
      const auto h = m_.halfedge_handle(hi);
      if (m_.status(m_.edge_handle(h)).deleted()) continue;
      const auto u = m_.from_vertex_handle(h), v = m_.to_vertex_handle(h);
      if (m_.status(u).deleted() || stamp[u.idx()] != s) continue;
      if (!try_collapse(h)) continue;
      ++result_.collapses;
      // The edges around v changed length; entries of other edges stay valid (a collapse there
      // that was refused is tried again only when it becomes an edge around a later v).
      ++stamp[v.idx()];
      for (auto g : m_.voh_range(v)) push(g);
    }
  }

  // Slivers, whatever their edges' lengths: a triangle with an angle under 10 degrees at either end
  // loses its shortest edge there by a collapse (either way), under the usual checks, except that
  // the new edges may reach twice the target length.
  int sliver_pass() {
    int removed = 0;
    const double sliver = 10.0 * M_PI / 180.0;
    const size_t n_faces = m_.n_faces();
    for (size_t fi = 0; fi < n_faces; ++fi, tick()) {
      const auto f = m_.face_handle(static_cast<int>(fi));
      if (m_.status(f).deleted() || null_face_[fi]) continue;
      const auto t = corners(f);
      if (!active(t[0]) && !active(t[1]) && !active(t[2])) continue;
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
          ++result_.collapses;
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
    for (size_t ei = 0; ei < n_edges && alive_ < limit; ++ei, tick()) {
      const auto e = m_.edge_handle(static_cast<int>(ei));
      if (m_.status(e).deleted() || m_.is_boundary(e)) continue;
      const auto h = m_.halfedge_handle(e, 0), o = m_.halfedge_handle(e, 1);
      const int a = m_.from_vertex_handle(h).idx(), b = m_.to_vertex_handle(h).idx();
      if (!active(a) || !active(b) || relative_length(a, b) <= 4.0 / 3.0) continue;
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
      overlay_.push_back(-1);
      if (!active_.empty()) active_.push_back(1);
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
      tick();
      const int v = vh.idx();
      if (m_.status(vh).deleted() || locked_[v] || on_feature_[v] || !active(v)) continue;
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
      if (is_sample(v)) pts.push_back(overlay_[v]), hint.push_back(-1);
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
      tick();
      if (m_.status(e).deleted() || m_.is_boundary(e) || !m_.is_flip_ok(e)) continue;
      const auto h = m_.halfedge_handle(e, 0), o = m_.halfedge_handle(e, 1);
      const int a = m_.from_vertex_handle(h).idx(), b = m_.to_vertex_handle(h).idx();
      if ((locked_[a] && locked_[b]) || !active(a) || !active(b)) continue;
      const auto f0 = m_.face_handle(h), f1 = m_.face_handle(o);
      if (null_face_[f0.idx()] || null_face_[f1.idx()] || component_[f0.idx()] != component_[f1.idx()]) continue;
      // Within one chart; without charts, never an edge between two feature vertices (it may be a
      // patch side).
      if (charts_ ? chart_[f0.idx()] != chart_[f1.idx()] : on_feature_[a] && on_feature_[b]) continue;
      const int c = m_.to_vertex_handle(m_.next_halfedge_handle(h)).idx();
      const int d = m_.to_vertex_handle(m_.next_halfedge_handle(o)).idx();
      if (region_ && m_.is_boundary(m_.vertex_handle(c)) && m_.is_boundary(m_.vertex_handle(d))) continue;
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
  MetaMesh finish_mesh() const {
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
      const int x = overlay_[o];
      const bool same = x >= 0 && !moved_[o];
      out.origin.push_back(same ? exact_.origin[x] : MetaVertexOrigin::kRefinement);
      out.source_vertex.push_back(same ? exact_.source_vertex[x] : -1);
      out.target_vertex.push_back(same ? exact_.target_vertex[x] : -1);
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

  const bool region_;
  const Shared& shared_;
  const MetaMesh& exact_;
  const MetaCharts* charts_ = nullptr;
  const std::array<std::vector<std::unique_ptr<PointLocator>>, 2>& locator_;  // per end, per chart
  TriMesh m_;
  std::array<std::vector<Eigen::Vector3d>, 2> pos_;  // per vertex, at each end (splits append)
  std::array<std::vector<Eigen::Vector3d>, 2> original_normal_;
  std::vector<char> locked_, on_feature_, moved_;    // per vertex
  std::vector<char> active_;                         // per vertex (empty: every vertex is)
  std::vector<char> null_face_;                      // per face
  std::vector<int> overlay_;                         // per vertex: its overlay vertex, or -1
  std::vector<int> component_, chart_;               // per face
  std::vector<Corners> corner_;  // per face: its corners in its chart
  std::vector<std::vector<int>> points_;  // per face: the overlay vertices (samples) it must stay near
  double tolerance_[2] = {0, 0}, length_[2] = {1, 1};
  int budget_ = 0, alive_ = 0;
  RemeshResult result_;
  // Progress: the callback and this piece's span of the whole, how far it is in that span, and a
  // step counter (tick).
  const std::function<void(double)>* report_ = nullptr;
  double report_lo_ = 0, report_hi_ = 1, done_ = 0;
  unsigned ticks_ = 0;
  // Buffers of try_collapse, kept between calls.
  struct {
    std::vector<std::array<int, 3>> fan;
    std::vector<int> fan_faces, pts, hint, owner;
    std::vector<Corners> corners;
  } scratch_;
};

// Two regions of about the same number of overlay faces for the parallel remesh, each a union of
// whole charts: the first a prefix of a breadth-first order over the charts' adjacency (so that the
// seam between the two is short; see below for the fallback), the second the rest (with the null
// components, which have no chart). None where the overlay has fewer than two charts.
std::vector<std::vector<int>> two_regions(const Shared& s) {
  if (!s.charts || s.charts->charts.size() < 2) return {};
  const TriMesh& m = s.exact.mesh;
  const auto& chart = s.charts->face_chart;
  const int n = static_cast<int>(s.charts->charts.size());
  std::vector<int> size(n, 0);
  int charted = 0;
  for (int c : chart)
    if (c >= 0 && c < n) ++size[c], ++charted;
  std::vector<std::vector<int>> next(n);
  for (auto e : m.edges()) {
    if (m.is_boundary(e)) continue;
    const int a = chart[m.face_handle(m.halfedge_handle(e, 0)).idx()], b = chart[m.face_handle(m.halfedge_handle(e, 1)).idx()];
    if (a >= 0 && b >= 0 && a < n && b < n && a != b) next[a].push_back(b), next[b].push_back(a);
  }
  for (auto& x : next) {
    std::sort(x.begin(), x.end());
    x.erase(std::unique(x.begin(), x.end()), x.end());
  }
  // Breadth-first from `from`, then from each chart not reached yet (the adjacency of the charts of
  // separate component pairs may be cut by a null component).
  auto order_from = [&](int from) {
    std::vector<int> order;
    std::vector<char> seen(n, 0);
    auto reach = [&](int start) {
      if (seen[start]) return;
      seen[start] = 1;
      size_t i = order.size();
      order.push_back(start);
      for (; i < order.size(); ++i)
        for (int c : next[order[i]])
          if (!seen[c]) seen[c] = 1, order.push_back(c);
    };
    reach(from);
    for (int c = 0; c < n; ++c) reach(c);
    return order;
  };
  // The prefix of a breadth-first order nearest to half the faces, over every start (a chart may
  // hold a sixth of the mesh, so one start can leave the halves far apart); where even the best is
  // off by more than a tenth, the charts go largest first to the smaller side (a longer seam).
  std::vector<char> first(n, 0);
  long best = -1;
  for (int start = 0; start < n && start < 256; ++start) {
    const auto order = order_from(start);
    long taken = 0;
    for (size_t i = 0; i < order.size(); ++i) {
      taken += size[order[i]];
      const long off = std::labs(2 * taken - charted);
      if (best < 0 || off < best) {
        best = off;
        first.assign(n, 0);
        for (size_t j = 0; j <= i; ++j) first[order[j]] = 1;
      }
    }
  }
  if (10 * best > charted) {
    std::vector<int> by_size(n);
    for (int c = 0; c < n; ++c) by_size[c] = c;
    std::stable_sort(by_size.begin(), by_size.end(), [&](int a, int b) { return size[a] > size[b]; });
    long side[2] = {0, 0};
    for (int c : by_size) {
      const int k = side[0] <= side[1] ? 0 : 1;
      first[c] = k == 0;
      side[k] += size[c];
    }
  }
  std::vector<std::vector<int>> regions(2);
  for (int f = 0; f < static_cast<int>(chart.size()); ++f)
    regions[chart[f] >= 0 && chart[f] < n && first[chart[f]] ? 0 : 1].push_back(f);
  if (regions[0].empty() || regions[1].empty()) return {};
  return regions;
}

}  // namespace

RemeshResult remesh_meta_mesh(const MetaMesh& exact, const std::vector<char>& null_node, const RemeshOptions& options) {
  if (options.vertices <= 0) throw Error(cat("the remesh's vertex budget must be positive (got ", options.vertices, ")"));
  if (!(options.tolerance > 0)) throw Error(cat("the remesh's tolerance must be positive (got ", options.tolerance, ")"));
  if (exact.n_vertices() == 0) return {exact};
  const Shared shared(exact, null_node, options);
  const auto regions = static_cast<int>(exact.n_faces()) >= options.parallel_faces ? two_regions(shared)
                                                                                     : std::vector<std::vector<int>>{};
  auto in_one_piece = [&] {
    Remesher whole(shared, whole_overlay(shared), options.vertices, false);
    whole.report_to(&options.progress, 0, 1);
    whole.run();
    return whole.finish();
  };
  std::optional<Piece> pieces[2];
  if (regions.size() == 2)
    on_two_threads([&] { pieces[0] = overlay_region(shared, regions[0]); },
                   [&] { pieces[1] = overlay_region(shared, regions[1]); });
  if (!pieces[0] || !pieces[1]) return in_one_piece();
  // Two regions on two threads (issue 19), each with its share of the budget, both growing their
  // target lengths together (as run() does for one) so that their densities agree; then the seam
  // between them, where each kept its overlay vertices, is remeshed on its own.
  double need[2] = {0, 0};
  for (int r = 0; r < 2; ++r)
    for (int f : regions[r]) need[r] += shared.need[f];
  const double total = std::max(need[0] + need[1], 1e-300);
  std::unique_ptr<Remesher> part[2];
  auto both = [&](auto&& work) { on_two_threads([&] { work(0); }, [&] { work(1); }); };
  // Both regions hold every vertex of the seam until the seam's own pass, which coarsens it: the
  // budgets and the growth count them once, as if they were gone already.
  int seam_vertices = 0;
  for (auto v : pieces[0]->mesh.vertices()) seam_vertices += pieces[0]->mesh.is_boundary(v);
  both([&](int r) {
    const int budget = std::max(4, static_cast<int>(std::lround(options.vertices * need[r] / total))) + seam_vertices;
    part[r] = std::make_unique<Remesher>(shared, std::move(*pieces[r]), budget, true);
    pieces[r].reset();
    // The first region runs on this thread: it reports for both.
    if (r == 0) part[r]->report_to(&options.progress, 0.05, 0.9);
    part[r]->coarsen();
  });
  for (int k = 0; k < 4; ++k) {
    const int alive = part[0]->alive() + part[1]->alive() - 2 * seam_vertices;
    if (alive <= options.vertices + options.vertices / 10) break;
    const double factor = std::sqrt(static_cast<double>(alive) / options.vertices);
    both([&](int r) { part[r]->grow(factor); });
  }
  both([&](int r) { part[r]->rounds(4); });
  auto glued = Remesher::glue(*part[0], *part[1], 3);
  if (!glued) return in_one_piece();
  Remesher seam(shared, std::move(*glued), options.vertices, false);
  seam.report_to(&options.progress, 0.9, 1);
  seam.set_length(part[0]->length());
  seam.add_counts(part[0]->counts());
  seam.add_counts(part[1]->counts());
  part[0].reset();
  part[1].reset();
  seam.rounds(3);
  auto out = seam.finish();
  out.regions = 2;
  return out;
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
