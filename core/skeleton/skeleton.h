// Skeletons of one mesh (thesis 5.2): one bone per component, adjacent where the components are
// connected, with an automatic initial bone for every component the user has not drawn, and the
// traversal order of the moving local frame.
#pragma once

#include <functional>
#include <span>
#include <string>
#include <vector>

#include "core/decomposition/decomposition.h"
#include "core/skeleton/bone.h"
#include "core/skeleton/spec.h"

namespace mm {

// The automatic bone rule (docs/interpolation.md). `tip_segments` is the number of bone segments of
// a limb-like region (one or two boundaries), `axis_segments` that of a body-like one.
struct AutoBoneOptions {
  int tip_segments = 3;
  int axis_segments = 2;
};

// The automatic initial bone of a region: one component, or the union of the components of a
// merged null node (thesis 4.1.6 Heuristic 2). With B boundaries (loops of edges shared with other
// components; holes of the mesh do not count):
//   B = 1 (a limb, a head, a tail): from the boundary's centroid to the tip. With D_a the shortest-
//     path distance over the region's edges from the boundary and D_b that from the vertices farthest
//     from it (all within 2 % of the greatest D_a: the corners of a box's end cap), the inner
//     skeletal vertices are the centroids of the level curves of
//     u = D_a / (D_a + D_b) at u = i/n (i = 1..n-1; level curves of u stay near cross sections where
//     the limb bends), and the tip is where the line through the last two continues out of the
//     surface (the centre of an end cap);
//   B = 2 (a segment between two parts): from the centroid of the boundary holding the smaller
//     vertex index to the centroid of the other, through the level-curve centroids of
//     u = D_a / (D_a + D_b), D_a and D_b the distances from the two boundaries;
//   B = 0 or B >= 3 (a body): a straight bone along the principal axis of largest spread through
//     the area-weighted centroid, spanning the vertices' extent along that axis.
// For B = 1 and 2, inner skeletal vertices that all lie within 12 % of the bone's length from its
// chord are put on the chord (coarse meshes make level-curve centroids zigzag).
// The direction is provisional: compute_skeleton and the meta-skeleton orient automatic bones by
// the traversal. Throws mm::Error for an empty region.
Bone automatic_bone(const Decomposition& decomposition, std::span<const ComponentId> region,
                    const AutoBoneOptions& options = {});

// The order in which the moving local frame visits bones (thesis 5.2, "Bone Parameterization"):
// from the anchor, breadth- or depth-first along bone adjacency, neighbours in index order. Bones
// not reachable from the anchor start new trees in index order and take the anchor as reference.
struct Traversal {
  int anchor = -1;
  std::vector<int> order;      // every bone once, anchor first
  std::vector<int> reference;  // per bone: the bone its parameters are measured from; -1 for the anchor
  std::vector<char> adjacent;  // per bone: 1 if the reference is an adjacent bone (0 for the anchor and new trees)
};
Traversal traverse(const std::vector<std::vector<int>>& adjacency, int anchor, TraversalOrder order);

// Distance from a point to a bone (to its nearest skeletal point).
double distance_to_bone(const Bone& bone, const Eigen::Vector3d& p);

// Orients automatic bones by the traversal (thesis 5.2: "During the traversal ... directions of the
// bones are determined"). orient_limbs: every automatic bone other than the anchor starts at its end
// nearer to its reference bone (the nearest ancestor not flagged `is_null` when the reference is;
// bones flagged `is_null` are left alone). orient_anchor: an automatic anchor starts at its end
// nearer to the first skeletal vertex of `anchor_child`, which when -1 is chosen as the bone referring
// to the anchor whose first skeletal vertex is most unequally far from the anchor's two ends; returns
// the child used (-1 if none). User bones (`automatic` 0) keep their direction.
void orient_limbs(std::vector<Bone>& bones, const std::vector<char>& automatic, const std::vector<char>& is_null,
                  const Traversal& traversal);
int orient_anchor(std::vector<Bone>& bones, const std::vector<char>& automatic, const Traversal& traversal,
                  int anchor_child = -1);

// The skeleton of one mesh.
struct Skeleton {
  std::vector<ComponentId> components;  // decomposition order
  std::vector<Bone> bones;              // per component, oriented
  std::vector<char> automatic;          // per component: 1 unless the user drew the bone
  std::vector<std::vector<int>> adjacency;  // indices into components, ascending
  Traversal traversal;
  std::vector<std::string> warnings;  // e.g. user bones naming components that no longer exist
};

// The skeleton of `side`'s decomposition: user bones from `spec`, automatic ones elsewhere, anchor the
// component with most neighbours (then the larger area, then the smaller id).
Skeleton compute_skeleton(const Decomposition& decomposition, Side side, const SkeletonSpec& spec,
                          const AutoBoneOptions& options = {});

// Shortest-path distances over mesh edges from `sources` (distance 0), with edge lengths measured
// between `positions` (by vertex index; the mesh's points when empty), crossing only edges for which
// `allowed` is true (all when empty). Unreached vertices get +infinity.
std::vector<double> distance_field(const TriMesh& mesh, std::span<const Eigen::Vector3d> positions,
                                   std::span<const int> sources, const std::function<bool(EdgeHandle)>& allowed = {});

}  // namespace mm
