// Compatible patch layouts for a component pair (thesis 4.2.4, Algorithms 4.5 and 4.6).
//
// A layout is an embedded graph on each side. Its nodes are the feature vertices (shared by both
// sides: node i on the source corresponds to node i on the target); its sides are vertex paths on
// the (refined) region mesh: the arcs of feature loops between their feature vertices, the segments
// of feature lines, and the inter-links the algorithm adds. Two layouts are compatible when they
// have the same sides between the same nodes, the same cyclic order of sides around every node, and
// hence the same faces; every face (patch) is a disk bounded by a simple loop of sides. The links
// are traced on the source first (a minimum spanning tree over the feature groups, a second tree
// over its root and leaves, then splitting links until every patch boundary is simple), and each
// is traced on the target between the corresponding nodes inside the corresponding sectors, the
// approach of Praun, Sweldens and Schroeder 2001 ("Consistent mesh parameterizations"): a link
// never passes through a vertex of another side, so links cannot cross, and it leaves and enters
// its nodes between the same neighbouring sides as on the source. Where no such path exists on the
// mesh's edges the region is refined (edges and faces split, never a boundary edge).
#pragma once

#include <string>
#include <vector>

#include "core/patches/region_mesh.h"
#include "core/project/project.h"

namespace mm {

// One local feature on one side, as a path of vertices of the parent mesh. A vertex feature has one
// vertex; a line its whole path; a loop its closed path without repeating the first vertex.
struct LayoutFeature {
  FeatureType type = FeatureType::kVertex;
  std::vector<VertexHandle> vertices;
};

struct LayoutFeaturePair {
  LayoutFeature source, target;
  std::string label;  // names the pair in messages ("user pair 2", "boundary with `head`")
};

// A user adjustment of the layout (thesis 4.2.4, last paragraph: "tools for users to adjust the patch
// layouts, such as to modify the position of a non-feature vertex along a patch boundary or to specify
// a link between two feature groups"): an inter-link between the two nodes whose source vertices are
// `from` and `to` (parent vertices of the source mesh), passing through `source_via` on the source and
// `target_via` on the target (parent vertices of each side's mesh, in order from `from` to `to`; empty:
// the cheapest path). Hinted links are traced first, in order, before the spanning trees, which take
// the feature groups they join as connected; each still leaves and enters its nodes on the target
// between the same sides as on the source, so the layouts stay compatible.
struct LayoutLinkHint {
  VertexHandle from, to;
  std::vector<VertexHandle> source_via, target_via;
  std::string label;  // names the hint in messages ("layout link 2")
  int tag = -1;       // the caller's identifier (the index into Project::layout_links)
  // true: a hint that cannot be honoured fails the layout (mm::Error with the reason), as the editor
  // needs when the user adds it; false: it is left out and listed in CompatibleLayouts::skipped_links
  // (a hint made stale by later feature changes never blocks the pipeline).
  bool required = false;
};

// A component pair: the faces of each side (one or more components) and its local feature pairs.
// Every boundary loop of each side must be one of the loop features. Vertex features lying on a
// loop or line are its feature vertices.
struct LayoutInput {
  const TriMesh* source_mesh = nullptr;
  std::vector<FaceHandle> source_faces;
  const TriMesh* target_mesh = nullptr;
  std::vector<FaceHandle> target_faces;
  std::vector<LayoutFeaturePair> pairs;
  std::string name;  // the component pair, for messages
  std::vector<LayoutLinkHint> links;  // user adjustments, in order (may be empty)
};

enum class SideKind { kLoopArc, kLineSegment, kInterLink };

struct LayoutSide {
  int from = -1, to = -1;            // nodes
  std::vector<VertexHandle> path;    // region-mesh vertices from node `from` to node `to`
  SideKind kind = SideKind::kInterLink;
  int feature = -1;                  // index into LayoutInput::pairs for arcs and segments
  int hint = -1;                     // index into LayoutInput::links for a hinted inter-link
};

// A dart is a side walked in one direction: 2 * side + (1 if from `to` to `from`).
inline int dart(int side, bool reversed) { return 2 * side + (reversed ? 1 : 0); }
inline int dart_side(int d) { return d / 2; }
inline bool dart_reversed(int d) { return d % 2 == 1; }

struct Patch {
  std::vector<int> darts;    // the boundary walk, the patch on the left of every dart
  std::vector<int> corners;  // the node at the start of each dart
};

struct SideLayout {
  RegionMesh region;
  std::vector<VertexHandle> nodes;  // region vertex of each node
  std::vector<LayoutSide> sides;
  std::vector<Patch> patches;
  std::vector<int> face_patch;      // per region face
  explicit SideLayout(RegionMesh r) : region(std::move(r)) {}
};

struct CompatibleLayouts {
  SideLayout source, target;
  // Per node, the input feature pair it comes from (a vertex pair, or a line end).
  std::vector<int> node_feature;
  int first_tree_links = 0, second_tree_links = 0, splitting_links = 0;
  int hinted_links = 0;  // inter-links traced from LayoutInput::links
  // Hints that were not required and could not be honoured: index into LayoutInput::links and why
  // (the reason starts with the hint's label).
  struct SkippedLink {
    int hint = -1;
    std::string reason;
  };
  std::vector<SkippedLink> skipped_links;
};

// Algorithm 4.5. Throws mm::Error naming the component pair and the features involved when the
// input is inconsistent (a feature off its component, mismatched loops, a component of genus above
// zero) or no compatible layout can be found; never returns an incompatible layout. Link hints are
// honoured as LayoutLinkHint says; when the layout with the optional hints fails, it is built again
// without them (all listed as skipped, with the reason).
CompatibleLayouts build_compatible_layouts(const LayoutInput& input);

// The explicit compatibility check run after tracing (exposed for tests): same sides between the
// same nodes, same rotation at every node, same patches, every patch a disk with a simple boundary,
// every face in exactly one patch. Returns the problem, or an empty string.
std::string layout_problem(const CompatibleLayouts& layouts);

}  // namespace mm
