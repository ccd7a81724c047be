// A compatible remesh of the meta-mesh (issue 16): the exact overlay of 4.2.5 has every crossing of
// a source and a target edge as a vertex (cow-triceratops: 31787 vertices for inputs of 2904 and
// 2832, a fifth of its triangles with an angle under 5 degrees). This coarsens it into a mesh of
// about the inputs' resolution with one connectivity and two embeddings, judging every operation in
// both:
//   - half-edge collapses, shortest edges first (edge lengths measured against a target length from
//     the vertex budget, in whichever embedding is longer), until the budget is reached; refused
//     where a triangle of the new fan would turn by more than 45 degrees from the overlay triangle
//     it started as or get a smaller angle than the fan had (when under 1 degree), where a new edge
//     would be longer than 4/3 of the target, or where a vertex removed so far would lie farther
//     than the tolerance from the new triangles at either end;
//   - then edge flips that raise the smallest angle of the two triangles at both ends, under the
//     same tolerance and turning checks.
// Every vertex of the result is a vertex of the overlay, that is, a point of the bijective map: it
// lies on the source surface at t = 0 and on the target at t = 1. Patch corners (the feature
// vertices among them) and the vertices of null components are never removed; a vertex on a patch
// side or a component boundary (MetaMesh::on_feature, which includes the user's feature lines) is
// only collapsed along it, into one of its two neighbours there; edges between two such vertices
// are never flipped. So boundaries and features stay chains of edges, feature vertices stay
// vertices and null components keep their attachment.
// Not done (issue 16): splits where either surface needs more resolution, and tangential relaxation;
// without them some slivers along patch sides remain.
#pragma once

#include <vector>

#include "core/param/meta_mesh.h"

namespace mm {

struct RemeshOptions {
  int vertices = 0;          // the budget (> 0)
  double tolerance = 0.002;  // fraction of each end's bounding-box diagonal
};

struct RemeshResult {
  MetaMesh meta;
  int collapses = 0, flips = 0;
};

// `null_node`: per G_st node (MetaMesh::face_component), whether it is a null component.
RemeshResult remesh_meta_mesh(const MetaMesh& exact, const std::vector<char>& null_node, const RemeshOptions& options);

// Triangle shape at one end (0: source positions, 1: target), over the faces whose node is not null.
struct AngleStats {
  double under_20 = 0;        // share of triangles with an angle under 20 degrees
  double smallest = 0;        // the smallest angle, degrees
};
AngleStats angle_stats(const MetaMesh& meta, int end, const std::vector<char>& null_node);

}  // namespace mm
