// JSON views of the global-level correspondence, in the format of `metamorph-cli global` (issue 3),
// so that every front end that reports it (`global`, `correspond`, the editor's export) writes the
// same document; keys keep the order of the contract (ordered_json converts to nlohmann::json).
// Components and connections are written by name and id; lists follow graph slot
// order, leaves the tree's depth-first order.
#pragma once

#include <nlohmann/json.hpp>

#include <vector>

#include "core/global/candidates.h"
#include "core/global/constraint_tree.h"
#include "core/global/correspondence.h"

namespace mm::global {

// {"source": [names], "target": [names]} for a constraint of the tree's current graphs.
nlohmann::ordered_json constraint_json(const ConstraintTree& tree, const Constraint& constraint);
// The active constraints in level (= specification) order.
nlohmann::ordered_json constraints_json(const ConstraintTree& tree);
// {"source": [...], "target": [...], "reason": "..."} with the names recorded at removal.
nlohmann::ordered_json removed_constraint_json(const RemovedConstraint& removed);
// Every leaf: {"source": [...], "target": [...], "source_connections": [...], "target_connections": [...]}.
nlohmann::ordered_json leaves_json(const ConstraintTree& tree);
// {"mesh": "source", "components": [...], "candidates": [...]}: `selection` is of mesh `side`.
nlohmann::ordered_json candidates_json(const ConstraintTree& tree, Side side, const std::vector<ComponentId>& selection,
                                       const std::vector<ComponentId>& found);
// {"components": [{"source": [...], "target": [...]}, ...],
//  "connections": [{"source": "1", "target": "6"}, {"source": "2", "target": null}, ...]}.
nlohmann::ordered_json correspondence_json(const ConstraintTree& tree, const CommonGraph& graph);

}  // namespace mm::global
