// Shared helpers of the core/global tests: building graphs by name, a canonical text form of a
// constraint tree, brute-force reference computations and the checks every complete
// correspondence must pass.
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/global/candidates.h"
#include "core/global/constraint_tree.h"
#include "core/global/correspondence.h"

using namespace mm::global;  // NOLINT: the module under test

namespace mm::test {

// A graph whose components get ids 0, 1, ... in the order given; connections are (id, a, b) by name.
ConnectivityGraph make_graph(const std::vector<std::string>& components,
                             const std::vector<std::tuple<std::string, std::string, std::string>>& connections);

ComponentId id_of(const ConstraintTree& tree, Side side, const std::string& name);
std::vector<ComponentId> ids_of(const ConstraintTree& tree, Side side, const std::vector<std::string>& names);
std::string name_of(const ConstraintTree& tree, Side side, ComponentId id);
std::set<std::string> names_of(const ConstraintTree& tree, Side side, const std::vector<ComponentId>& ids);
Constraint by_name(const ConstraintTree& tree, const std::vector<std::string>& source,
                   const std::vector<std::string>& target);

// Canonical text of the tree's structure and leaf contents, independent of node numbering:
// "(inside,outside)" per internal node, "-" for an absent child, "{s-comps|t-comps|s-conns|t-conns}"
// per leaf with names sorted.
std::string canonical(const ConstraintTree& tree);

// The leaves as a set of sorted element-name lists, e.g. {"s:a", "t:p", "se:1", "te:6"}.
using Partition = std::set<std::set<std::string>>;
Partition partition(const ConstraintTree& tree);
// The brute-force correspondence set: elements share a class iff they agree on membership in every
// active constraint (a connection is inside a constraint iff an end is).
Partition brute_force_partition(const ConstraintTree& tree);

// Brute-force candidates: groups and neighbouring leaves recomputed from membership vectors.
std::vector<ComponentId> brute_force_candidates(const ConstraintTree& tree, Side side,
                                                const std::vector<ComponentId>& selection);

// Checks every requirement of a complete correspondence (issue 3, item 5) with gtest assertions;
// `context` is printed with each failure (e.g. the seed).
void expect_valid_correspondence(const ConstraintTree& tree, const CommonGraph& graph, const std::string& context);

// Component pairs as (source names, target names).
std::set<std::pair<std::set<std::string>, std::set<std::string>>> pair_names(const ConstraintTree& tree,
                                                                             const CommonGraph& graph);

}  // namespace mm::test
