// Local features and feature paths (thesis 4.2.1).
#include "core/local/features.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <set>

#include "core/base/error.h"

namespace mm::local {

Region::Region(const TriMesh& mesh, const std::vector<FaceHandle>& faces)
    : mesh_(&mesh), faces_(faces), in_(mesh.n_faces(), 0) {
  std::sort(faces_.begin(), faces_.end());
  faces_.erase(std::unique(faces_.begin(), faces_.end()), faces_.end());
  for (auto f : faces_) {
    MM_ASSERT(f.is_valid() && f.idx() < static_cast<int>(mesh.n_faces()), "region face out of range");
    in_[f.idx()] = 1;
  }
}

bool Region::contains(EdgeHandle e) const {
  const auto h = mesh_->halfedge_handle(e, 0);
  return contains(mesh_->face_handle(h)) || contains(mesh_->opposite_face_handle(h));
}

bool Region::contains(VertexHandle v) const {
  for (auto f : mesh_->vf_range(v))
    if (contains(f)) return true;
  return false;
}

bool Region::on_boundary(VertexHandle v) const {
  for (auto h : mesh_->voh_range(v)) {
    const bool a = contains(h.face()), b = contains(h.opp().face());
    if (a != b) return true;
  }
  return false;
}

EdgeFilter Region::edge_filter() const {
  return [this](EdgeHandle e) { return contains(e); };
}

std::vector<RegionLoop> region_loops(const Region& region) {
  const TriMesh& m = region.mesh();
  auto is_boundary = [&](OpenMesh::SmartHalfedgeHandle h) {
    return region.contains(h.face()) && !region.contains(h.opp().face());
  };
  std::vector<char> visited(m.n_halfedges(), 0);
  std::vector<RegionLoop> loops;
  // Walk from each unvisited boundary halfedge, smallest index first, so that loops are found in a
  // deterministic order and start at their smallest halfedge.
  std::vector<OpenMesh::SmartHalfedgeHandle> starts;
  for (auto f : region.faces())
    for (auto h : m.fh_range(f))
      if (is_boundary(h)) starts.push_back(h);
  std::sort(starts.begin(), starts.end(), [](auto a, auto b) { return a.idx() < b.idx(); });
  for (auto h0 : starts) {
    if (visited[h0.idx()]) continue;
    RegionLoop loop;
    auto cur = h0;
    while (!visited[cur.idx()]) {
      visited[cur.idx()] = 1;
      loop.halfedges.push_back(cur);
      loop.vertices.push_back(cur.from());
      loop.key.push_back(cur.edge().idx());
      loop.length += edge_length(m, cur.edge());
      // The next boundary halfedge: rotate around cur's end vertex through the region's faces.
      auto next = cur.next();
      int guard = 0;
      while (!is_boundary(next)) {
        next = next.opp().next();
        MM_ASSERT(++guard < 100000, "runaway boundary walk around vertex ", cur.to().idx());
      }
      cur = next;
    }
    MM_ASSERT(cur == h0, "region boundary walk did not close");
    std::sort(loop.key.begin(), loop.key.end());
    loops.push_back(std::move(loop));
  }
  return loops;
}

namespace {

// Dijkstra from `from` to `to` inside the region, not through `avoid_vertex` (unless it is an end)
// nor along `avoid_edge`.
std::vector<VertexHandle> constrained_path(const Region& region, const std::vector<VertexHandle>& from,
                                           const std::vector<VertexHandle>& to, const EdgeCost& cost,
                                           const std::vector<char>& avoid_vertex, const std::vector<char>& avoid_edge) {
  const TriMesh& m = region.mesh();
  std::vector<char> end(m.n_vertices(), 0);
  for (auto v : from) end[v.idx()] = 1;
  for (auto v : to) end[v.idx()] = 1;
  auto allowed = [&](EdgeHandle e) {
    if (!region.contains(e)) return false;
    if (!avoid_edge.empty() && avoid_edge[e.idx()]) return false;
    if (avoid_vertex.empty()) return true;
    const auto h = m.halfedge_handle(e, 0);
    for (auto v : {m.from_vertex_handle(h), m.to_vertex_handle(h)})
      if (avoid_vertex[v.idx()] && !end[v.idx()]) return false;
    return true;
  };
  return shortest_path(m, from, to, cost ? cost : dihedral_cost(m), allowed);
}

std::string describe_vertices(const TriMesh& m, const std::vector<VertexHandle>& picks) {
  std::string s;
  for (size_t i = 0; i < picks.size(); ++i) s += cat(i ? ", " : "", file_index(m, picks[i]));
  return s;
}

// The chain of cheapest paths through picks (closed: back to the first), simple.
std::vector<VertexHandle> chain_through(const Region& region, const std::vector<VertexHandle>& picks, bool closed,
                                        const std::string& what) {
  const TriMesh& m = region.mesh();
  const char* kind = closed ? "loop" : "line";
  const size_t need = 2;
  if (picks.size() < need)
    throw Error(cat(what, ": a feature ", kind, " needs at least ", need, " picked vertices, got ", picks.size()));
  for (auto v : picks) {
    if (!v.is_valid() || v.idx() >= static_cast<int>(m.n_vertices()) || !region.contains(v))
      throw Error(cat(what, ": vertex ", v.is_valid() ? file_index(m, v) : -1, " of the feature ", kind,
                      " is not on the component; pick vertices of the component the feature belongs to"));
  }
  for (size_t i = 0; i < picks.size(); ++i)
    for (size_t j = i + 1; j < picks.size(); ++j)
      if (picks[i] == picks[j])
        throw Error(cat(what, ": vertex ", file_index(m, picks[i]), " is picked twice for the feature ", kind,
                        " (a feature ", kind, " may not cross itself); pick each vertex once"));
  // Boundary vertices are avoided where possible (a line touching a boundary loop between its ends
  // would merge two features into one).
  std::vector<char> boundary(m.n_vertices(), 0);
  for (auto f : region.faces())
    for (auto v : m.fv_range(f))
      if (region.on_boundary(v)) boundary[v.idx()] = 1;
  std::vector<char> used(m.n_vertices(), 0), used_edge(m.n_edges(), 0);
  for (auto v : picks) used[v.idx()] = 1;  // later picks may only be reached as segment ends
  std::vector<VertexHandle> path{picks[0]};
  const size_t segments = closed ? picks.size() : picks.size() - 1;
  for (size_t s = 0; s < segments; ++s) {
    const VertexHandle a = picks[s], b = picks[(s + 1) % picks.size()];
    std::vector<char> avoid = used;
    for (size_t v = 0; v < avoid.size(); ++v) avoid[v] = avoid[v] || boundary[v];
    auto seg = constrained_path(region, {a}, {b}, {}, avoid, used_edge);
    if (seg.empty()) seg = constrained_path(region, {a}, {b}, {}, used, used_edge);
    if (seg.empty()) {
      if (closed && s + 1 == segments)
        throw Error(cat(what, ": the feature loop through vertices ", describe_vertices(m, picks),
                        " cannot be closed inside the component without crossing itself; pick at least three vertices "
                        "spread around the feature"));
      throw Error(cat(what, ": vertices ", file_index(m, a), " and ", file_index(m, b), " of the feature ", kind,
                      " cannot be joined inside the component without crossing the ", kind,
                      " itself; pick the vertices in order along the feature"));
    }
    for (size_t i = 1; i < seg.size(); ++i) {
      used_edge[m.edge_handle(m.find_halfedge(seg[i - 1], seg[i])).idx()] = 1;
      if (i + 1 < seg.size()) used[seg[i].idx()] = 1;
      path.push_back(seg[i]);
    }
  }
  if (closed) {
    MM_ASSERT(path.back() == path.front(), "closed chain does not return to its start");
    path.pop_back();
    if (path.size() < 3)
      throw Error(cat(what, ": the feature loop through vertices ", describe_vertices(m, picks),
                      " encloses nothing; pick at least three vertices around the feature"));
  }
  return path;
}

}  // namespace

std::vector<VertexHandle> feature_path(const Region& region, const std::vector<VertexHandle>& from,
                                       const std::vector<VertexHandle>& to, const EdgeCost& cost,
                                       const std::vector<char>& avoid) {
  return constrained_path(region, from, to, cost, avoid, {});
}

std::vector<double> distances_from(const Region& region, const std::vector<VertexHandle>& sources) {
  const TriMesh& m = region.mesh();
  std::vector<double> dist(m.n_vertices(), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (auto s : sources) {
    dist[s.idx()] = 0;
    queue.push({0.0, s.idx()});
  }
  while (!queue.empty()) {
    auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    for (auto h : m.voh_range(m.vertex_handle(v))) {
      if (!region.contains(h.edge())) continue;
      const double nd = d + edge_length(m, h.edge());
      const int w = h.to().idx();
      if (nd < dist[w]) {
        dist[w] = nd;
        queue.push({nd, w});
      }
    }
  }
  return dist;
}

std::vector<VertexHandle> line_through(const Region& region, const std::vector<VertexHandle>& picks,
                                       const std::string& what) {
  return chain_through(region, picks, false, what);
}

std::vector<VertexHandle> loop_through(const Region& region, const std::vector<VertexHandle>& picks,
                                       const std::string& what) {
  return chain_through(region, picks, true, what);
}

double path_length(const TriMesh& mesh, const std::vector<VertexHandle>& path, bool closed) {
  double total = 0;
  for (size_t i = 0; i + 1 < path.size(); ++i) total += (mesh.point(path[i + 1]) - mesh.point(path[i])).norm();
  if (closed && path.size() > 1) total += (mesh.point(path.front()) - mesh.point(path.back())).norm();
  return total;
}

int opposite_on_loop(const TriMesh& mesh, const std::vector<VertexHandle>& loop, int start) {
  const int n = static_cast<int>(loop.size());
  MM_ASSERT(n >= 2 && start >= 0 && start < n, "opposite_on_loop: bad loop or start");
  std::vector<double> at(n, 0);  // arc length from loop[start], forward
  for (int i = 1; i < n; ++i) {
    const int a = (start + i - 1) % n, b = (start + i) % n;
    at[i] = at[i - 1] + (mesh.point(loop[b]) - mesh.point(loop[a])).norm();
  }
  const double total = at[n - 1] + (mesh.point(loop[start]) - mesh.point(loop[(start + n - 1) % n])).norm();
  int best = -1;
  double best_gap = std::numeric_limits<double>::infinity();
  for (int i = 1; i < n; ++i) {
    const double gap = std::abs(at[i] - total / 2);
    const int pos = (start + i) % n;
    if (gap < best_gap - 1e-12 * total || (std::abs(gap - best_gap) <= 1e-12 * total && pos < best)) {
      best_gap = gap;
      best = pos;
    }
  }
  return best;
}

}  // namespace mm::local
