// Local features and feature paths (thesis 4.2.1).
//
// A local feature lives on one mesh and is a vertex path of that (parent) mesh:
//   - a feature vertex: one vertex;
//   - a feature line: a chain of mesh edges, given as its whole vertex path; its two ends are
//     feature vertices;
//   - a feature loop: a closed chain of mesh edges, given as its vertex path without repeating the
//     first vertex. A component boundary is a loop.
// The user picks a few vertices; the path between consecutive picks is the cheapest edge path under
// the thesis's cost Cost(e) = len(e) * dihedral(e) / pi (core/mesh/paths.h), so that paths follow
// creases (Fig 4.12b). Every path stays inside its Region: the faces of one side of a component
// pair.
#pragma once

#include <string>
#include <vector>

#include "core/mesh/mesh.h"
#include "core/mesh/paths.h"
#include "core/project/project.h"

namespace mm::local {

// The faces of one side of a component pair (one or more components of one mesh), with the
// queries feature paths need. Holds a reference to the mesh, which must outlive it.
class Region {
 public:
  Region(const TriMesh& mesh, const std::vector<FaceHandle>& faces);

  const TriMesh& mesh() const { return *mesh_; }
  const std::vector<FaceHandle>& faces() const { return faces_; }
  bool contains(FaceHandle f) const { return f.is_valid() && in_[f.idx()] != 0; }
  // An edge is inside the region if at least one of its faces is (boundary edges included).
  bool contains(EdgeHandle e) const;
  // A vertex is inside the region if one of its faces is.
  bool contains(VertexHandle v) const;
  // Is v on a boundary loop of the region (an edge of v has exactly one face in the region)?
  bool on_boundary(VertexHandle v) const;
  // The filter "edge inside the region" for shortest_path.
  EdgeFilter edge_filter() const;

 private:
  const TriMesh* mesh_;
  std::vector<FaceHandle> faces_;
  std::vector<char> in_;  // per face of the mesh
};

// One boundary loop of a region: the region is on the left of every halfedge (counter-clockwise
// seen from outside the region).
struct RegionLoop {
  std::vector<HalfedgeHandle> halfedges;
  std::vector<VertexHandle> vertices;  // from-vertex of each halfedge, in order (the loop's path)
  std::vector<int> key;                // sorted edge indices: the loop's identity on its mesh
  double length = 0;                   // sum of edge lengths, mesh units
};

// The boundary loops of a region, each starting at its halfedge of smallest index (deterministic).
std::vector<RegionLoop> region_loops(const Region& region);

// Feature path queries (4.2.1). All return vertex paths of the region's mesh, or empty when no path
// inside the region exists.
//
// The cheapest path from any vertex of `from` to any vertex of `to` (multi-source Dijkstra: the
// thesis's set-to-set query, e.g. between two feature loops); the first vertex is in `from`, the
// last in `to`. Equals the best of all vertex-to-vertex paths (tests/local/test_paths.cpp).
// `cost` defaults to the dihedral cost; `avoid` (per mesh vertex, may be empty) marks vertices the
// path may not pass through (its ends may still be marked).
std::vector<VertexHandle> feature_path(const Region& region, const std::vector<VertexHandle>& from,
                                       const std::vector<VertexHandle>& to, const EdgeCost& cost = {},
                                       const std::vector<char>& avoid = {});

// Path lengths (Euclidean edge lengths, the thesis's "distance between two mesh vertices", 4.2.3)
// from the nearest vertex of `sources` to every vertex of the mesh, moving only along edges inside
// the region; +infinity where unreachable. Indexed by vertex index.
std::vector<double> distances_from(const Region& region, const std::vector<VertexHandle>& sources);

// A feature line through `picks` (at least two distinct vertices of the region, in order): the
// cheapest paths between consecutive picks, joined into one simple path. Paths avoid the region's
// boundary vertices (other than picks) where they can, so that the line does not touch a boundary
// loop. Throws mm::Error naming `what` (e.g. "feature pair 2, source") when a pick is outside the
// region or no simple path exists.
std::vector<VertexHandle> line_through(const Region& region, const std::vector<VertexHandle>& picks,
                                       const std::string& what);

// A feature loop through `picks` (at least two distinct vertices, in order), closed with a path from
// the last pick back to the first; the result is a simple closed path without repeating the first
// vertex, at least three vertices long. Throws mm::Error as line_through, and when the loop cannot
// be closed without crossing itself.
std::vector<VertexHandle> loop_through(const Region& region, const std::vector<VertexHandle>& picks,
                                       const std::string& what);

// Length (sum of Euclidean edge lengths) of a vertex path; `closed` adds the edge back to the start.
double path_length(const TriMesh& mesh, const std::vector<VertexHandle>& path, bool closed = false);

// The vertex of a closed loop `loop` half the loop's length away from loop[start] (the "opposite"
// vertex of 4.2.3), measured along the loop in either direction; ties go to the lower position.
int opposite_on_loop(const TriMesh& mesh, const std::vector<VertexHandle>& loop, int start);

}  // namespace mm::local
