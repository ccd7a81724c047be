#include "core/patches/region_mesh.h"

#include "core/base/error.h"

namespace mm {

RegionMesh::RegionMesh(const TriMesh& parent, const std::vector<FaceHandle>& faces) : parent_(&parent) {
  mesh_.add_property(parent_vertex_);
  mesh_.add_property(parent_face_);
  auto file_index = require_file_index(mesh_);
  OpenMesh::VPropHandleT<int> parent_file_index;
  const bool has_file_index = parent.get_property_handle(parent_file_index, kFileIndexProperty);
  region_of_parent_.assign(parent.n_vertices(), -1);
  for (auto f : faces) {
    std::array<VertexHandle, 3> corners;
    int k = 0;
    for (auto v : parent.fv_range(f)) {
      if (region_of_parent_[v.idx()] < 0) {
        auto r = mesh_.add_vertex(parent.point(v));
        mesh_.property(parent_vertex_, r) = v.idx();
        mesh_.property(file_index, r) = has_file_index ? parent.property(parent_file_index, v) : -1;
        region_of_parent_[v.idx()] = r.idx();
      }
      corners[k++] = mesh_.vertex_handle(region_of_parent_[v.idx()]);
    }
    auto g = mesh_.add_face(corners[0], corners[1], corners[2]);
    MM_ASSERT(g.is_valid(), "region face ", f.idx(), " could not be added: the region is not manifold");
    mesh_.property(parent_face_, g) = f.idx();
  }
}

VertexHandle RegionMesh::parent_vertex(VertexHandle v) const {
  const int p = mesh_.property(parent_vertex_, v);
  return p >= 0 ? parent_->vertex_handle(p) : VertexHandle();
}

VertexHandle RegionMesh::region_vertex(VertexHandle p) const {
  if (!p.is_valid() || p.idx() >= static_cast<int>(region_of_parent_.size())) return VertexHandle();
  const int r = region_of_parent_[p.idx()];
  return r >= 0 ? mesh_.vertex_handle(r) : VertexHandle();
}

FaceHandle RegionMesh::parent_face(FaceHandle f) const { return parent_->face_handle(mesh_.property(parent_face_, f)); }

VertexHandle RegionMesh::split_edge(EdgeHandle e, double t) {
  MM_ASSERT(!mesh_.is_boundary(e), "refinement must not split a boundary edge");
  MM_ASSERT(t > 0 && t < 1, "split parameter ", t);
  auto h = mesh_.halfedge_handle(e, 0);
  const auto a = mesh_.point(mesh_.from_vertex_handle(h)), b = mesh_.point(mesh_.to_vertex_handle(h));
  // The two faces beside the edge, with their third vertices: after the split, each new face around
  // the new vertex contains exactly one of the two third vertices and lies in that face's parent.
  const auto c0 = mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h));
  const int p0 = mesh_.property(parent_face_, mesh_.face_handle(h));
  const int p1 = mesh_.property(parent_face_, mesh_.opposite_face_handle(h));
  auto v = mesh_.add_vertex(a + (b - a) * t);
  mesh_.property(parent_vertex_, v) = -1;
  OpenMesh::VPropHandleT<int> file_index;
  mesh_.get_property_handle(file_index, kFileIndexProperty);
  mesh_.property(file_index, v) = -1;
  mesh_.split_edge(e, v);
  for (auto f : mesh_.vf_range(v)) {
    bool has_c0 = false;
    for (auto w : mesh_.fv_range(f)) has_c0 |= w == c0;
    mesh_.property(parent_face_, f) = has_c0 ? p0 : p1;
  }
  ++added_;
  return v;
}

VertexHandle RegionMesh::split_face(FaceHandle f) {
  const int parent = mesh_.property(parent_face_, f);
  OpenMesh::Vec3d centroid(0, 0, 0);
  for (auto v : mesh_.fv_range(f)) centroid += mesh_.point(v);
  auto v = mesh_.add_vertex(centroid / 3.0);
  mesh_.property(parent_vertex_, v) = -1;
  OpenMesh::VPropHandleT<int> file_index;
  mesh_.get_property_handle(file_index, kFileIndexProperty);
  mesh_.property(file_index, v) = -1;
  mesh_.split(f, v);
  for (auto g : mesh_.vf_range(v)) mesh_.property(parent_face_, g) = parent;
  ++added_;
  return v;
}

}  // namespace mm
