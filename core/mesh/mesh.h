// The triangle mesh every Metamorph module works on: an OpenMesh half-edge TriMesh in double
// precision, with one persistent vertex property, the vertex's index in the input file.
//
// Conventions (thesis 3.1.1): triangles are oriented counter-clockwise seen from outside, so the
// face of a halfedge lies on its left; face normals point outward.
#pragma once

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <Eigen/Core>
#include <array>
#include <vector>

namespace mm {

struct MeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::PrevHalfedge);
  FaceAttributes(OpenMesh::Attributes::Status);
};

using TriMesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;
using VertexHandle = OpenMesh::VertexHandle;
using FaceHandle = OpenMesh::FaceHandle;
using EdgeHandle = OpenMesh::EdgeHandle;
using HalfedgeHandle = OpenMesh::SmartHalfedgeHandle;

inline Eigen::Vector3d to_eigen(const OpenMesh::Vec3d& p) { return {p[0], p[1], p[2]}; }
inline OpenMesh::Vec3d to_om(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// The name of the persistent vertex property holding the 0-based index of the vertex in the file it
// was loaded from (the "OBJ vertex index" the project file uses), or -1 for a vertex Metamorph
// created (refinement, intersections). A vertex split off a pinched vertex keeps the index of the
// vertex it was split from; welded duplicates keep the smallest index.
inline constexpr const char* kFileIndexProperty = "mm:file_index";

// Adds the file-index property to `mesh` (all -1) if it has none; returns its handle.
OpenMesh::VPropHandleT<int> require_file_index(TriMesh& mesh);
// The file index of `v`; -1 if the mesh has no such property or the vertex was created.
int file_index(const TriMesh& mesh, VertexHandle v);

// Geometry of one triangle (positions of its three vertices in halfedge order).
Eigen::Vector3d face_normal(const TriMesh& mesh, FaceHandle f);  // unit, or zero if degenerate
double face_area(const TriMesh& mesh, FaceHandle f);
Eigen::Vector3d face_centroid(const TriMesh& mesh, FaceHandle f);
double edge_length(const TriMesh& mesh, EdgeHandle e);
// The triangles as vertex-index triples in halfedge order, by face index.
std::vector<std::array<int, 3>> triangle_indices(const TriMesh& mesh);

// Signed volume enclosed by the mesh (positive for a closed, outward-facing surface). Meaningful only
// for closed meshes; an open mesh gives the volume of the cone from the origin.
double signed_volume(const TriMesh& mesh);
double total_area(const TriMesh& mesh);
// Axis-aligned bounding box diagonal length (0 for an empty mesh).
double bounding_box_diagonal(const TriMesh& mesh);

// Topology summary of a (connected or not) surface.
struct TopologySummary {
  int vertices = 0;
  int edges = 0;
  int faces = 0;
  int boundary_loops = 0;   // loops of edges with one incident face
  int pieces = 0;           // face-connected pieces
  int euler_characteristic = 0;
  int genus = 0;            // sum over pieces of (2 - chi - b) / 2
  bool closed() const { return boundary_loops == 0; }
};
TopologySummary topology_summary(const TriMesh& mesh);

// The boundary loops of the mesh: each a list of boundary halfedges (halfedges without a face), in
// order, so that following them walks the hole.
std::vector<std::vector<HalfedgeHandle>> boundary_loops(const TriMesh& mesh);

}  // namespace mm
