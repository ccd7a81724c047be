// Complete correspondence and the common connectivity graph G_st (thesis 4.1.6).
//
// Algorithm 4.3 refines a copy of the correspondence set (the constraint tree's leaves) with assumed
// component pairs found by Heuristics 1-5 until every leaf holds at most one component of each
// mesh; the user's tree is never changed, and assumed pairs never become user constraints. The
// connection correspondence is then derived from the component pairs (connections joining two
// pairs are paired), and Algorithm 4.4 builds G_st.
//
// Guarantees of the result (tested in tests/global):
//   - every component and every connection of both meshes appears exactly once;
//   - every component pair and every connection pair is permissible (respects every constraint);
//   - no two adjacent components of one mesh are both null: adjacent null components form one null
//     node listing all of them (Heuristic 2);
//   - a non-null correspondence edge joins exactly the nodes of its connections' end components;
//   - deterministic: ties are broken by positions when the caller supplied them, then by names
//     (docs/global.md states the full rule).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/global/constraint_tree.h"

namespace mm::global {

// Table 4.1: the neighbouring leaves of a component (the other leaves holding a component adjacent
// to it) and its neighbouring components (adjacent components in its own leaf).
struct ComponentNeighbourhood {
  std::vector<LeafId> neighbouring_leaves;           // ascending LeafId
  std::vector<ComponentId> neighbouring_components;  // graph slot order
};
ComponentNeighbourhood neighbourhood(const ConstraintTree& tree, Side side, ComponentId id);

// What produced a correspondence node (for the editor to tell deduced from assumed pairs).
enum class PairRule : std::uint8_t {
  kHeuristic1,  // the only component left in its leaf: paired with the null component
  kHeuristic2,  // adjacent null components merged into one null node
  kHeuristic3,  // same neighbouring leaves and same number of neighbouring components
  kHeuristic4,  // same neighbouring leaves, closest number of neighbouring components
  kHeuristic5,  // a common neighbouring leaf, the other neighbouring leaves hold one component each
  kFallback,    // Step 5: no heuristic applied; nulled to make progress
  kLastInLeaf,  // Step 8: the one source and one target component left in a leaf
  kRefused,     // ours: a pair the local stage refused, nulled for the morph (with_pairs_nulled)
};
const char* rule_name(PairRule rule);

// A correspondence node of G_st: (c_s, c_t), (c_s, null) or (null, c_t). A null node lists several
// components of its mesh when Heuristic 2 merged adjacent null components.
struct ComponentPair {
  std::vector<ComponentId> source;  // empty: the null component
  std::vector<ComponentId> target;
  PairRule rule = PairRule::kLastInLeaf;
  bool null() const { return source.empty() || target.empty(); }
};

// A correspondence edge's connections: (e_s, e_t), (e_s, null) or (null, e_t).
struct ConnectionPair {
  std::optional<ConnectionId> source;
  std::optional<ConnectionId> target;
};

// G_st = G(V_st, E_st) (4.1.2).
struct CommonGraph {
  struct Edge {
    ConnectionPair connections;
    // The correspondence nodes the edge joins, in the order of its (source, else target)
    // connection's ends; both equal when the connection lies inside a merged null node.
    std::array<int, 2> nodes{-1, -1};
  };
  // Pairs first ordered by their smallest source component slot, then target-only null nodes by
  // their smallest target slot.
  std::vector<ComponentPair> nodes;
  // Source connections in slot order (paired or null), then the target's null connections.
  std::vector<Edge> edges;
};

// Algorithm 4.3 (Compute_Complete_Component_Correspondence), followed by Heuristic 2's merging of
// adjacent null components. Nodes ordered as in CommonGraph.
std::vector<ComponentPair> compute_complete_component_correspondence(const ConstraintTree& tree);

// The complete connection correspondence for given component pairs: the connections joining two
// non-null pairs (x1, y1), (x2, y2) are paired with those joining their partners, nearest first by
// connection positions when all of them have one, else in slot order; every other connection is
// paired with the null connection. Order as CommonGraph::edges.
std::vector<ConnectionPair> compute_connection_correspondence(const ConstraintTree& tree,
                                                              const std::vector<ComponentPair>& components);

// Algorithm 4.4 (Calculate_Common_Connectivity_Graph): one node per component pair, one edge per
// connection pair, each edge incident to the nodes holding its connections' ends.
CommonGraph calculate_common_connectivity_graph(const ConstraintTree& tree,
                                                const std::vector<ComponentPair>& components,
                                                const std::vector<ConnectionPair>& connections);

// All of 4.1.6 at once.
CommonGraph complete_correspondence(const ConstraintTree& tree);

// Ours (issue 21): G_st with the non-null nodes `nodes` (indices into common.nodes) split into null
// components, for a morph whose local stage refused those pairs: adjacent null components are merged
// as Heuristic 2 does, the connection correspondence and the edges are derived again, nodes ordered
// as in CommonGraph. Null nodes holding a refused component get PairRule::kRefused.
CommonGraph with_pairs_nulled(const ConstraintTree& tree, const CommonGraph& common, const std::vector<int>& nodes);

namespace detail {
// Algorithm 4.3 with Heuristics 3-5 evaluated by trying every pair of every leaf at every step,
// without the indices and the per-leaf cache compute_complete_component_correspondence uses: the
// same result, slower. For tests.
std::vector<ComponentPair> compute_complete_component_correspondence_by_brute_force(const ConstraintTree& tree);
}  // namespace detail

}  // namespace mm::global
