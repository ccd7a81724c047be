// A compatible remesh of the meta-mesh (issue 16): the exact overlay of 4.2.5 has every crossing of
// a source and a target edge as a vertex (cow-triceratops: 31795 vertices for inputs of 2904 and
// 2832, a fifth of its triangles with an angle under 5 degrees). This turns it into a mesh of about
// the inputs' resolution with one connectivity and two embeddings, judging every operation in both:
//   - half-edge collapses, shortest edges first (edge lengths measured against a target length from
//     the vertex budget, in whichever embedding is longer; the target grows where the two ends need
//     different densities, so that the budget is met), until the budget is reached; refused where a
//     triangle of the new fan would turn by more than 45 degrees from the overlay triangle it
//     started as or get a smaller angle than the fan had (when under 1 degree), where a new edge
//     would be longer than 4/3 of the target, or where an overlay vertex removed so far (a sample of
//     both inputs) would lie farther than the tolerance from the new triangles at either end;
//   - then four rounds of: splits of edges longer than 4/3 of the target at their midpoint in the
//     patch map's domain (while under 1.25 times the budget), collapses of edges under 0.8 of it,
//     collapses of the shortest edge of every triangle with an angle under 10 degrees at either end
//     (new edges up to twice the target), flips that raise the smallest angle at both ends, and
//     tangential relaxation: each vertex inside a patch moves in the patch's domain (the disk of
//     4.2.5 that both maps share) down the gradient of its triangles' shape energy at both ends.
// So every vertex is a point of the bijective map (an overlay vertex, or a point of a patch's domain
// evaluated through both maps): it lies on the source surface at t = 0 and on the target at t = 1.
// Moving and splitting need the patch domains (MetaMesh::charts, kept by the builder when the
// project asks for the remesh); without them only collapses and flips run. Patch corners (the
// feature vertices among them), the vertices of null components and those the caller keeps
// (RemeshOptions::keep: compute_morph keeps the vertices with a vertex keyframe) are never removed
// or moved; a vertex on a patch side or a component boundary (MetaMesh::on_feature, which includes
// the user's feature lines) is only collapsed along it, into one of its two neighbours there, and
// never moves; edges are flipped only inside a patch. So boundaries and features stay chains of edges, feature
// vertices stay vertices and null components keep their attachment.
// Large overlays are remeshed on two threads (issue 19): two regions of whole charts with about
// the same number of faces, each remeshed as above with its share of the budget while keeping its
// boundary with the other (both grow their target lengths together, so the densities agree), then
// glued; the seam and three rings around it go through the rounds once more on one thread. On the
// 93k + 91k cow-triceratops pair this takes the remesh from 6.7 to 4.4 s with the same shape figures.
// Not done (issue 16): side vertices do not slide along their side, and where the map itself is
// anisotropic (a region stretched one way at one end against the other) no triangle can be well
// shaped at both ends: the share of small angles there is the map's (issue 15), not the remesh's.
#pragma once

#include <functional>
#include <vector>

#include "core/param/meta_mesh.h"

namespace mm {

struct RemeshOptions {
  int vertices = 0;          // the budget (> 0)
  double tolerance = 0.002;  // fraction of each end's bounding-box diagonal
  // Overlay vertices kept where they are, with their attributes (those that carry a vertex keyframe).
  std::vector<int> keep;
  // Overlays of at least this many faces (with two charts or more) are remeshed as two regions on
  // two threads, then the seam between them (remesh.cpp, remesh_meta_mesh).
  int parallel_faces = 40000;
  // Called now and then on the calling thread with the share done, in [0, 1] (may be empty). An
  // exception it throws stops the remesh (both threads) and leaves remesh_meta_mesh: a cancel.
  std::function<void(double)> progress;
};

struct RemeshResult {
  MetaMesh meta;
  int collapses = 0, flips = 0, splits = 0, relaxed = 0;  // relaxed: vertex moves
  int regions = 1;  // 2 where two regions were remeshed on two threads, then their seam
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
