#include "core/global/candidates.h"

#include <algorithm>
#include <map>

#include "core/base/error.h"

namespace mm::global {

namespace {

// Groups of one side of one leaf; group_of[slot] is the group's index for the leaf's components.
struct LeafGroups {
  std::vector<ComponentGroup> groups;
  std::vector<std::vector<int>> slots;  // per group, component slots ascending
};

LeafGroups compute_groups(const ConstraintTree& tree, LeafId leaf, Side side, std::vector<int>& group_of) {
  const ConnectivityGraph& g = tree.graph(side);
  std::vector<int> comps = tree.leaf_component_slots(leaf, side);
  std::sort(comps.begin(), comps.end());
  LeafGroups result;
  std::vector<int> queue;
  for (int start : comps) {
    if (group_of[start] >= 0) continue;
    const int gi = static_cast<int>(result.groups.size());
    ComponentGroup group;
    group.side = side;
    group.leaf = leaf;
    std::vector<int> members;
    queue.assign(1, start);
    group_of[start] = gi;
    std::vector<LeafId> neighbours;
    while (!queue.empty()) {
      const int x = queue.back();
      queue.pop_back();
      members.push_back(x);
      for (int e : g.incident_slots(x)) {
        const auto& ends = g.connection_end_slots(e);
        const int y = ends[0] == x ? ends[1] : ends[0];
        const LeafId edge_leaf = tree.connection_leaf(side, e);
        const LeafId far_leaf = tree.component_leaf(side, y);
        if (edge_leaf != leaf) {
          neighbours.push_back(edge_leaf);  // a different leaf holding a connection of the group
        } else if (far_leaf != leaf) {
          neighbours.push_back(far_leaf);  // a different leaf holding an end of the group's connection
        }
        if (far_leaf == leaf && group_of[y] < 0) {
          group_of[y] = gi;
          queue.push_back(y);
        }
      }
    }
    std::sort(members.begin(), members.end());
    std::sort(neighbours.begin(), neighbours.end());
    neighbours.erase(std::unique(neighbours.begin(), neighbours.end()), neighbours.end());
    for (int s : members) group.components.push_back(g.component_at(s).id);
    group.neighbouring_leaves = std::move(neighbours);
    result.groups.push_back(std::move(group));
    result.slots.push_back(std::move(members));
  }
  return result;
}

// Validates a selection of one side; returns its slots.
std::vector<int> selection_slots(const ConstraintTree& tree, Side side, const std::vector<ComponentId>& selection,
                                 const char* what) {
  const ConnectivityGraph& g = tree.graph(side);
  if (selection.empty())
    throw Error(cat("the ", what, " is empty; select at least one ", side_name(side), " component"));
  std::vector<int> slots;
  for (ComponentId id : selection) {
    if (!g.has_component(id))
      throw Error(
          cat("the ", what, " names component id ", id, ", which the ", side_name(side), " mesh does not have"));
    slots.push_back(g.component_slot(id));
  }
  std::sort(slots.begin(), slots.end());
  auto dup = std::adjacent_find(slots.begin(), slots.end());
  if (dup != slots.end())
    throw Error(cat("the ", what, " lists ", side_name(side), " component '", g.component_at(*dup).name,
                    "' twice; list each component once"));
  return slots;
}

std::vector<int> candidate_slots(const ConstraintTree& tree, Side side, const std::vector<int>& selected) {
  const Side other_side = opposite(side);
  std::vector<int> group_of(tree.graph(side).component_slots(), -1);
  std::vector<int> other_group_of(tree.graph(other_side).component_slots(), -1);
  std::map<LeafId, std::pair<LeafGroups, LeafGroups>> by_leaf;  // this side, other side
  std::vector<char> chosen_groups;
  std::vector<int> result;
  for (int x : selected) {
    const LeafId leaf = tree.component_leaf(side, x);
    auto it = by_leaf.find(leaf);
    if (it == by_leaf.end())
      it = by_leaf
               .emplace(leaf, std::pair{compute_groups(tree, leaf, side, group_of),
                                        compute_groups(tree, leaf, other_side, other_group_of)})
               .first;
    const ComponentGroup& mine = it->second.first.groups[group_of[x]];
    const LeafGroups& theirs = it->second.second;
    for (std::size_t h = 0; h < theirs.groups.size(); ++h)
      if (similar_in_connectivity(mine, theirs.groups[h]))
        result.insert(result.end(), theirs.slots[h].begin(), theirs.slots[h].end());
  }
  std::sort(result.begin(), result.end());
  result.erase(std::unique(result.begin(), result.end()), result.end());
  return result;
}

std::string names(const ConnectivityGraph& g, const std::vector<ComponentId>& ids) {
  std::string text;
  for (std::size_t i = 0; i < ids.size(); ++i) text += cat(i ? ", '" : "'", g.component(ids[i]).name, "'");
  return text;
}

}  // namespace

std::vector<ComponentGroup> connected_groups(const ConstraintTree& tree, LeafId leaf, Side side) {
  tree.leaf_contents(leaf);  // throws mm::Error for a stale or unknown leaf id
  std::vector<int> group_of(tree.graph(side).component_slots(), -1);
  return compute_groups(tree, leaf, side, group_of).groups;
}

std::vector<ComponentGroup> connected_groups(const ConstraintTree& tree, LeafId leaf) {
  std::vector<ComponentGroup> groups = connected_groups(tree, leaf, Side::kSource);
  std::vector<ComponentGroup> target = connected_groups(tree, leaf, Side::kTarget);
  groups.insert(groups.end(), target.begin(), target.end());
  return groups;
}

bool similar_in_connectivity(const ComponentGroup& a, const ComponentGroup& b) {
  return a.side != b.side && a.leaf == b.leaf && a.neighbouring_leaves == b.neighbouring_leaves;
}

std::vector<ComponentId> candidates(const ConstraintTree& tree, Side side, const std::vector<ComponentId>& selection) {
  const std::vector<int> selected = selection_slots(tree, side, selection, "selection");
  const ConnectivityGraph& other_graph = tree.graph(opposite(side));
  std::vector<ComponentId> ids;
  for (int s : candidate_slots(tree, side, selected)) ids.push_back(other_graph.component_at(s).id);
  return ids;
}

ConstraintCheck check_constraint(const ConstraintTree& tree, const Constraint& constraint) {
  const std::vector<int> xs = selection_slots(tree, Side::kSource, constraint.source, "constraint's source group");
  const std::vector<int> ys = selection_slots(tree, Side::kTarget, constraint.target, "constraint's target group");
  const std::vector<int> of_x = candidate_slots(tree, Side::kSource, xs);  // target slots
  const std::vector<int> of_y = candidate_slots(tree, Side::kTarget, ys);  // source slots
  const ConnectivityGraph& gs = tree.graph(Side::kSource);
  const ConnectivityGraph& gt = tree.graph(Side::kTarget);
  ConstraintCheck check;
  for (int x : xs)
    if (!std::binary_search(of_y.begin(), of_y.end(), x)) check.source_not_candidates.push_back(gs.component_at(x).id);
  for (int y : ys)
    if (!std::binary_search(of_x.begin(), of_x.end(), y)) check.target_not_candidates.push_back(gt.component_at(y).id);
  check.similar = check.source_not_candidates.empty() && check.target_not_candidates.empty();
  if (check.similar) return check;
  std::vector<ComponentId> x_ids, y_ids;
  for (int x : xs) x_ids.push_back(gs.component_at(x).id);
  for (int y : ys) y_ids.push_back(gt.component_at(y).id);
  std::string text = cat("the constraint <{", names(gs, x_ids), "}, {", names(gt, y_ids),
                         "}> pairs groups that are not similar in connectivity:");
  if (!check.target_not_candidates.empty())
    text += cat(" target ", names(gt, check.target_not_candidates), " not among the candidates of the source group;");
  if (!check.source_not_candidates.empty())
    text += cat(" source ", names(gs, check.source_not_candidates), " not among the candidates of the target group;");
  text += " the morph may change topology unnecessarily. Apply it anyway if this pairing is intended.";
  check.warning = std::move(text);
  return check;
}

}  // namespace mm::global
