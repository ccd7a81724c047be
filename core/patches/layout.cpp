// Compatible patch layouts (thesis 4.2.4). See layout.h for the model; the comments here explain the
// tracing rules that keep the two layouts identical.
#include "core/patches/layout.h"

#include <algorithm>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <queue>
#include <set>

#include "core/base/error.h"
#include "core/mesh/paths.h"

namespace mm {
namespace {

constexpr int kRefinementRounds = 6;
// A first-tree link whose target path costs more than this times the target's cheapest path between
// the same nodes swirls (see the first spanning tree); such candidates are tried last.
constexpr double kSwirl = 1.2;
constexpr double kSwirlPenalty = 1e6;  // added to a swirling candidate's cost: after every other

// A sector at a node: strictly between two consecutive darts leaving the node, counter-clockwise
// from `before` to `after`. Both -1: the node has no darts yet (any direction). before == after:
// the node has one dart (any direction but that one).
struct Sector {
  int before = -1, after = -1;
  bool any() const { return before < 0; }
};

// The layout graph on one side while it is being built, with the queries tracing needs.
class SideBuilder {
 public:
  explicit SideBuilder(SideLayout& layout) : L(layout) {}

  SideLayout& L;
  std::vector<char> hole_left;  // per dart: the dart has a hole of the region on its left

  const TriMesh& mesh() const { return L.region.mesh(); }

  int start_node(int d) const { return dart_reversed(d) ? L.sides[dart_side(d)].to : L.sides[dart_side(d)].from; }
  int end_node(int d) const { return dart_reversed(d) ? L.sides[dart_side(d)].from : L.sides[dart_side(d)].to; }

  // The halfedge by which dart d leaves its start node.
  OpenMesh::SmartHalfedgeHandle first_halfedge(int d) const {
    const auto& p = L.sides[dart_side(d)].path;
    const auto h = dart_reversed(d) ? mesh().find_halfedge(p[p.size() - 1], p[p.size() - 2]) : mesh().find_halfedge(p[0], p[1]);
    MM_ASSERT(h.is_valid(), "side path is not a chain of edges");
    return OpenMesh::make_smart(h, mesh());
  }

  // Outgoing halfedges of v in counter-clockwise order, starting at the vertex's halfedge (the
  // outgoing boundary halfedge for a vertex on the region boundary).
  std::vector<HalfedgeHandle> ccw_outgoing(VertexHandle v) const {
    std::vector<HalfedgeHandle> out;
    auto start = mesh().halfedge_handle(v);
    auto h = start;
    do {
      out.push_back(OpenMesh::make_smart(h, mesh()));
      h = mesh().ccw_rotated_halfedge_handle(h);
      MM_ASSERT(out.size() < 100000, "runaway rotation");
    } while (h != start);
    return out;
  }

  int position(const std::vector<HalfedgeHandle>& ring, HalfedgeHandle h) const {
    for (size_t i = 0; i < ring.size(); ++i)
      if (ring[i] == h) return static_cast<int>(i);
    MM_ASSERT(false, "halfedge not around its vertex");
    return -1;
  }

  // Darts leaving `node`, counter-clockwise.
  std::vector<int> rotation(int node) const {
    const auto ring = ccw_outgoing(L.nodes[node]);
    std::vector<std::pair<int, int>> at;
    for (size_t s = 0; s < L.sides.size(); ++s) {
      for (bool rev : {false, true}) {
        const int d = dart(static_cast<int>(s), rev);
        if (start_node(d) == node) at.emplace_back(position(ring, first_halfedge(d)), d);
      }
    }
    std::sort(at.begin(), at.end());
    std::vector<int> out;
    for (auto [p, d] : at) out.push_back(d);
    return out;
  }

  // The sector at `node` that contains outgoing halfedge h.
  Sector sector_of(int node, HalfedgeHandle h) const {
    const auto rot = rotation(node);
    if (rot.empty()) return {};
    const auto ring = ccw_outgoing(L.nodes[node]);
    const int ph = position(ring, h);
    Sector s;
    // `after`: the first dart counter-clockwise from h; `before`: the first one clockwise.
    int best_after = std::numeric_limits<int>::max(), best_before = std::numeric_limits<int>::max();
    const int n = static_cast<int>(ring.size());
    for (int d : rot) {
      const int pd = position(ring, first_halfedge(d));
      MM_ASSERT(pd != ph, "a new link leaves along an existing side");
      const int ccw = (pd - ph + n) % n, cw = (ph - pd + n) % n;
      if (ccw < best_after) best_after = ccw, s.after = d;
      if (cw < best_before) best_before = cw, s.before = d;
    }
    return s;
  }

  // Is outgoing halfedge h of `node` strictly inside `sector`?
  bool in_sector(int node, const Sector& sector, HalfedgeHandle h) const {
    if (sector.any()) return true;
    const auto ring = ccw_outgoing(L.nodes[node]);
    const int n = static_cast<int>(ring.size());
    const int ph = position(ring, h), pb = position(ring, first_halfedge(sector.before)),
              pa = position(ring, first_halfedge(sector.after));
    if (ph == pb || ph == pa) return false;
    if (pb == pa) return true;
    return (ph - pb + n) % n < (pa - pb + n) % n;
  }

  // Per-edge dihedral cost (thesis 4.2.1), cached until the mesh is refined.
  const std::vector<double>& edge_costs() const {
    if (costs_.size() != mesh().n_edges()) {
      const auto cost = dihedral_cost(mesh());
      costs_.resize(mesh().n_edges());
      for (size_t e = 0; e < costs_.size(); ++e) costs_[e] = cost(mesh().edge_handle(static_cast<int>(e)));
    }
    return costs_;
  }
  double path_cost_of(const std::vector<VertexHandle>& p) const {
    double c = 0;
    for (size_t i = 0; i + 1 < p.size(); ++i) c += edge_costs()[mesh().edge_handle(mesh().find_halfedge(p[i], p[i + 1])).idx()];
    return c;
  }
  mutable std::vector<double> costs_;

