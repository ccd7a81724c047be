// The overlay of two triangulations, cell by cell: for every pair of overlapping source and target
// triangles (A, B), A ∩ B is a convex polygon whose boundary consists of the parts of A's edges
// inside B and of B's edges inside A. Each such part is found by clipping an edge against the
// other triangle with exact fractions, and its end points get a canonical identity: a source vertex,
// a target vertex (the two merged where they coincide), or the crossing of one source edge with
// one target edge. Chaining the parts by these identities gives the polygon; neighbouring cells
// share their common parts, so the result is a conforming triangulation.
#include "core/param/overlay.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <unordered_map>

#include "core/base/error.h"

namespace mm {
namespace {

using exact::Fraction;
using exact::Point;

// Canonical identity of an overlay vertex.
struct Key {
  int kind;  // 0: source vertex (possibly coinciding with a target vertex), 1: target vertex, 2: crossing
  int a, b;  // vertex index; or source edge, target edge
  bool operator<(const Key& o) const { return std::tie(kind, a, b) < std::tie(o.kind, o.a, o.b); }
  bool operator==(const Key& o) const { return kind == o.kind && a == o.a && b == o.b; }
};

struct EdgeIndex {
  std::unordered_map<uint64_t, int> id;
  static uint64_t key(int a, int b) {
    if (a > b) std::swap(a, b);
    return (static_cast<uint64_t>(a) << 32) | static_cast<uint32_t>(b);
  }
  int of(int a, int b) {
    auto [it, inserted] = id.emplace(key(a, b), static_cast<int>(id.size()));
    return it->second;
  }
};

struct PointHash {
  size_t operator()(const Point& p) const { return std::hash<int64_t>()(p.x) * 1000003u ^ std::hash<int64_t>()(p.y); }
};

// Up to three edges of a triangle (those bounding a clipped edge at one end), without allocating:
// clipping runs for every candidate pair of triangles.
struct EdgeList {
  int n = 0;
  std::array<int, 3> e{};
  void assign_one(int j) { n = 1, e[0] = j; }
  void push_back(int j) { e[n++] = j; }
  bool empty() const { return n == 0; }
  size_t size() const { return static_cast<size_t>(n); }
  int operator[](int i) const { return e[i]; }
};

// A piece of an edge of one triangle inside the other triangle, from `start` to `end`.
struct Piece {
  Key start, end;
};

class Overlayer {
 public:
  Overlayer(const PlanarMap& s, const PlanarMap& t) : S(s), T(t) {
    for (size_t i = 0; i < S.points.size(); ++i) source_at_.emplace(S.points[i], static_cast<int>(i));
    target_merged_.assign(T.points.size(), -1);
    for (size_t j = 0; j < T.points.size(); ++j) {
      auto it = source_at_.find(T.points[j]);
      if (it != source_at_.end()) target_merged_[j] = it->second;
    }
    for (const auto& tri : S.triangles)
      for (int k = 0; k < 3; ++k) source_edges_.of(tri[k], tri[(k + 1) % 3]);
    for (const auto& tri : T.triangles)
      for (int k = 0; k < 3; ++k) target_edges_.of(tri[k], tri[(k + 1) % 3]);
  }

  Key source_vertex(int i) const { return {0, i, 0}; }
  Key target_vertex(int j) const { return target_merged_[j] >= 0 ? Key{0, target_merged_[j], 0} : Key{1, j, 0}; }

