// The correspondence set and the constraint tree (thesis 4.1.3, 4.1.4).
//
// A constraint <X, Y> (X a group of source components, Y a group of target components) says that
// every component of X may only be paired with components of Y and vice versa. Its deduced
// connection correspondence <E, F> holds every connection with an end in X (E) and in Y (F).
//
// The tree has one level per active constraint, in the order they were specified: level 0 is the
// root <G_s, G_t>; each node at level i-1 has a left child holding what lies inside the i-th
// constraint (X_i and E_i on the source side, Y_i and F_i on the target side) and a right child
// holding the rest. Empty children are not stored. The leaves form the correspondence set C; their
// contents are the only stored contents (a parent's content is the union of its children's). Thus:
//   - components x, y (of either mesh) share a leaf iff they agree on membership in every active
//     constraint, and a connection's membership in a constraint is "one of its ends is in the group";
//   - (x, y) is permissible (in R_V) iff x and y share a leaf, (e, f) is in R_E iff they share a leaf.
//
// Identities: components and connections are named by the ids of the graphs (graph.h); constraints
// by a ConstraintId that stays fixed for the lifetime of the tree (1, 2, ... in order of
// specification); leaves by a LeafId, which is valid only until the next change of the tree
// (in practice a leaf keeps its id until it is split or merged with another).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/global/graph.h"

namespace mm::global {

// A constraint <X, Y> (4.1.2). Both groups are non-empty; ids ascending and unique once applied.
struct Constraint {
  std::vector<ComponentId> source;  // X, ids of G_s
  std::vector<ComponentId> target;  // Y, ids of G_t
  bool operator==(const Constraint&) const = default;
};

using ConstraintId = int;
using LeafId = int;

enum class ConstraintState : std::uint8_t {
  kActive,   // a level of the tree
  kUndone,   // removed by undo (Algorithm 4.1); redo puts it back
  kRemoved,  // removed for good by a merge that it contradicted (Algorithm 4.2)
};

struct ConstraintRecord {
  ConstraintId id = 0;
  // The groups as they are now: a split replaces the split component by both parts, a merge
  // replaces the merged components by the merged one.
  Constraint constraint;
  ConstraintState state = ConstraintState::kActive;
  std::string removal_reason;  // set when state is kRemoved
};

// A constraint that a merge removed, and why (Algorithm 4.2).
struct RemovedConstraint {
  ConstraintId id = 0;
  Constraint constraint;  // as it was before the merge
  // The names of the groups' components (source, target) before the merge, which may retire ids.
  std::array<std::vector<std::string>, 2> names;
  bool was_active = true;  // false: it had been undone, and can no longer be redone
  std::string reason;      // human-readable; names the two merged components
};

struct MergeReport {
  ComponentId merged = 0;
  // Active constraints in the order Algorithm 4.2 removed them, then undone ones in history order.
  std::vector<RemovedConstraint> removed;
  std::vector<ConnectionId> removed_connections;  // the connections that joined the two components
};

// Contents of one leaf <P_i, Q_i>: components and connections of each side, in graph slot order.
struct LeafContents {
  std::array<std::vector<ComponentId>, 2> components;  // indexed by side_index(Side)
  std::array<std::vector<ConnectionId>, 2> connections;
};

class ConstraintTree {
 public:
  // An empty correspondence problem (two empty graphs).
  ConstraintTree();
  // C = {<G_s, G_t>}: one leaf holding everything.
  ConstraintTree(ConnectivityGraph source, ConnectivityGraph target);

  const ConnectivityGraph& graph(Side side) const { return graphs_[side_index(side)]; }
  // Sets a component's tie-breaking position (graph.h). Does not change the tree.
  void set_position(Side side, ComponentId id, std::optional<Eigen::Vector3d> position);

  // ---- Constraints (4.1.3.2, 4.1.4) ----
  // Applies <X, Y> as the newest constraint: every leaf is partitioned into its part inside the
  // constraint and the rest, one new tree level. Throws mm::Error for an empty group, an unknown
  // component or one listed twice; the tree is unchanged then. Never refuses a valid constraint:
  // the validity check of 4.1.5 (candidates.h, check_constraint) is advice the caller may override.
  ConstraintId constrain(const Constraint& constraint);
  // Flexible undo of any active constraint by subtree merging at its level (Algorithm 4.1). The
  // result equals the tree built from the other active constraints in their order.
  void undo(ConstraintId id);
  // Re-applies an undone constraint at its place in the specification order (the inverse of
  // Algorithm 4.1: every subtree at its level is split in two).
  void redo(ConstraintId id);

  // Every constraint ever specified, in specification order, with its current state.
  const std::vector<ConstraintRecord>& history() const { return history_; }
  const ConstraintRecord& record(ConstraintId id) const;  // throws mm::Error if unknown
  // Active constraints in level order (level 1 first); this is also specification order.
  std::vector<ConstraintId> active_constraints() const;
  int depth() const { return depth_; }  // number of active constraints, m

  // The deduced connection correspondence <E, F> of a constraint (4.1.3.2), in slot order.
  std::pair<std::vector<ConnectionId>, std::vector<ConnectionId>> deduced_connections(
      const Constraint& constraint) const;