  // Vertices on sides or nodes; consecutive side vertices (side edges).
  std::vector<char> blocked() const {
    std::vector<char> b(mesh().n_vertices(), 0);
    for (auto v : L.nodes) b[v.idx()] = 1;
    for (const auto& s : L.sides)
      for (auto v : s.path) b[v.idx()] = 1;
    return b;
  }
  std::vector<char> side_edges() const {
    std::vector<char> e(mesh().n_edges(), 0);
    for (const auto& s : L.sides)
      for (size_t i = 0; i + 1 < s.path.size(); ++i) e[mesh().edge_handle(mesh().find_halfedge(s.path[i], s.path[i + 1])).idx()] = 1;
    return e;
  }

  // The cheapest path from node `from` (leaving within `from_sector`) to node `to` (entering within
  // `to_sector`) whose inner vertices are free. Empty if none.
  std::vector<VertexHandle> trace(int from, const Sector& from_sector, int to, const Sector& to_sector) const {
    return leg(
        L.nodes[from], L.nodes[to], blocked(), side_edges(),
        [&](HalfedgeHandle h) { return in_sector(from, from_sector, h); },
        [&](HalfedgeHandle h) { return in_sector(to, to_sector, h); });
  }

  // The cheapest path from vertex s to vertex t whose inner vertices are free (not `used`, not on the
  // region boundary) and whose edges are not side edges; `leave(h)` filters the first halfedge out of
  // s, `enter(h)` the halfedge from t back along the last edge. Empty if none.
  template <class Leave, class Enter>
  std::vector<VertexHandle> leg(VertexHandle s, VertexHandle t, const std::vector<char>& used,
                                const std::vector<char>& on_side, Leave leave, Enter enter) const {
    const auto& m = mesh();
    const auto& costs = edge_costs();
    const size_t n = m.n_vertices();
    std::vector<double> dist(n, std::numeric_limits<double>::infinity());
    std::vector<int> parent(n, -1);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    double best = std::numeric_limits<double>::infinity();
    int best_last = -1;  // -2: the direct edge s-t
    auto reaches = [&](VertexHandle from) {
      auto h = m.find_halfedge(t, from);
      return h.is_valid() && !on_side[m.edge_handle(h).idx()] && enter(h);
    };
    for (auto h : m.voh_range(s)) {
      if (on_side[h.edge().idx()] || !leave(h)) continue;
      const auto w = h.to();
      const double c = costs[h.edge().idx()];
      if (w == t) {
        if (reaches(s) && c < best) best = c, best_last = -2;
        continue;
      }
      if (used[w.idx()] || m.is_boundary(w)) continue;
      if (c < dist[w.idx()]) {
        dist[w.idx()] = c;
        parent[w.idx()] = -1;
        queue.push({c, w.idx()});
      }
    }
    while (!queue.empty()) {
      auto [d, vi] = queue.top();
      queue.pop();
      if (d > dist[vi] || d >= best) continue;
      const auto v = m.vertex_handle(vi);
      for (auto h : m.voh_range(v)) {
        if (on_side[h.edge().idx()]) continue;
        const auto w = h.to();
        const double c = d + costs[h.edge().idx()];
        if (w == t) {
          if (reaches(v) && c < best) best = c, best_last = vi;
          continue;
        }
        if (used[w.idx()] || m.is_boundary(w)) continue;
        if (c < dist[w.idx()]) {
          dist[w.idx()] = c;
          parent[w.idx()] = vi;
          queue.push({c, w.idx()});
        }
      }
    }
    if (best_last == -1) return {};
    std::vector<VertexHandle> path{t};
    for (int v = best_last; v >= 0; v = parent[v]) path.push_back(m.vertex_handle(v));
    path.push_back(s);
    std::reverse(path.begin(), path.end());
    return path;
  }

  // A link from node `from` (leaving within `from_sector`) through the free vertices `via`, in order,
  // to node `to` (entering within `to_sector`): the cheapest simple path leg by leg. Empty if none,
  // with the reason in `why`.
  std::vector<VertexHandle> trace_via(int from, const Sector& from_sector, const std::vector<VertexHandle>& via, int to,
                                      const Sector& to_sector, std::string& why) const {
    auto used = blocked();
    const auto on_side = side_edges();
    for (auto v : via) {
      if (used[v.idx()]) {
        why = cat("vertex ", file_index(L.region.parent(), L.region.parent_vertex(v)) + 1,
                  " lies on a feature or on another link");
        return {};
      }
      if (mesh().is_boundary(v)) {
        why = cat("vertex ", file_index(L.region.parent(), L.region.parent_vertex(v)) + 1,
                  " lies on the boundary of the component");
        return {};
      }
      used[v.idx()] = 1;  // no earlier leg may pass through a later waypoint
    }
    std::vector<VertexHandle> points{L.nodes[from]};
    points.insert(points.end(), via.begin(), via.end());
    points.push_back(L.nodes[to]);
    std::vector<VertexHandle> path{points[0]};
    for (size_t i = 0; i + 1 < points.size(); ++i) {
      const bool first = i == 0, last = i + 2 == points.size();
      auto p = leg(
          points[i], points[i + 1], used, on_side,
          [&](HalfedgeHandle h) { return !first || in_sector(from, from_sector, h); },
          [&](HalfedgeHandle h) { return !last || in_sector(to, to_sector, h); });
      if (p.empty()) {
        why = via.empty() ? std::string("no free path joins its two feature vertices")
                          : cat("no free path reaches ", last ? "its end" : cat("waypoint ", i + 1), " from ",
                                first ? "its start" : cat("waypoint ", i));
        return {};
      }
      for (auto v : p) used[v.idx()] = 1;
      path.insert(path.end(), p.begin() + 1, p.end());
    }
    return path;
  }