  // Clips edge (p, q) of one map's triangle against triangle `other` of the other map. `p_key`,
  // `q_key`: identities of the edge's ends; `corner_key(k)`: of the other triangle's corners;
  // `crossing_key(j)`: of the crossing with the other triangle's edge j (from corner j to j + 1).
  template <typename CornerKey, typename CrossingKey>
  bool clip(const Point& p, const Point& q, const Key& p_key, const Key& q_key, const std::array<Point, 3>& other,
            CornerKey&& corner_key, CrossingKey&& crossing_key, Piece* piece) const {
    Fraction lo{0, 1}, hi{1, 1};
    EdgeList lo_edges, hi_edges;
    for (int j = 0; j < 3; ++j) {
      const Point& b0 = other[j];
      const Point& b1 = other[(j + 1) % 3];
      const exact::i128 op = exact::orient(b0, b1, p), oq = exact::orient(b0, b1, q);
      if (op >= 0 && oq >= 0) continue;
      if (op < 0 && oq < 0) return false;
      Fraction f{op, op - oq};
      if (f.den < 0) f.num = -f.num, f.den = -f.den;
      if (op < 0) {  // p outside this edge's half-plane: t >= f
        const int c = exact::compare(f, lo);
        if (c > 0) lo = f, lo_edges.assign_one(j);
        else if (c == 0) lo_edges.push_back(j);
      } else {  // q outside: t <= f
        const int c = exact::compare(f, hi);
        if (c < 0) hi = f, hi_edges.assign_one(j);
        else if (c == 0) hi_edges.push_back(j);
      }
    }
    if (exact::compare(lo, hi) >= 0) return false;
    auto end_key = [&](const Fraction& t, const EdgeList& edges, const Key& at_end) -> Key {
      if (edges.empty()) return at_end;
      if (edges.size() >= 2) {
        // Two edges of the other triangle meet here: their shared corner.
        const int a = edges[0], b = edges[1];
        const int corner = (a + 1) % 3 == b ? b : a;
        return corner_key(corner);
      }
      const int j = edges[0];
      // The crossing may be exactly at a corner of the other triangle whose second edge runs
      // along (p, q) and so gave no bound.
      for (int c : {j, (j + 1) % 3}) {
        if (exact::orient(p, q, other[c]) != 0) continue;
        if (exact::compare(exact::parameter_of_point(p, q, other[c]), t) == 0) return corner_key(c);
      }
      return crossing_key(j);
    };
    piece->start = end_key(lo, lo_edges, p_key);
    piece->end = end_key(hi, hi_edges, q_key);
    return true;
  }

  // The polygon A ∩ B as a cycle of keys (counter-clockwise), or empty if the intersection has no
  // area.
  std::vector<Key> intersect(int ai, int bi) const {
    const auto& A = S.triangles[ai];
    const auto& B = T.triangles[bi];
    const std::array<Point, 3> pa = {S.points[A[0]], S.points[A[1]], S.points[A[2]]};
    const std::array<Point, 3> pb = {T.points[B[0]], T.points[B[1]], T.points[B[2]]};
    std::vector<Piece> pieces;
    Piece piece;
    // Edge ids are looked up only for the crossings that need them (most candidate pairs are disjoint).
    for (int k = 0; k < 3; ++k) {
      const int p = A[k], q = A[(k + 1) % 3];
      if (clip(pa[k], pa[(k + 1) % 3], source_vertex(p), source_vertex(q), pb,
               [&](int c) { return target_vertex(B[c]); },
               [&](int j) { return Key{2, source_edge(p, q), target_edge(B[j], B[(j + 1) % 3])}; }, &piece))
        pieces.push_back(piece);
    }
    for (int k = 0; k < 3; ++k) {
      const int r = B[k], s = B[(k + 1) % 3];
      if (clip(pb[k], pb[(k + 1) % 3], target_vertex(r), target_vertex(s), pa,
               [&](int c) { return source_vertex(A[c]); },
               [&](int j) { return Key{2, source_edge(A[j], A[(j + 1) % 3]), target_edge(r, s)}; }, &piece))
        pieces.push_back(piece);
    }
    // Collinear overlapping parts appear once from each triangle.
    std::vector<Piece> unique;
    for (const auto& p : pieces) {
      if (p.start == p.end) continue;
      bool seen = false;
      for (const auto& u : unique) seen |= u.start == p.start && u.end == p.end;
      if (!seen) unique.push_back(p);
    }
    if (unique.size() < 3) return {};
    std::map<Key, Key> next;
    for (const auto& p : unique)
      if (!next.emplace(p.start, p.end).second) return {};  // branching: a degenerate contact
    std::vector<Key> cycle{unique[0].start};
    Key cur = unique[0].end;
    while (!(cur == cycle[0])) {
      if (cycle.size() > unique.size()) return {};
      cycle.push_back(cur);
      auto it = next.find(cur);
      if (it == next.end()) return {};
      cur = it->second;
    }
    if (cycle.size() != unique.size() || cycle.size() < 3) return {};
    return cycle;
  }

  int source_edge(int a, int b) const { return source_edges_.id.at(EdgeIndex::key(a, b)); }
  int target_edge(int a, int b) const { return target_edges_.id.at(EdgeIndex::key(a, b)); }

