// The derived stages of a document (DESIGN.md): pure functions of the project and its meshes.
// The editor caches them on Document::revision(); the CLI computes them once.
#pragma once

#include <optional>

#include "core/global/constraint_tree.h"
#include "core/global/correspondence.h"
#include "core/project/document.h"

namespace mm {

// The connectivity graph of a decomposition for the global stage: component ids are the
// decomposition's ids, connection ids the decimal connection indices ("0", "1", ...). Each
// component and connection carries its centroid in a normalised frame, which the complete
// correspondence uses to break ties deterministically (docs/global.md): the axis-aligned bounding
// box of the `anchors` (the components the user constrained; all components when empty) mapped to
// [-1, 1] on each axis. Mapping the constrained parts onto each other makes, say, the cow's hind
// legs land near the triceratops's hind legs although the triceratops's tail stretches its mesh.
// The rule assumes both meshes are posed alike (same up and forward axes), as the demos are.
global::ConnectivityGraph connectivity_graph(const Decomposition& decomposition,
                                             const std::vector<ComponentId>& anchors = {});

struct GlobalStage {
  global::ConstraintTree tree;    // the project's constraints, in order (thesis 4.1.3, 4.1.4)
  global::CommonGraph common;     // complete correspondence and G_st (4.1.6)
};

// Builds the constraint tree from the project's constraints and completes the correspondence.
GlobalStage compute_global(const Document& doc);

// The decomposition component ids of a correspondence node's side.
inline const std::vector<ComponentId>& node_components(const global::ComponentPair& node, Side side) {
  return side == Side::kSource ? node.source : node.target;
}

}  // namespace mm
