// Candidate identification and the validity check (thesis 4.1.5).
//
// Within a leaf of the constraint tree the components of each mesh fall into groups of maximally
// connected components (connected by connections whose two ends both lie in the leaf). The
// neighbouring leaves of a group are the other leaves that hold a connection incident to a
// component of the group, or a component at the far end of such a connection lying in the group's
// own leaf. A source group and a target group are similar in connectivity iff they lie in the same
// leaf and have the same set of neighbouring leaves. The candidates of a selection are the
// components of every group of the other mesh that is similar to a group holding a selected
// component.
//
// All results refer to the tree as it is; LeafIds go stale when it changes.
#pragma once

#include <string>
#include <vector>

#include "core/global/constraint_tree.h"

namespace mm::global {

struct ComponentGroup {
  Side side = Side::kSource;
  LeafId leaf = -1;
  std::vector<ComponentId> components;      // graph slot order
  std::vector<LeafId> neighbouring_leaves;  // ascending LeafId
};

// The groups of maximally connected components of `side` in `leaf`, ordered by their first
// component's slot.
std::vector<ComponentGroup> connected_groups(const ConstraintTree& tree, LeafId leaf, Side side);
// Both sides' groups of a leaf, source groups first.
std::vector<ComponentGroup> connected_groups(const ConstraintTree& tree, LeafId leaf);

// True iff the groups lie in the same leaf, on different meshes, with equal neighbouring leaves.
bool similar_in_connectivity(const ComponentGroup& a, const ComponentGroup& b);

// The candidate counterparts, on the other mesh, of the components `selection` of mesh `side`
// (graph slot order, no duplicates). Throws mm::Error for an empty selection, an unknown component
// or one listed twice.
std::vector<ComponentId> candidates(const ConstraintTree& tree, Side side, const std::vector<ComponentId>& selection);

// The validity check of 4.1.5 for a constraint about to be applied: it is similar in connectivity
// when every target component is a candidate of the source group and every source component is a
// candidate of the target group. Otherwise `warning` says which components are not, so the
// editor can ask the user, who may apply the constraint anyway.
struct ConstraintCheck {
  bool similar = true;
  std::vector<ComponentId> source_not_candidates;  // of X, not candidates of Y
  std::vector<ComponentId> target_not_candidates;  // of Y, not candidates of X
  std::string warning;                             // empty when similar
};
ConstraintCheck check_constraint(const ConstraintTree& tree, const Constraint& constraint);

}  // namespace mm::global
