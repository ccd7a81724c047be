#include "core/mesh/paths.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "core/base/error.h"

namespace mm {

EdgeCost edge_length_cost(const TriMesh& mesh) {
  return [&mesh](EdgeHandle e) { return edge_length(mesh, e); };
}

double dihedral_angle(const TriMesh& mesh, EdgeHandle e) {
  auto h = mesh.halfedge_handle(e, 0);
  FaceHandle f = mesh.face_handle(h), g = mesh.opposite_face_handle(h);
  if (!f.is_valid() || !g.is_valid()) return M_PI;
  const Eigen::Vector3d nf = face_normal(mesh, f), ng = face_normal(mesh, g);
  // The angle between the normals is 0 for a flat edge; the dihedral angle is its supplement.
  const double c = std::clamp(nf.dot(ng), -1.0, 1.0);
  return M_PI - std::acos(c);
}

EdgeCost dihedral_cost(const TriMesh& mesh) {
  return [&mesh](EdgeHandle e) { return edge_length(mesh, e) * dihedral_angle(mesh, e) / M_PI; };
}

std::vector<VertexHandle> shortest_path(const TriMesh& mesh, const std::vector<VertexHandle>& sources,
                                        const std::vector<VertexHandle>& targets, const EdgeCost& cost,
                                        const EdgeFilter& allowed) {
  const size_t n = mesh.n_vertices();
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<int> parent(n, -1);
  std::vector<char> is_target(n, 0), done(n, 0);
  for (auto t : targets) is_target[t.idx()] = 1;
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (auto s : sources) {
    if (dist[s.idx()] == 0) continue;
    dist[s.idx()] = 0;
    queue.push({0.0, s.idx()});
  }
  int reached = -1;
  while (!queue.empty()) {
    auto [d, v] = queue.top();
    queue.pop();
    if (done[v]) continue;
    done[v] = 1;
    if (is_target[v]) {
      reached = v;
      break;
    }
    for (auto h : mesh.voh_range(mesh.vertex_handle(v))) {
      const auto e = h.edge();
      if (allowed && !allowed(e)) continue;
      const int w = h.to().idx();
      const double c = cost(e);
      MM_ASSERT(c >= 0, "negative edge cost ", c);
      if (d + c < dist[w]) {
        dist[w] = d + c;
        parent[w] = v;
        queue.push({dist[w], w});
      }
    }
  }
  std::vector<VertexHandle> path;
  for (int v = reached; v >= 0; v = parent[v]) path.push_back(mesh.vertex_handle(v));
  std::reverse(path.begin(), path.end());
  return path;
}

std::vector<VertexHandle> shortest_path(const TriMesh& mesh, VertexHandle from, VertexHandle to, const EdgeCost& cost,
                                        const EdgeFilter& allowed) {
  return shortest_path(mesh, std::vector<VertexHandle>{from}, std::vector<VertexHandle>{to}, cost, allowed);
}

double path_cost(const TriMesh& mesh, const std::vector<VertexHandle>& path, const EdgeCost& cost) {
  double total = 0;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    auto h = mesh.find_halfedge(path[i], path[i + 1]);
    MM_ASSERT(h.is_valid(), "path vertices ", path[i].idx(), " and ", path[i + 1].idx(), " are not adjacent");
    total += cost(mesh.edge_handle(h));
  }
  return total;
}

}  // namespace mm
