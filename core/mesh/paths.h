// Shortest paths over mesh edges (Dijkstra). Used by the decomposition tools (Algorithm A.2 and
// passing triangles: plain edge length) and by local features (4.2.1: dihedral-weighted cost).
#pragma once

#include <functional>
#include <vector>

#include "core/mesh/mesh.h"

namespace mm {

// Cost of traversing an edge; must be non-negative. Edges for which `allowed` is false are never
// used.
using EdgeCost = std::function<double(EdgeHandle)>;
using EdgeFilter = std::function<bool(EdgeHandle)>;

// Euclidean edge length, the cost of Algorithm A.2.
EdgeCost edge_length_cost(const TriMesh& mesh);

// The dihedral angle of an edge in [0, pi], measured so that a flat edge has pi and a sharp crease a
// small angle (thesis 4.2.1); pi for an edge with fewer than two faces.
double dihedral_angle(const TriMesh& mesh, EdgeHandle e);

// Thesis 4.2.1: Cost(e) = len(e) * dihedral(e) / pi, so that paths prefer creases (Fig 4.12b).
// Units: the mesh's length units.
EdgeCost dihedral_cost(const TriMesh& mesh);

// The cheapest path from any vertex of `sources` to any vertex of `targets`, as the vertex sequence
// (first element in `sources`, last in `targets`). Empty if no target can be reached. If a vertex is
// in both sets the path is that single vertex.
std::vector<VertexHandle> shortest_path(const TriMesh& mesh, const std::vector<VertexHandle>& sources,
                                        const std::vector<VertexHandle>& targets, const EdgeCost& cost,
                                        const EdgeFilter& allowed = {});

// Convenience for one source and one target.
std::vector<VertexHandle> shortest_path(const TriMesh& mesh, VertexHandle from, VertexHandle to, const EdgeCost& cost,
                                        const EdgeFilter& allowed = {});

// Total cost of a vertex path (consecutive vertices must be joined by edges).
double path_cost(const TriMesh& mesh, const std::vector<VertexHandle>& path, const EdgeCost& cost);

}  // namespace mm