  // ---- Queries (4.1.3.1) ----
  // (x, y) in R_V, x of G_s and y of G_t. Pairs with the null component are always permissible.
  bool permissible(ComponentId x, ComponentId y) const;
  // (e, f) in R_E, e of G_s and f of G_t.
  bool permissible_connections(const ConnectionId& e, const ConnectionId& f) const;
  LeafId leaf_of(Side side, ComponentId id) const;  // throws mm::Error if unknown
  LeafId leaf_of_connection(Side side, const ConnectionId& id) const;
  // The leaves, depth first, inside child before outside child.
  std::vector<LeafId> leaves() const;
  LeafContents leaf_contents(LeafId leaf) const;

  // ---- Decomposition maintenance (4.1.4.2) ----
  // Splits component c of `side` into two parts joined by a new connection (graph.h, SplitPart).
  // The parts replace c in its leaf and in every constraint that held c; the tree's structure is
  // unchanged. Throws mm::Error (tree unchanged) if the split is invalid.
  void split(Side side, ComponentId c, const std::array<ConnectivityGraph::SplitPart, 2>& parts,
             const ConnectionId& new_connection);
  // Merges the adjacent components c1 and c2 of `side` (Algorithm 4.2): every active constraint
  // separating them is removed by flexible undo, nearest common ancestor first; undone constraints
  // separating them are removed from the history too. The merged component replaces both in their
  // leaf and in the remaining constraints. Throws mm::Error (tree unchanged) if invalid.
  MergeReport merge(Side side, ComponentId c1, ComponentId c2, ComponentId merged_id, const std::string& merged_name,
                    std::optional<Eigen::Vector3d> position = {});
  // The active constraints that separate a and b (hold exactly one of them): what merge(a, b) would
  // remove. Level order.
  std::vector<ConstraintId> separating_constraints(Side side, ComponentId a, ComponentId b) const;

  // ---- Tree structure, for tests and the constraint-tree view ----
  // Nodes are numbered independently of leaves; a leaf node carries a LeafId.
  int root() const { return root_; }
  // Children of a node: [0] inside the constraint of the next level, [1] outside; -1 if empty.
  std::array<int, 2> children(int node) const { return nodes_[node].child; }
  int parent(int node) const { return nodes_[node].parent; }
  bool is_leaf(int node) const { return nodes_[node].leaf >= 0; }
  LeafId node_leaf(int node) const { return nodes_[node].leaf; }  // -1 for an internal node
  int leaf_node(LeafId leaf) const { return leaves_[leaf].node; }
  // Checks every structural invariant with MM_ASSERT (tests call it after each operation):
  // all leaves at depth m, parent links, no empty node, the element-to-leaf index, and that each
  // element lies inside a level's constraint iff it (a component) or one of its ends (a
  // connection) is in the constraint's group.
  void check_invariants() const;

  // ---- Slot-level access for candidates.cpp and correspondence.cpp ----
  LeafId component_leaf(Side side, int slot) const { return leaf_of_[list(side, false)][slot]; }
  LeafId connection_leaf(Side side, int slot) const { return leaf_of_[list(side, true)][slot]; }
  // Component / connection slots of a leaf, in no particular order.
  const std::vector<int>& leaf_component_slots(LeafId leaf, Side side) const {
    return leaves_[leaf].items[list(side, false)];
  }
  const std::vector<int>& leaf_connection_slots(LeafId leaf, Side side) const {
    return leaves_[leaf].items[list(side, true)];
  }

 private:
  // The four element lists of a leaf: source components, target components, source connections,
  // target connections.
  static constexpr int list(Side side, bool connection) { return (connection ? 2 : 0) + side_index(side); }
  using Membership = std::array<std::vector<char>, 4>;  // per list, per slot: inside the constraint?

  struct Node {
    int parent = -1;
    std::array<int, 2> child{-1, -1};
    LeafId leaf = -1;  // the contents of a leaf node; -1 for an internal node
  };
  // Leaf contents live apart from the nodes, so that moving a leaf to another node (when a level
  // is inserted or removed above it) keeps its LeafId and needs no relabelling of its elements.
  struct Leaf {
    int node = -1;  // -1 for a free record
    std::array<std::vector<int>, 4> items;
  };

  int new_node();
  void free_node(int node);
  LeafId new_leaf(int node);
  void free_leaf(LeafId leaf);
  std::size_t leaf_size(LeafId leaf) const;
  bool node_empty(int node) const;
  // Moves everything below/in `from` (children or leaf) into `to`, which must be empty.
  void move_contents(int from, int to);
  std::vector<int> nodes_at_depth(int depth) const;
  int level_of(ConstraintId id) const;                        // 1-based level of an active constraint
  Constraint normalised(const Constraint& constraint) const;  // validates; throws mm::Error
  Membership membership(const Constraint& constraint) const;
  std::pair<int, int> restrict_subtree(int node, const Membership& inside);
  int superimpose(int a, int b);
  void insert_level(int level, const Constraint& constraint);
  void remove_level(int level);
  int find_record(ConstraintId id) const;
  std::string describe(const Constraint& constraint) const;
  std::array<std::vector<std::string>, 2> names_of(const Constraint& constraint) const;
  void grow_index();

  std::array<ConnectivityGraph, 2> graphs_;
  std::vector<Node> nodes_;
  std::vector<int> free_nodes_;
  std::vector<Leaf> leaves_;
  std::vector<int> free_leaves_;
  int root_ = -1;
  int depth_ = 0;
  std::array<std::vector<int>, 4> leaf_of_;  // per list, per slot: LeafId, -1 for dead slots
  std::vector<ConstraintRecord> history_;
  ConstraintId next_constraint_id_ = 1;
};

}  // namespace mm::global