  const PlanarMap& S;
  const PlanarMap& T;
  std::unordered_map<Point, int, PointHash> source_at_;
  std::vector<int> target_merged_;
  EdgeIndex source_edges_, target_edges_;
  std::vector<std::array<int, 2>> source_edge_ends_, target_edge_ends_;
};

MapLocation barycentric(const PlanarMap& m, int tri, const Point& x) {
  const auto& t = m.triangles[tri];
  const Point& a = m.points[t[0]];
  const Point& b = m.points[t[1]];
  const Point& c = m.points[t[2]];
  const double total = static_cast<double>(exact::orient(a, b, c));
  std::array<double, 3> w = {static_cast<double>(exact::orient(b, c, x)) / total,
                             static_cast<double>(exact::orient(c, a, x)) / total,
                             static_cast<double>(exact::orient(a, b, x)) / total};
  double sum = 0;
  for (double& v : w) sum += v = std::max(0.0, v);
  MapLocation loc;
  for (int k = 0; k < 3; ++k) loc.vertices[k] = t[k], loc.weights[k] = w[k] / sum;
  return loc;
}

// The location of a point x = p + t (q - p) on a map edge (p, q).
MapLocation on_edge(int p, int q, double t) {
  MapLocation loc;
  loc.vertices = {p, q, -1};
  loc.weights = {1 - t, t, 0};
  return loc;
}

}  // namespace

PointLocator::PointLocator(const PlanarMap& map) : map_(map) {
  int64_t hi_x = INT64_MIN, hi_y = INT64_MIN;
  lo_x_ = lo_y_ = INT64_MAX;
  for (const auto& p : map.points) lo_x_ = std::min(lo_x_, p.x), lo_y_ = std::min(lo_y_, p.y), hi_x = std::max(hi_x, p.x), hi_y = std::max(hi_y, p.y);
  cells_ = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(map.triangles.size()))));
  cell_w_ = std::max(1.0, static_cast<double>(hi_x - lo_x_) / cells_);
  cell_h_ = std::max(1.0, static_cast<double>(hi_y - lo_y_) / cells_);
  grid_.assign(static_cast<size_t>(cells_) * cells_, {});
  for (size_t t = 0; t < map.triangles.size(); ++t) {
    int x0 = cells_, x1 = -1, y0 = cells_, y1 = -1;
    for (int k = 0; k < 3; ++k) {
      const auto& p = map.points[map.triangles[t][k]];
      const int cx = std::clamp(static_cast<int>((p.x - lo_x_) / cell_w_), 0, cells_ - 1);
      const int cy = std::clamp(static_cast<int>((p.y - lo_y_) / cell_h_), 0, cells_ - 1);
      x0 = std::min(x0, cx), x1 = std::max(x1, cx), y0 = std::min(y0, cy), y1 = std::max(y1, cy);
    }
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) grid_[static_cast<size_t>(y) * cells_ + x].push_back(static_cast<int>(t));
  }
}

MapLocation PointLocator::locate(const exact::Point& p) const {
  const int cx = std::clamp(static_cast<int>((p.x - lo_x_) / cell_w_), 0, cells_ - 1);
  const int cy = std::clamp(static_cast<int>((p.y - lo_y_) / cell_h_), 0, cells_ - 1);
  for (int t : grid_[static_cast<size_t>(cy) * cells_ + cx]) {
    const auto& tri = map_.triangles[t];
    const auto& a = map_.points[tri[0]];
    const auto& b = map_.points[tri[1]];
    const auto& c = map_.points[tri[2]];
    if (exact::orient(a, b, p) >= 0 && exact::orient(b, c, p) >= 0 && exact::orient(c, a, p) >= 0) return barycentric(map_, t, p);
  }
  return {};
}