  // Adds free room: splits every face whose three vertices are blocked and every interior edge
  // between two blocked vertices that is not a side edge. Returns the vertices added.
  int refine() {
    auto b = blocked();
    auto on_side = side_edges();
    int added = 0;
    const size_t ne = mesh().n_edges();
    std::vector<EdgeHandle> edges;
    for (size_t e = 0; e < ne; ++e) {
      const auto eh = mesh().edge_handle(static_cast<int>(e));
      if (on_side[e] || mesh().is_boundary(eh)) continue;
      const auto h = mesh().halfedge_handle(eh, 0);
      if (b[mesh().from_vertex_handle(h).idx()] && b[mesh().to_vertex_handle(h).idx()]) edges.push_back(eh);
    }
    for (auto e : edges) {
      L.region.split_edge(e);
      ++added;
    }
    // Faces may have been split by the edge splits; re-check which still have only blocked corners.
    b = blocked();
    for (size_t f = 0; f < mesh().n_faces(); ++f) {
      const auto fh = mesh().face_handle(static_cast<int>(f));
      bool all = true;
      for (auto v : mesh().fv_range(fh)) all &= b[v.idx()] != 0;
      if (all) {
        L.region.split_face(fh);
        ++added;
      }
    }
    return added;
  }

  int add_side(int from, int to, std::vector<VertexHandle> path, SideKind kind, int feature, int hint = -1) {
    L.sides.push_back({from, to, std::move(path), kind, feature, hint});
    hole_left.push_back(0);
    hole_left.push_back(0);
    return static_cast<int>(L.sides.size()) - 1;
  }

