// Local-level correspondence (thesis 4.2.1-4.2.3): per component pair of G_st, the feature pairs the
// user specified, the ones the framework deduces (implied) and the ones it assumes.
//
// The stage is a pure function of the document (its decompositions and its user feature pairs) and
// of the global stage (G_st). Implied and assumed pairs are recomputed from scratch on every call,
// so they disappear and come back whenever the user's pairs change, and they never replace a user
// pair (DESIGN.md: "user specifications, then deductions, then assumptions").
//
// Rules, in the order they run (docs/local.md gives the details and the choices made):
//  1. Regions. Each non-null node of G_st is a component pair; its region on each side is its
//     component(s). A null node (components without counterpart) whose boundaries are not all
//     given a counterpart is merged back into the adjacent pair it shares the longest boundary with
//     (4.2.6, last case); its faces then belong to that pair's region.
//  2. Implied loop pairs (4.2.2): (a) every connection pair of G_st pairs the boundary loops of its
//     two connections in both adjacent component pairs (Fig 4.13); (c) a boundary towards a null
//     component is paired with the boundary between the counterparts (Fig 4.14); user pairs lying
//     on boundaries are carried over to the component pair across those boundaries (b).
//  3. Assumed pairs (4.2.3): tips (Fig 4.16), re-assigned parallel connections (Fig 4.17), a
//     principal-axes set for pairs without any feature, and loop alignment (one vertex pair: the
//     opposite vertices; none: the nearest-feature construction of Fig 4.15), component pairs with
//     more adjacent components first.
// Every boundary loop is aligned once per loop pair and the same vertex pairs are listed in every
// component pair the loop belongs to, so that the patch layouts of neighbouring pairs glue.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/local/features.h"
#include "core/project/document.h"
#include "core/project/pipeline.h"

namespace mm::local {

// One side's feature of a pair, on the parent mesh (MeshModel::loaded.mesh) of that side.
struct Feature {
  FeatureType type = FeatureType::kVertex;
  // vertex: one vertex; line: the whole path, ends first and last; loop: the closed path without
  // repeating the first vertex. A boundary loop is oriented with the pair's region on its left.
  std::vector<VertexHandle> path;
  // The vertices the user picked (user features only; lines and loops are recomputed from them).
  std::vector<VertexHandle> picks;
  bool boundary = false;  // a loop that is a boundary loop of the region
};

enum class Origin : std::uint8_t { kUser, kImplied, kAssumed };
const char* origin_name(Origin origin);  // "user", "implied", "assumed"

// Which rule produced a pair.
enum class Rule : std::uint8_t {
  kUser,                 // the user's pair, as given
  kConnectionPair,       // 4.2.2 (a): a connection pair of G_st (Fig 4.13)
  kCarriedAcross,        // 4.2.2 (b): a user pair on boundaries, carried to the pair across them
  kNullComponent,        // 4.2.2 (c): the boundary towards a null component (Fig 4.14)
  kMergedBoundary,       // the boundary between two pairs after a null component merged back
  kLoopOpposite,         // 4.2.3: the vertices opposite a loop's one vertex pair
  kLoopNearestFeature,   // 4.2.3: the shortest path to the nearest feature (Fig 4.15)
  kSharedLoop,           // keeps a boundary shared with another loop pair consistent (T-U, Fig 4.23)
  kTip,                  // 4.2.3: the tips of two one-feature components (Fig 4.16)
  kParallelConnections,  // 4.2.3: connections between the same two components re-assigned (Fig 4.17)
  kPrincipalAxes,        // a pair without any feature: extremes along matched principal axes
};
const char* rule_name(Rule rule);  // stable keys for the CLI: "user", "connection-pair", ...

struct FeaturePair {
  Feature source, target;
  Origin origin = Origin::kUser;
  Rule rule = Rule::kUser;
  std::string reason;   // for the user: which connection pair, which rule, which user pair
  int user_index = -1;  // index into Project::features for user pairs and pairs derived from one
  // For loop pairs and the vertex pairs on them: index into LocalStage::loop_pairs.
  int loop_pair = -1;
  // A mixed pair (Fig 4.22): a boundary towards a component without counterpart paired with a line
  // or a vertex of the other mesh (docs/local.md: what it means for patch partitioning).
  bool mixed() const { return source.type != target.type; }
};

// An unpaired boundary: the editor prompts the user to pair it or leave it (4.2.2, last paragraph).
struct PotentialFeature {
  Side side = Side::kSource;
  std::vector<VertexHandle> loop;   // region on its left
  std::vector<ComponentId> across;  // the components on the other side
  // What happens if it stays unpaired, e.g. "`teat-back-left` has no counterpart and is merged
  // back into `body`".
  std::string note;
  bool blocks_layout = false;  // true: still a boundary of the region, patch partitioning refuses
};

// The local features of one non-null component pair.
struct PairFeatures {
  int node = -1;     // index into CommonGraph::nodes
  std::string name;  // "body ↔ body"
  // The components of each side: the node's, then the null components merged back into it.
  std::vector<ComponentId> source_components, target_components;
  std::vector<ComponentId> merged_source, merged_target;  // the merged-back ones (subsets)
  std::vector<FeaturePair> pairs;                         // user pairs first (by user index), then implied, assumed
  std::vector<PotentialFeature> potential;
  int adjacent_components = 0;  // neighbours of both sides: the processing order of Fig 4.15