Overlay overlay_maps(const PlanarMap& source, const PlanarMap& target) {
  for (const auto* m : {&source, &target})
    for (const auto& t : m->triangles)
      MM_ASSERT(exact::orient(m->points[t[0]], m->points[t[1]], m->points[t[2]]) > 0, "map triangle not counter-clockwise");
  Overlayer o(source, target);
  // Edge endpoints by edge id, to place crossings.
  std::vector<std::array<int, 2>> source_edge_ends(o.source_edges_.id.size()), target_edge_ends(o.target_edges_.id.size());
  for (const auto& [key, id] : o.source_edges_.id) source_edge_ends[id] = {static_cast<int>(key >> 32), static_cast<int>(key & 0xffffffffu)};
  for (const auto& [key, id] : o.target_edges_.id) target_edge_ends[id] = {static_cast<int>(key >> 32), static_cast<int>(key & 0xffffffffu)};

  // A uniform grid over the target triangles' bounding boxes.
  int64_t lo_x = INT64_MAX, lo_y = INT64_MAX, hi_x = INT64_MIN, hi_y = INT64_MIN;
  for (const auto& p : target.points) lo_x = std::min(lo_x, p.x), lo_y = std::min(lo_y, p.y), hi_x = std::max(hi_x, p.x), hi_y = std::max(hi_y, p.y);
  const int cells = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(target.triangles.size()))));
  const double cw = std::max(1.0, static_cast<double>(hi_x - lo_x) / cells), ch = std::max(1.0, static_cast<double>(hi_y - lo_y) / cells);
  auto cell_x = [&](int64_t x) { return std::clamp(static_cast<int>((x - lo_x) / cw), 0, cells - 1); };
  auto cell_y = [&](int64_t y) { return std::clamp(static_cast<int>((y - lo_y) / ch), 0, cells - 1); };
  std::vector<std::vector<int>> grid(static_cast<size_t>(cells) * cells);
  for (size_t b = 0; b < target.triangles.size(); ++b) {
    const auto& t = target.triangles[b];
    int x0 = cells, x1 = -1, y0 = cells, y1 = -1;
    for (int k = 0; k < 3; ++k) {
      const auto& p = target.points[t[k]];
      x0 = std::min(x0, cell_x(p.x)), x1 = std::max(x1, cell_x(p.x)), y0 = std::min(y0, cell_y(p.y)), y1 = std::max(y1, cell_y(p.y));
    }
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) grid[static_cast<size_t>(y) * cells + x].push_back(static_cast<int>(b));
  }

  // The first target point on each source point (-1 if none): target_merged_ inverted once, where a
  // scan of all target points per source vertex made the overlay quadratic in the patch size.
  std::vector<int> target_of_source(source.points.size(), -1);
  for (size_t j = 0; j < target.points.size(); ++j) {
    const int a = o.target_merged_[j];
    if (a >= 0 && target_of_source[a] < 0) target_of_source[a] = static_cast<int>(j);
  }

  Overlay out;
  std::map<Key, int> index;
  std::vector<int> stamp(target.triangles.size(), -1);
  for (size_t a = 0; a < source.triangles.size(); ++a) {
    const auto& t = source.triangles[a];
    int x0 = cells, x1 = -1, y0 = cells, y1 = -1;
    for (int k = 0; k < 3; ++k) {
      const auto& p = source.points[t[k]];
      x0 = std::min(x0, cell_x(p.x)), x1 = std::max(x1, cell_x(p.x)), y0 = std::min(y0, cell_y(p.y)), y1 = std::max(y1, cell_y(p.y));
    }
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        for (int b : grid[static_cast<size_t>(y) * cells + x]) {
          if (stamp[b] == static_cast<int>(a)) continue;
          stamp[b] = static_cast<int>(a);
          const auto cycle = o.intersect(static_cast<int>(a), b);
          if (cycle.empty()) continue;
          std::vector<int> ids;
          for (const auto& key : cycle) {
            auto [it, inserted] = index.emplace(key, static_cast<int>(out.vertices.size()));
            if (inserted) {
              OverlayVertex v;
              if (key.kind == 0) {
                v.kind = OverlayVertex::Kind::kSource;
                v.on_source.vertices = {key.a, -1, -1};
                v.on_source.weights = {1, 0, 0};
                const int merged = target_of_source[key.a];
                if (merged >= 0) {
                  v.kind = OverlayVertex::Kind::kBoth;
                  v.on_target.vertices = {merged, -1, -1};
                  v.on_target.weights = {1, 0, 0};
                } else {
                  v.on_target = barycentric(target, b, source.points[key.a]);
                }
              } else if (key.kind == 1) {
                v.kind = OverlayVertex::Kind::kTarget;
                v.on_target.vertices = {key.a, -1, -1};
                v.on_target.weights = {1, 0, 0};
                v.on_source = barycentric(source, static_cast<int>(a), target.points[key.a]);
              } else {
                const auto [sp, sq] = source_edge_ends[key.a];
                const auto [tp, tq] = target_edge_ends[key.b];
                const double ts = exact::crossing_parameter(source.points[sp], source.points[sq], target.points[tp], target.points[tq]).value();
                const double tt = exact::crossing_parameter(target.points[tp], target.points[tq], source.points[sp], source.points[sq]).value();
                v.on_source = on_edge(sp, sq, ts);
                v.on_target = on_edge(tp, tq, tt);
              }
              out.vertices.push_back(v);
            }
            ids.push_back(it->second);
          }
          for (size_t k = 1; k + 1 < ids.size(); ++k) out.triangles.push_back({ids[0], ids[k], ids[k + 1]});
        }
      }
    }
  }
  return out;
}

}  // namespace mm