  // Face walks of the current layout: for each dart not facing a hole, the cycle obtained by
  // leaving each node along the dart clockwise-next to the reversed incoming dart (the face stays
  // on the left).
  std::vector<std::vector<int>> faces() const {
    std::vector<std::vector<int>> rot(L.nodes.size());
    for (size_t n = 0; n < L.nodes.size(); ++n) rot[n] = rotation(static_cast<int>(n));
    std::vector<char> seen(2 * L.sides.size(), 0);
    std::vector<std::vector<int>> out;
    for (int d0 = 0; d0 < static_cast<int>(2 * L.sides.size()); ++d0) {
      if (seen[d0] || hole_left[d0]) continue;
      std::vector<int> walk;
      int d = d0;
      while (!seen[d]) {
        seen[d] = 1;
        walk.push_back(d);
        MM_ASSERT(!hole_left[d], "a face walk reached a hole");
        const int node = end_node(d);
        const int r = d ^ 1;
        const auto& around = rot[node];
        const auto it = std::find(around.begin(), around.end(), r);
        MM_ASSERT(it != around.end(), "reversed dart missing at its node");
        const int i = static_cast<int>(it - around.begin());
        d = around[(i + around.size() - 1) % around.size()];
      }
      MM_ASSERT(d == d0, "face walk did not close");
      out.push_back(std::move(walk));
    }
    return out;
  }
};

// Union-find over small index sets.
struct Groups {
  std::vector<int> parent;
  explicit Groups(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) { return parent[x] == x ? x : parent[x] = find(parent[x]); }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

std::string feature_name(const LayoutInput& in, int i) {
  return in.pairs[i].label.empty() ? cat("feature pair ", i + 1) : in.pairs[i].label;
}

// Number of repeated nodes and sides in a face walk (0 for a simple boundary). `extra_corner`, if
// not -1, is the start node of one more (new) side that closes the walk.
int repeats(const std::vector<int>& walk, const SideBuilder& b, int extra_corner = -1) {
  std::map<int, int> nodes, sides;
  if (extra_corner >= 0) ++nodes[extra_corner];
  for (int d : walk) {
    ++nodes[b.start_node(d)];
    ++sides[dart_side(d)];
  }
  int r = 0;
  for (auto [k, c] : nodes) r += c - 1;
  for (auto [k, c] : sides) r += c - 1;
  return r;
}

// Orders a closed path so that, walked forward, the region is on its left when the loop is a
// region boundary; returns false if the vertices are not a closed chain of region edges.
bool orient_loop(const TriMesh& m, std::vector<VertexHandle>& loop, bool* is_boundary) {
  const size_t n = loop.size();
  if (n < 2) return false;
  bool boundary = true, reversed_boundary = true;
  for (size_t i = 0; i < n; ++i) {
    auto h = m.find_halfedge(loop[i], loop[(i + 1) % n]);
    if (!h.is_valid()) return false;
    boundary &= !m.is_boundary(h) && m.is_boundary(m.opposite_halfedge_handle(h));
    reversed_boundary &= m.is_boundary(h);
  }
  if (reversed_boundary) std::reverse(loop.begin(), loop.end()), boundary = true;
  *is_boundary = boundary;
  return true;
}

}  // namespace

namespace {

CompatibleLayouts build_layouts_once(const LayoutInput& in) {
  MM_ASSERT(in.source_mesh && in.target_mesh, "layout input without meshes");
  const std::string who = in.name.empty() ? std::string("the component pair") : in.name;
  if (in.source_faces.empty() || in.target_faces.empty()) throw Error(cat(who, ": a side has no triangles"));
  CompatibleLayouts out{SideLayout(RegionMesh(*in.source_mesh, in.source_faces)),
                        SideLayout(RegionMesh(*in.target_mesh, in.target_faces)), {}, 0, 0, 0, 0, {}};
  SideLayout* layouts[2] = {&out.source, &out.target};
  const char* side_names[2] = {"source", "target"};

  // Topology: genus 0, one piece.
  for (int k = 0; k < 2; ++k) {
    const auto t = topology_summary(layouts[k]->region.mesh());
    if (t.pieces != 1) throw Error(cat(who, ": the ", side_names[k], " side is made of ", t.pieces, " separate pieces"));
    if (t.genus > 0)
      throw Error(cat(who, ": the ", side_names[k], " component has genus ", t.genus,
                      "; patch layouts need genus-0 components. Cut the component so that each part is a disk or a "
                      "sphere with holes (for a handle, cut across it twice)"));
  }

  // Features on the region meshes.
  struct Feature {
    FeatureType type;
    std::vector<VertexHandle> path[2];
    bool boundary = false;
  };
  std::vector<Feature> features(in.pairs.size());
  for (size_t i = 0; i < in.pairs.size(); ++i) {
    const LayoutFeature* f[2] = {&in.pairs[i].source, &in.pairs[i].target};
    if (f[0]->type != f[1]->type)
      throw Error(cat(who, ": ", feature_name(in, static_cast<int>(i)),
                      " pairs features of different types; mixed pairs are resolved before patch partitioning"));
    features[i].type = f[0]->type;
    for (int k = 0; k < 2; ++k) {
      if (f[k]->vertices.empty()) throw Error(cat(who, ": ", feature_name(in, static_cast<int>(i)), " has no vertices"));
      for (auto v : f[k]->vertices) {
        const auto r = layouts[k]->region.region_vertex(v);
        if (!r.is_valid())
          throw Error(cat(who, ": ", feature_name(in, static_cast<int>(i)), " has ", side_names[k], " vertex ",
                          file_index(k == 0 ? *in.source_mesh : *in.target_mesh, v) + 1, " outside the component"));
        features[i].path[k].push_back(r);
      }
    }
  }

  // Nodes: every vertex pair, every line end; deduplicated by their (source, target) vertices.
  std::map<std::pair<int, int>, int> node_of;
  std::vector<std::set<int>> node_features;
  auto node_for = [&](VertexHandle s, VertexHandle t, int feature) {
    auto [it, inserted] = node_of.emplace(std::make_pair(s.idx(), t.idx()), static_cast<int>(out.source.nodes.size()));
    if (inserted) {
      out.source.nodes.push_back(s);
      out.target.nodes.push_back(t);
      out.node_feature.push_back(feature);
    }
    return it->second;
  };
  for (size_t i = 0; i < features.size(); ++i) {
    const auto& f = features[i];
    if (f.type == FeatureType::kVertex) {
      node_for(f.path[0][0], f.path[1][0], static_cast<int>(i));
    } else if (f.type == FeatureType::kLine) {
      if (f.path[0].size() < 2 || f.path[1].size() < 2)
        throw Error(cat(who, ": ", feature_name(in, static_cast<int>(i)), " is a line of fewer than two vertices"));
      node_for(f.path[0].front(), f.path[1].front(), static_cast<int>(i));
      node_for(f.path[0].back(), f.path[1].back(), static_cast<int>(i));
    }
  }
  // A vertex may be paired only once.
  for (int k = 0; k < 2; ++k) {
    std::map<int, int> seen;
    for (size_t n = 0; n < layouts[k]->nodes.size(); ++n) {
      auto [it, inserted] = seen.emplace(layouts[k]->nodes[n].idx(), static_cast<int>(n));
      if (!inserted)
        throw Error(cat(who, ": ", side_names[k], " vertex ", file_index(layouts[k]->region.mesh(), layouts[k]->nodes[n]) + 1,
                        " is paired with two different vertices (", feature_name(in, out.node_feature[it->second]), " and ",
                        feature_name(in, out.node_feature[n]), ")"));
    }
  }

  SideBuilder builders[2] = {SideBuilder(out.source), SideBuilder(out.target)};

  // Loops and lines become sides, split at the nodes on them.
  Groups groups(out.source.nodes.size() + features.size());
  std::vector<int> group_node_base;  // not needed beyond union-find
  std::set<std::vector<int>> boundary_loops_covered[2];
  for (size_t i = 0; i < features.size(); ++i) {
    auto& f = features[i];
    if (f.type == FeatureType::kVertex) continue;
    if (f.type == FeatureType::kLoop) {
      bool boundary[2];
      for (int k = 0; k < 2; ++k)
        if (!orient_loop(layouts[k]->region.mesh(), f.path[k], &boundary[k]))
          throw Error(cat(who, ": ", feature_name(in, static_cast<int>(i)), " on the ", side_names[k],
                          " side is not a closed loop of edges"));
      if (boundary[0] != boundary[1])
        throw Error(cat(who, ": ", feature_name(in, static_cast<int>(i)),
                        " pairs a component boundary with an interior loop; pair boundaries with boundaries"));
      f.boundary = boundary[0];
      for (int k = 0; k < 2; ++k) {
        std::vector<int> key;
        for (auto v : f.path[k]) key.push_back(v.idx());
        std::sort(key.begin(), key.end());
        boundary_loops_covered[k].insert(key);
      }
    }
    // Positions of nodes along the path on each side.
    std::vector<std::pair<int, int>> at[2];  // (position, node)
    for (int k = 0; k < 2; ++k) {
      for (size_t p = 0; p < f.path[k].size(); ++p) {
        for (size_t n = 0; n < layouts[k]->nodes.size(); ++n)
          if (layouts[k]->nodes[n] == f.path[k][p]) at[k].emplace_back(static_cast<int>(p), static_cast<int>(n));
      }
    }
    // Interior loops without a boundary: orient the target like the source by the node order
    // (with fewer than three nodes, both keep the orientation with the smaller region on the left,
    // approximated by the given order).
    if (f.type == FeatureType::kLoop && !f.boundary && at[0].size() >= 3) {
      auto order = [&](int k) {
        std::vector<int> nodes;
        for (auto [p, n] : at[k]) nodes.push_back(n);
        return nodes;
      };
      auto s = order(0), t = order(1);
      auto rotate_to = [](std::vector<int> v, int first) {
        std::rotate(v.begin(), std::find(v.begin(), v.end(), first), v.end());
        return v;
      };
      if (rotate_to(s, s[0]) != rotate_to(t, s[0])) {
        std::reverse(f.path[1].begin(), f.path[1].end());
        at[1].clear();
        for (size_t p = 0; p < f.path[1].size(); ++p)
          for (size_t n = 0; n < layouts[1]->nodes.size(); ++n)
            if (layouts[1]->nodes[n] == f.path[1][p]) at[1].emplace_back(static_cast<int>(p), static_cast<int>(n));
      }
    }
    if (at[0].size() != at[1].size())
      throw Error(cat(who, ": ", feature_name(in, static_cast<int>(i)), " has ", at[0].size(), " feature vertices on the source side and ",
                      at[1].size(), " on the target side; pair the vertices on it one to one"));
    if (at[0].empty())
      throw Error(cat(who, ": loop ", feature_name(in, static_cast<int>(i)),
                      " has no feature vertex pair; at least one is needed to align it"));
    // The nodes must come in the same cyclic (loop) or linear (line) order.
    std::vector<int> ns, nt;
    for (auto [p, n] : at[0]) ns.push_back(n);
    for (auto [p, n] : at[1]) nt.push_back(n);
    if (f.type == FeatureType::kLoop) {
      // The target loop path may start anywhere: walk its nodes from the partner of the source's
      // first one, so that piece j joins the same nodes on both sides.
      const auto first = std::find(nt.begin(), nt.end(), ns[0]);
      if (first != nt.end()) {
        const auto shift = first - nt.begin();
        std::rotate(nt.begin(), first, nt.end());
        std::rotate(at[1].begin(), at[1].begin() + shift, at[1].end());
      }
    }
    if (ns != nt)
      throw Error(cat(who, ": the feature vertices on ", feature_name(in, static_cast<int>(i)),
                      " come in a different order on the two sides; pair them in the same order along the feature"));
    for (int n : ns) groups.unite(n, static_cast<int>(out.source.nodes.size() + i));
    // Split into sides.
    const int count = static_cast<int>(ns.size());
    const int pieces = f.type == FeatureType::kLoop ? count : count - 1;
    for (int j = 0; j < pieces; ++j) {
      std::vector<VertexHandle> piece[2];
      for (int k = 0; k < 2; ++k) {
        const auto& path = f.path[k];
        const int a = at[k][j].first, b = at[k][(j + 1) % count].first;
        const int len = static_cast<int>(path.size());
        if (f.type == FeatureType::kLoop) {
          int p = a;
          do {
            piece[k].push_back(path[p]);
            p = (p + 1) % len;
          } while (p != b);
          piece[k].push_back(path[b]);
        } else {
          piece[k].assign(path.begin() + a, path.begin() + b + 1);
        }
      }
      const SideKind kind = f.type == FeatureType::kLoop ? SideKind::kLoopArc : SideKind::kLineSegment;
      for (int k = 0; k < 2; ++k) {
        const int s = builders[k].add_side(ns[j], ns[(j + 1) % count], piece[k], kind, static_cast<int>(i));
        if (f.boundary) builders[k].hole_left[dart(s, true)] = 1;
      }
    }
  }
  // Every boundary loop of each region must be a loop feature.
  for (int k = 0; k < 2; ++k) {
    for (const auto& loop : boundary_loops(layouts[k]->region.mesh())) {
      std::vector<int> key;
      for (auto h : loop) key.push_back(layouts[k]->region.mesh().to_vertex_handle(h).idx());
      std::sort(key.begin(), key.end());
      if (!boundary_loops_covered[k].count(key))
        throw Error(cat(who, ": a boundary of the ", side_names[k], " component (", loop.size(),
                        " edges) is not paired with a feature on the other side"));
    }
  }

  // Feature groups (Algorithm 4.5, step 1): connected structures of nodes and features.
  std::map<int, std::vector<int>> group_nodes;
  for (size_t n = 0; n < out.source.nodes.size(); ++n) group_nodes[groups.find(static_cast<int>(n))].push_back(static_cast<int>(n));
  std::vector<std::vector<int>> group_list;
  for (auto& [root, nodes] : group_nodes) group_list.push_back(nodes);
  std::vector<int> group_of(out.source.nodes.size());
  for (size_t g = 0; g < group_list.size(); ++g)
    for (int n : group_list[g]) group_of[n] = static_cast<int>(g);
  if (group_list.empty()) throw Error(cat(who, ": no local features to align the pair"));

  // Traces a link on both sides: on the source between the given sectors (any if unset), then on
  // the target between the sectors the source link occupies. Refines when a side has no path.
  std::set<std::pair<int, int>> linked;
  auto try_link = [&](int a, int b, std::optional<Sector> sa, std::optional<Sector> sb, bool refine_source) -> bool {
    std::vector<VertexHandle> src;
    for (int round = 0; round <= kRefinementRounds; ++round) {
      src = builders[0].trace(a, sa.value_or(Sector{}), b, sb.value_or(Sector{}));
      if (!src.empty() || !refine_source) break;
      if (builders[0].refine() == 0) break;
    }
    if (src.empty()) return false;
    const Sector at_a = builders[0].sector_of(a, builders[0].mesh().find_halfedge(src[0], src[1]));
    const Sector at_b = builders[0].sector_of(b, builders[0].mesh().find_halfedge(src.back(), src[src.size() - 2]));
    std::vector<VertexHandle> tgt;
    for (int round = 0; round <= kRefinementRounds; ++round) {
      tgt = builders[1].trace(a, at_a, b, at_b);
      if (!tgt.empty()) break;
      if (builders[1].refine() == 0) break;
    }
    if (tgt.empty()) return false;
    builders[0].add_side(a, b, src, SideKind::kInterLink, -1);
    builders[1].add_side(a, b, tgt, SideKind::kInterLink, -1);
    linked.insert({std::min(a, b), std::max(a, b)});
    return true;
  };

  // The user's links (4.2.4, last paragraph), in order, before the trees.
  std::vector<int> tree_degree(group_list.size(), 0);
  Groups hinted(group_list.size());
  for (size_t h = 0; h < in.links.size(); ++h) {
    const LayoutLinkHint& hint = in.links[h];
    const std::string label = hint.label.empty() ? cat("layout link ", h + 1) : hint.label;
    auto skip = [&](const std::string& reason) {
      if (hint.required) throw Error(cat(who, ": ", label, " cannot be made: ", reason));
      out.skipped_links.push_back({static_cast<int>(h), cat(label, ": ", reason)});
    };
    auto node_at = [&](VertexHandle parent) {
      const auto r = out.source.region.region_vertex(parent);
      for (size_t n = 0; n < out.source.nodes.size(); ++n)
        if (r.is_valid() && out.source.nodes[n] == r) return static_cast<int>(n);
      return -1;
    };
    const int a = node_at(hint.from), b = node_at(hint.to);
    if (a < 0 || b < 0) {
      const VertexHandle missing = a < 0 ? hint.from : hint.to;
      skip(cat("source vertex ", missing.is_valid() ? file_index(*in.source_mesh, missing) + 1 : 0,
               " is not a feature vertex of this component pair"));
      continue;
    }
    if (a == b) {
      skip("its two ends are the same feature vertex");
      continue;
    }
    if (linked.count({std::min(a, b), std::max(a, b)})) {
      skip("the two feature vertices are already linked by an earlier layout link");
      continue;
    }
    std::vector<VertexHandle> via[2];
    bool ok = true;
    for (int k = 0; k < 2 && ok; ++k)
      for (auto p : k == 0 ? hint.source_via : hint.target_via) {
        const auto r = layouts[k]->region.region_vertex(p);
        if (!r.is_valid()) {
          skip(cat(side_names[k], " vertex ", p.is_valid() ? file_index(k == 0 ? *in.source_mesh : *in.target_mesh, p) + 1 : 0,
                   " is not on the component"));
          ok = false;
          break;
        }
        via[k].push_back(r);
      }
    if (!ok) continue;
    std::string why;
    std::vector<VertexHandle> src;
    for (int round = 0; round <= kRefinementRounds; ++round) {
      src = builders[0].trace_via(a, {}, via[0], b, {}, why);
      if (!src.empty() || builders[0].refine() == 0) break;
    }
    if (src.empty()) {
      skip(cat("on the source, ", why));
      continue;
    }
    const Sector at_a = builders[0].sector_of(a, builders[0].mesh().find_halfedge(src[0], src[1]));
    const Sector at_b = builders[0].sector_of(b, builders[0].mesh().find_halfedge(src.back(), src[src.size() - 2]));
    std::vector<VertexHandle> tgt;
    for (int round = 0; round <= kRefinementRounds; ++round) {
      tgt = builders[1].trace_via(a, at_a, via[1], b, at_b, why);
      if (!tgt.empty() || builders[1].refine() == 0) break;
    }
    if (tgt.empty()) {
      skip(cat("on the target, ", why, " between the same neighbouring sides as on the source"));
      continue;
    }
    builders[0].add_side(a, b, src, SideKind::kInterLink, -1, static_cast<int>(h));
    builders[1].add_side(a, b, tgt, SideKind::kInterLink, -1, static_cast<int>(h));
    linked.insert({std::min(a, b), std::max(a, b)});
    ++out.hinted_links;
    if (group_of[a] != group_of[b]) {
      ++tree_degree[group_of[a]];
      ++tree_degree[group_of[b]];
      hinted.unite(group_of[a], group_of[b]);
    }
  }

  // Algorithm 4.6: the first spanning tree, MST fashion, from the group with the most nodes. Groups
  // joined by the user's links count as connected together.
  {
    std::vector<char> connected(group_list.size(), 0);
    auto connect = [&](int g) {
      for (size_t x = 0; x < group_list.size(); ++x)
        if (hinted.find(static_cast<int>(x)) == hinted.find(g)) connected[x] = 1;
    };
    int first = 0;
    for (size_t g = 1; g < group_list.size(); ++g)
      if (group_list[g].size() > group_list[first].size()) first = static_cast<int>(g);
    connect(first);
    while (std::count(connected.begin(), connected.end(), 0) > 0) {
      // Candidate node pairs ordered by straight-line distance on the source; the first that traces
      // on both sides wins (the true shortest path is found among the nearest candidates).
      std::vector<std::tuple<double, int, int>> candidates;
      for (size_t n = 0; n < out.source.nodes.size(); ++n) {
        if (!connected[group_of[n]]) continue;
        for (size_t m = 0; m < out.source.nodes.size(); ++m) {
          if (connected[group_of[m]]) continue;
          const auto pa = out.source.region.mesh().point(out.source.nodes[n]), pb = out.source.region.mesh().point(out.source.nodes[m]);
          candidates.emplace_back((pa - pb).norm(), static_cast<int>(n), static_cast<int>(m));
        }
      }
      std::sort(candidates.begin(), candidates.end());
      // Among the nearest few candidates, take the one with the cheapest source path.
      std::vector<std::tuple<double, int, int>> costed;
      for (size_t c = 0; c < candidates.size() && c < 8; ++c) {
        auto [d, a, b] = candidates[c];
        const auto p = builders[0].trace(a, {}, b, {});
        if (p.empty()) continue;
        // A candidate whose target path, held to the sector its source path leaves by, costs over
        // kSwirl times the target's own cheapest path is tried last: it winds round its start node
        // on the target (a "swirl", Praun et al. 2001) and every later link there winds with it. On
        // the shared fourlegs such links twisted the target's layout round the front legs (issue
        // 15: 381/385 157 -> 53, 381/397 124 -> 85; the other peer pairs and T-U unchanged). The
        // same rule in the second tree made cat_horse worse (2.6 -> 4.6).
        double cost = builders[0].path_cost_of(p);
        const Sector at_a = builders[0].sector_of(a, builders[0].mesh().find_halfedge(p[0], p[1]));
        const auto held = builders[1].trace(a, at_a, b, {});
        // A node without links yet holds the link to no sector: the held path is the target's own.
        if (held.empty()) {
          cost += kSwirlPenalty;
        } else if (!at_a.any()) {
          const auto own = builders[1].trace(a, {}, b, {});
          if (builders[1].path_cost_of(held) > kSwirl * builders[1].path_cost_of(own)) cost += kSwirlPenalty;
        }
        costed.emplace_back(cost, a, b);
      }
      std::sort(costed.begin(), costed.end());
      for (auto [d, a, b] : candidates) costed.emplace_back(std::numeric_limits<double>::infinity(), a, b);
      bool done = false;
      for (auto [d, a, b] : costed) {
        if (try_link(a, b, {}, {}, true)) {
          connect(group_of[b]);
          ++tree_degree[group_of[a]];
          ++tree_degree[group_of[b]];
          ++out.first_tree_links;
          done = true;
          break;
        }
      }
      if (!done) {
        std::string names;
        for (size_t g = 0; g < group_list.size(); ++g)
          if (!connected[g]) names += cat(names.empty() ? "" : ", ", feature_name(in, out.node_feature[group_list[g][0]]));
        throw Error(cat(who, ": the features ", names, " cannot be linked to the others without crossing a link on the ",
                        "target side; add a feature pair nearby or move the features"));
      }
    }
  }

  // Step 3: a second spanning tree over the groups at the root and the leaves of the first, with
  // links between node pairs not linked yet.
  {
    std::vector<int> ends;
    for (size_t g = 0; g < group_list.size(); ++g)
      if (tree_degree[g] == 1) ends.push_back(static_cast<int>(g));
    if (ends.size() >= 2) {
      std::vector<char> in_tree(group_list.size(), 0);
      in_tree[ends[0]] = 1;
      for (size_t step = 1; step < ends.size(); ++step) {
        std::vector<std::tuple<double, int, int>> costed;
        for (int ga : ends) {
          if (!in_tree[ga]) continue;
          for (int gb : ends) {
            if (in_tree[gb]) continue;
            for (int a : group_list[ga])
              for (int b : group_list[gb]) {
                if (linked.count({std::min(a, b), std::max(a, b)})) continue;
                const auto p = builders[0].trace(a, {}, b, {});
                if (!p.empty()) costed.emplace_back(builders[0].path_cost_of(p), a, b);
              }
          }
        }
        std::sort(costed.begin(), costed.end());
        bool done = false;
        for (auto [d, a, b] : costed) {
          if (try_link(a, b, {}, {}, false)) {
            in_tree[group_of[b]] = 1;
            ++out.second_tree_links;
            done = true;
            break;
          }
        }
        if (!done) break;  // the splitting step below completes the layout
      }
    }
  }

  // Splitting links until every patch boundary is simple.
  for (int guard = 0;; ++guard) {
    if (guard > 4 * static_cast<int>(out.source.nodes.size()) + 16)
      throw Error(cat(who, ": patch partitioning did not converge"));
    const auto faces = builders[0].faces();
    int worst = -1, worst_repeats = 0;
    for (size_t f = 0; f < faces.size(); ++f) {
      const int r = repeats(faces[f], builders[0]);
      if (r > worst_repeats) worst_repeats = r, worst = static_cast<int>(f);
    }
    if (worst < 0) break;
    const auto& walk = faces[worst];
    const int m = static_cast<int>(walk.size());
    // Candidate links between corner occurrences i < j of different nodes, scored by the repeats
    // left in the two faces they make, then by distance.
    std::vector<std::tuple<int, double, int, int>> candidates;
    for (int i = 0; i < m; ++i) {
      for (int j = i + 1; j < m; ++j) {
        const int a = builders[0].start_node(walk[i]), b = builders[0].start_node(walk[j]);
        if (a == b) continue;
        std::vector<int> w1(walk.begin() + i, walk.begin() + j), w2(walk.begin() + j, walk.end());
        w2.insert(w2.end(), walk.begin(), walk.begin() + i);
        // Each new face is its part of the walk closed by the new link, which starts at the far end.
        const int left = repeats(w1, builders[0], b) + repeats(w2, builders[0], a);
        if (left >= worst_repeats) continue;
        const auto pa = out.source.region.mesh().point(out.source.nodes[a]), pb = out.source.region.mesh().point(out.source.nodes[b]);
        candidates.emplace_back(left, (pa - pb).norm(), i, j);
      }
    }
    std::sort(candidates.begin(), candidates.end());
    bool done = false;
    for (auto [left, dist, i, j] : candidates) {
      const int a = builders[0].start_node(walk[i]), b = builders[0].start_node(walk[j]);
      // The face's sector at each occurrence: counter-clockwise from the outgoing dart to the
      // reversed incoming dart.
      const Sector sa{walk[i], walk[(i + m - 1) % m] ^ 1}, sb{walk[j], walk[(j + m - 1) % m] ^ 1};
      if (try_link(a, b, sa, sb, true)) {
        ++out.splitting_links;
        done = true;
        break;
      }
    }
    if (!done)
      throw Error(cat(who, ": a patch around ", feature_name(in, out.node_feature[builders[0].start_node(walk[0])]),
                      " cannot be split into disks; add a feature pair there"));
  }

  // Patches on both sides from the face walks, and their triangles.
  for (int k = 0; k < 2; ++k) {
    auto& L = *layouts[k];
    const auto& m = L.region.mesh();
    const auto faces = builders[k].faces();
    const auto on_side = builders[k].side_edges();
    L.patches.clear();
    L.face_patch.assign(m.n_faces(), -1);
    for (size_t f = 0; f < faces.size(); ++f) {
      Patch p;
      p.darts = faces[f];
      for (int d : p.darts) p.corners.push_back(builders[k].start_node(d));
      std::vector<FaceHandle> stack;
      for (int d : p.darts) {
        const auto& path = L.sides[dart_side(d)].path;
        for (size_t i = 0; i + 1 < path.size(); ++i) {
          auto a = path[i], b = path[i + 1];
          if (dart_reversed(d)) a = path[path.size() - 1 - i], b = path[path.size() - 2 - i];
          auto fh = m.face_handle(m.find_halfedge(a, b));
          if (!fh.is_valid()) continue;
          if (L.face_patch[fh.idx()] == static_cast<int>(f)) continue;
          if (L.face_patch[fh.idx()] >= 0)
            throw Error(cat(who, ": internal layout error: two patches claim one triangle on the ", side_names[k], " side"));
          L.face_patch[fh.idx()] = static_cast<int>(f);
          stack.push_back(fh);
        }
      }
      while (!stack.empty()) {
        auto fh = stack.back();
        stack.pop_back();
        for (auto h : m.fh_range(fh)) {
          if (on_side[h.edge().idx()]) continue;
          auto g = h.opp().face();
          if (!g.is_valid()) continue;
          if (L.face_patch[g.idx()] == static_cast<int>(f)) continue;
          MM_ASSERT(L.face_patch[g.idx()] < 0, "patch flood crossed into another patch");
          L.face_patch[g.idx()] = static_cast<int>(f);
          stack.push_back(g);
        }
      }
      L.patches.push_back(std::move(p));
    }
  }
  if (const auto problem = layout_problem(out); !problem.empty())
    throw Error(cat(who, ": no compatible layout (", problem, ")"));
  return out;
}

}  // namespace

CompatibleLayouts build_compatible_layouts(const LayoutInput& in) {
  if (in.links.empty()) return build_layouts_once(in);
  const bool required = std::any_of(in.links.begin(), in.links.end(), [](const LayoutLinkHint& h) { return h.required; });
  try {
    return build_layouts_once(in);
  } catch (const Error& e) {
    LayoutInput plain = in;
    plain.links.clear();
    if (required) {
      // Without the hints: if that fails too, the layout fails for its own reasons.
      try {
        build_layouts_once(plain);
      } catch (const Error&) {
        throw e;
      }
      throw Error(cat("the layout adjustment would break the compatible layout: ", e.what()));
    }
    CompatibleLayouts out = build_layouts_once(plain);
    out.skipped_links.clear();
    for (size_t h = 0; h < in.links.size(); ++h)
      out.skipped_links.push_back({static_cast<int>(h), cat(in.links[h].label.empty() ? cat("layout link ", h + 1) : in.links[h].label,
                                                            ": the layout could not be built with it: ", e.what())});
    return out;
  }
}

std::string layout_problem(const CompatibleLayouts& layouts) {
  const SideLayout* L[2] = {&layouts.source, &layouts.target};
  const char* names[2] = {"source", "target"};
  if (L[0]->nodes.size() != L[1]->nodes.size()) return "different numbers of nodes";
  if (L[0]->sides.size() != L[1]->sides.size()) return "different numbers of sides";
  for (size_t s = 0; s < L[0]->sides.size(); ++s)
    if (L[0]->sides[s].from != L[1]->sides[s].from || L[0]->sides[s].to != L[1]->sides[s].to)
      return cat("side ", s, " joins different nodes");
  if (L[0]->patches.size() != L[1]->patches.size()) return "different numbers of patches";
  for (size_t p = 0; p < L[0]->patches.size(); ++p)
    if (L[0]->patches[p].darts != L[1]->patches[p].darts) return cat("patch ", p, " has different boundaries");
  for (int k = 0; k < 2; ++k) {
    const auto& m = L[k]->region.mesh();
    // Sides: chains of edges that meet only at their end nodes.
    std::vector<int> owner(m.n_vertices(), -1);
    for (size_t n = 0; n < L[k]->nodes.size(); ++n) owner[L[k]->nodes[n].idx()] = -2;
    for (size_t s = 0; s < L[k]->sides.size(); ++s) {
      const auto& path = L[k]->sides[s].path;
      if (path.size() < 2) return cat(names[k], " side ", s, " is too short");
      if (path.front() != L[k]->nodes[L[k]->sides[s].from] || path.back() != L[k]->nodes[L[k]->sides[s].to])
        return cat(names[k], " side ", s, " does not end at its nodes");
      for (size_t i = 0; i + 1 < path.size(); ++i)
        if (!m.find_halfedge(path[i], path[i + 1]).is_valid()) return cat(names[k], " side ", s, " is not a chain of edges");
      for (size_t i = 1; i + 1 < path.size(); ++i) {
        if (owner[path[i].idx()] != -1) return cat(names[k], " side ", s, " touches another side or a node");
        owner[path[i].idx()] = static_cast<int>(s);
      }
    }
    // Patches: every face in one patch; each patch a disk with a simple boundary.
    for (int fp : L[k]->face_patch)
      if (fp < 0) return cat("a ", names[k], " triangle is in no patch");
    std::vector<int> faces(L[k]->patches.size(), 0);
    for (int fp : L[k]->face_patch) ++faces[fp];
    for (size_t p = 0; p < L[k]->patches.size(); ++p) {
      const auto& patch = L[k]->patches[p];
      if (faces[p] == 0) return cat(names[k], " patch ", p, " has no triangles");
      std::set<int> corner_set(patch.corners.begin(), patch.corners.end());
      std::set<int> side_set;
      for (int d : patch.darts) side_set.insert(dart_side(d));
      if (corner_set.size() != patch.corners.size() || side_set.size() != patch.darts.size())
        return cat(names[k], " patch ", p, " is not bounded by a simple loop");
      // Euler characteristic of the patch's triangles: a disk has 1.
      std::set<int> vs, es;
      for (size_t f = 0; f < L[k]->face_patch.size(); ++f) {
        if (L[k]->face_patch[f] != static_cast<int>(p)) continue;
        for (auto v : m.fv_range(m.face_handle(static_cast<int>(f)))) vs.insert(v.idx());
        for (auto e : m.fe_range(m.face_handle(static_cast<int>(f)))) es.insert(e.idx());
      }
      const int chi = static_cast<int>(vs.size()) - static_cast<int>(es.size()) + faces[p];
      if (chi != 1) return cat(names[k], " patch ", p, " is not a disk (Euler characteristic ", chi, ")");
    }
  }
  return {};
}

}  // namespace mm
