// A component (or a union of components) of a mesh extracted as a mesh of its own, which patch
// partitioning may refine (thesis 4.2.4: "we cut triangles where appropriate and insert new edges").
//
// Refinement only splits edges inside the region, never an edge on the region's boundary, so the
// boundary loops stay exactly the parent mesh's edges and two regions that share a boundary keep
// matching it. A new vertex lies on the edge it split, hence on the parent surface; every vertex
// knows the parent vertex it copies (or -1 for a new one) and every face the parent face it lies in.
#pragma once

#include <vector>

#include "core/mesh/mesh.h"

namespace mm {

class RegionMesh {
 public:
  // Copies `faces` of `parent` (any order; they must form a manifold region).
  RegionMesh(const TriMesh& parent, const std::vector<FaceHandle>& faces);

  const TriMesh& mesh() const { return mesh_; }
  const TriMesh& parent() const { return *parent_; }

  // The parent vertex a region vertex copies, or an invalid handle for a vertex added by refinement.
  VertexHandle parent_vertex(VertexHandle v) const;
  // The region vertex copying parent vertex `p`, or invalid if `p` is not in the region.
  VertexHandle region_vertex(VertexHandle p) const;
  // The parent face a region face lies in.
  FaceHandle parent_face(FaceHandle f) const;
  // Vertices added by refinement so far.
  int added_vertices() const { return added_; }

  // Splits interior edge `e` at parameter t in (0, 1) from its halfedge 0's origin; returns the new
  // vertex. Boundary edges are never split (MM_ASSERT).
  VertexHandle split_edge(EdgeHandle e, double t = 0.5);
  // Splits face `f` at its centroid into three; returns the new vertex.
  VertexHandle split_face(FaceHandle f);

  bool is_boundary(EdgeHandle e) const { return mesh_.is_boundary(e); }

 private:
  const TriMesh* parent_;
  TriMesh mesh_;
  OpenMesh::VPropHandleT<int> parent_vertex_;
  OpenMesh::FPropHandleT<int> parent_face_;
  std::vector<int> region_of_parent_;  // parent vertex -> region vertex, -1 if absent
  int added_ = 0;
};

}  // namespace mm
