#include "core/mesh/mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace mm {

OpenMesh::VPropHandleT<int> require_file_index(TriMesh& mesh) {
  OpenMesh::VPropHandleT<int> handle;
  if (!mesh.get_property_handle(handle, kFileIndexProperty)) {
    mesh.add_property(handle, kFileIndexProperty);
    mesh.property(handle).set_persistent(true);
    for (auto v : mesh.vertices()) mesh.property(handle, v) = -1;
  }
  return handle;
}

int file_index(const TriMesh& mesh, VertexHandle v) {
  OpenMesh::VPropHandleT<int> handle;
  if (!mesh.get_property_handle(handle, kFileIndexProperty)) return -1;
  return mesh.property(handle, v);
}

namespace {
void triangle_points(const TriMesh& mesh, FaceHandle f, Eigen::Vector3d p[3]) {
  int i = 0;
  for (auto v : mesh.fv_range(f)) p[i++] = to_eigen(mesh.point(v));
}
}  // namespace

Eigen::Vector3d face_normal(const TriMesh& mesh, FaceHandle f) {
  Eigen::Vector3d p[3];
  triangle_points(mesh, f, p);
  Eigen::Vector3d n = (p[1] - p[0]).cross(p[2] - p[0]);
  const double len = n.norm();
  return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
}

double face_area(const TriMesh& mesh, FaceHandle f) {
  Eigen::Vector3d p[3];
  triangle_points(mesh, f, p);
  return 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
}

Eigen::Vector3d face_centroid(const TriMesh& mesh, FaceHandle f) {
  Eigen::Vector3d p[3];
  triangle_points(mesh, f, p);
  return (p[0] + p[1] + p[2]) / 3.0;
}

double edge_length(const TriMesh& mesh, EdgeHandle e) {
  auto h = mesh.halfedge_handle(e, 0);
  return (mesh.point(mesh.to_vertex_handle(h)) - mesh.point(mesh.from_vertex_handle(h))).norm();
}

double signed_volume(const TriMesh& mesh) {
  double volume = 0;
  for (auto f : mesh.faces()) {
    Eigen::Vector3d p[3];
    triangle_points(mesh, f, p);
    volume += p[0].dot(p[1].cross(p[2]));
  }
  return volume / 6.0;
}

std::vector<std::array<int, 3>> triangle_indices(const TriMesh& mesh) {
  std::vector<std::array<int, 3>> triangles;
  triangles.reserve(mesh.n_faces());
  for (auto f : mesh.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (auto v : mesh.fv_range(f)) t[k++] = v.idx();
    triangles.push_back(t);
  }
  return triangles;
}

double total_area(const TriMesh& mesh) {
  double area = 0;
  for (auto f : mesh.faces()) area += face_area(mesh, f);
  return area;
}

double bounding_box_diagonal(const TriMesh& mesh) {
  if (mesh.n_vertices() == 0) return 0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (auto v : mesh.vertices()) {
    const auto p = to_eigen(mesh.point(v));
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

std::vector<std::vector<HalfedgeHandle>> boundary_loops(const TriMesh& mesh) {
  std::vector<std::vector<HalfedgeHandle>> loops;
  std::vector<char> seen(mesh.n_halfedges(), 0);
  for (auto h : mesh.halfedges()) {
    if (!h.is_boundary() || seen[h.idx()]) continue;
    std::vector<HalfedgeHandle> loop;
    auto cur = h;
    do {
      seen[cur.idx()] = 1;
      loop.push_back(cur);
      cur = cur.next();
    } while (cur != h && !seen[cur.idx()]);
    loops.push_back(std::move(loop));
  }
  return loops;
}

TopologySummary topology_summary(const TriMesh& mesh) {
  TopologySummary s;
  s.vertices = static_cast<int>(mesh.n_vertices());
  s.edges = static_cast<int>(mesh.n_edges());
  s.faces = static_cast<int>(mesh.n_faces());
  s.euler_characteristic = s.vertices - s.edges + s.faces;

  // Pieces by face adjacency; per piece its own characteristic and boundary count.
  std::vector<int> piece(mesh.n_faces(), -1);
  std::vector<int> stack;
  for (auto f : mesh.faces()) {
    if (piece[f.idx()] >= 0) continue;
    const int id = s.pieces++;
    piece[f.idx()] = id;
    stack.push_back(f.idx());
    while (!stack.empty()) {
      auto g = mesh.face_handle(stack.back());
      stack.pop_back();
      for (auto n : mesh.ff_range(g)) {
        if (piece[n.idx()] < 0) {
          piece[n.idx()] = id;
          stack.push_back(n.idx());
        }
      }
    }
  }
  std::vector<int> chi(s.pieces, 0), loops_of(s.pieces, 0);
  for (auto f : mesh.faces()) chi[piece[f.idx()]] += 1;
  for (auto e : mesh.edges()) {
    auto h = mesh.halfedge_handle(e, 0);
    auto f = mesh.face_handle(h).is_valid() ? mesh.face_handle(h) : mesh.opposite_face_handle(h);
    if (f.is_valid()) chi[piece[f.idx()]] -= 1;
  }
  for (auto v : mesh.vertices()) {
    for (auto f : mesh.vf_range(v)) {
      chi[piece[f.idx()]] += 1;
      break;
    }
  }
  const auto loops = boundary_loops(mesh);
  s.boundary_loops = static_cast<int>(loops.size());
  for (const auto& loop : loops) {
    auto f = mesh.opposite_face_handle(loop.front());
    if (f.is_valid()) loops_of[piece[f.idx()]] += 1;
  }
  for (int i = 0; i < s.pieces; ++i) s.genus += (2 - chi[i] - loops_of[i]) / 2;
  return s;
}

}  // namespace mm