  int count(Origin origin) const;
  const std::vector<ComponentId>& components(Side side) const {
    return side == Side::kSource ? source_components : target_components;
  }
};

// A null node of G_st: its boundaries and their counterparts (4.2.2 (c), 4.2.6).
struct NullFeatures {
  int node = -1;
  Side side = Side::kSource;  // the side that has the components
  std::vector<ComponentId> components;
  struct Boundary {
    std::vector<VertexHandle> loop;  // on `side`, the null component on its right
    ComponentId adjacent = -1;       // the component across (in a non-null pair)
    int pair = -1;                   // index into LocalStage::pairs of the adjacent pair
    // The counterpart on the other mesh, in that pair; none if unpaired.
    std::optional<Feature> counterpart;
    std::string reason;
  };
  std::vector<Boundary> boundaries;
  int merged_into = -1;  // index into LocalStage::pairs when merged back (some boundary unpaired)
};

// A boundary loop pair, shared by every component pair that has both loops (a connection pair of
// G_st is in two): its feature vertices are computed once.
struct LoopPair {
  std::vector<VertexHandle> source, target;  // loop paths in a fixed orientation (see .cpp)
  std::vector<int> pairs;                    // indices into LocalStage::pairs containing it
  Origin origin = Origin::kImplied;
  Rule rule = Rule::kConnectionPair;
  std::string reason;
  int user_index = -1;
  // Vertex pairs on the loops (source vertex, target vertex) with their provenance.
  struct VertexPair {
    VertexHandle source, target;
    Origin origin = Origin::kAssumed;
    Rule rule = Rule::kLoopOpposite;
    std::string reason;
    int user_index = -1;
  };
  std::vector<VertexPair> vertices;
};

// A user pair that currently has no effect, and why (e.g. the boundary it pairs vanished because its
// null component was merged back).
struct InactiveUserPair {
  int user_index = -1;
  std::string reason;
};

struct LocalStage {
  std::vector<PairFeatures> pairs;  // one per non-null node of G_st, in node order
  std::vector<NullFeatures> nulls;  // one per null node, in node order
  std::vector<LoopPair> loop_pairs;
  std::vector<InactiveUserPair> inactive;
  // Index into `pairs` of a node, or -1 for a null node.
  int pair_of_node(int node) const;
  int count(Origin origin) const;
};

// Computes the local stage for the document's feature pairs (or, for validation, for `features`
// instead). Never fails because of a user pair: a pair that cannot be used (a vertex that does not
// exist or lies in a component without counterpart, a feature spread over non-corresponding
// components, a line or loop that cannot be built, a boundary paired with a non-boundary, a vertex
// paired twice, ...) is left out and listed in LocalStage::inactive with the reason, the message
// naming it as "feature pair N" (1-based, as the editor lists them). A document whose pairs were
// all added through AddFeaturePairCommand has none unless a later decomposition edit broke one.
LocalStage compute_local(const Document& doc, const GlobalStage& global);
LocalStage compute_local(const Document& doc, const GlobalStage& global, const std::vector<FeaturePairSpec>& features);

// Throws mm::Error with the reason (prefixed "feature pair N: ...") when `pair`, added after the
// document's pairs, could not be used. For AddFeaturePairCommand.
void check_feature_pair(const Document& doc, const FeaturePairSpec& pair);

// "head ↔ head", "teat-back-left ↔ (none)".
std::string node_name(const Document& doc, const global::ComponentPair& node);

}  // namespace mm::local
