// The meta-skeleton K_st (thesis 5.3.1): one meta-bone per correspondence node of G_st, adjacent
// where G_st has a correspondence edge. A meta-bone holds the source bone (frame 0) and the target
// bone (frame 1) of its node with their segments aligned by relative length, so that both have the
// same number of skeletal vertices. Where the node's component is null on one side, that side's bone
// is a null-bone: zero length, all its skeletal vertices at the place where the missing component
// attaches on that mesh.
//
// It needs only the global correspondence (G_st) and the decompositions, so the skeleton morph is
// available before any vertex correspondence exists (the early preview of 5.3.2).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/decomposition/decomposition.h"
#include "core/global/correspondence.h"
#include "core/skeleton/skeleton.h"

namespace mm {

struct MetaBone {
  int node = -1;  // index into CommonGraph::nodes, which is also MetaMesh::face_component's value
  BoneRef ref;    // the node's component names
  // Indexed by side_index: the bone at frame 0 (source) and at frame 1 (target), with equally many
  // skeletal vertices. A bone of a null side has zero length.
  std::array<Bone, 2> bones;
  std::array<bool, 2> null{};       // the side is the null component
  std::array<bool, 2> automatic{};  // the side's bone is the automatic one (not drawn by the user)
  // Relative lengths of the skeletal vertices shared by both bones after alignment (5.3.1).
  std::vector<double> ratios;
  size_t segments() const { return bones[0].segments(); }
};

struct MetaSkeleton {
  std::vector<MetaBone> bones;              // one per G_st node, in node order
  std::vector<std::vector<int>> adjacency;  // by correspondence edges, ascending, no self-loops
  Traversal traversal;                      // anchor first
  std::vector<std::string> warnings;        // user input that could not be honoured, and why
  // The meta-bone of a node, by names; nullopt if G_st has no such node.
  std::optional<int> find(const BoneRef& ref) const;
};

// The names of a node's components.
BoneRef bone_ref(const Decomposition& source, const Decomposition& target, const global::ComponentPair& node);

// Builds K_st from G_st (docs/interpolation.md spells out each rule):
//   - each side's bone: the user's bone of the component where the node has one component and the
//     user drew one, else the automatic bone of the node's component(s);
//   - anchor: `spec.anchor` if G_st has that node (a warning otherwise), else the non-null node with
//     the most adjacent nodes, then the largest total area, then the smallest index;
//   - automatic bones oriented by the traversal (orient_limbs, orient_anchor; the anchor's child is
//     chosen on the source side and reused on the target side, so both anchors point alike);
//   - a null-bone on side s sits at the average, over the node's correspondence edges to non-null
//     nodes m, of where its connection to m on the other side maps to on side s: the connection
//     centroid expressed by m's bone on the other side (relative length, offset from the nearest
//     skeletal point) and placed by m's bone on side s (offset turned by the minimum rotation between
//     the two bones' directions there, scaled by the square root of the area ratio of m's sides);
//   - segments aligned by relative length (5.3.1): each bone gets a skeletal vertex at every
//     relative length where the other has one (within 1e-9); a null-bone gets as many skeletal vertices
//     as its partner.
MetaSkeleton build_meta_skeleton(const Decomposition& source, const Decomposition& target, const global::CommonGraph& graph,
                                 const SkeletonSpec& spec, const AutoBoneOptions& options = {});

}  // namespace mm
