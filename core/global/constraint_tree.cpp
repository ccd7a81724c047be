#include "core/global/constraint_tree.h"

#include <algorithm>
#include <unordered_set>

#include "core/base/error.h"

namespace mm::global {

namespace {

bool contains(const std::vector<ComponentId>& sorted_group, ComponentId id) {
  return std::binary_search(sorted_group.begin(), sorted_group.end(), id);
}

// Replaces every id of `from` found in `group` by the ids `to`; keeps the group sorted and unique.
void substitute(std::vector<ComponentId>& group, std::initializer_list<ComponentId> from,
                std::initializer_list<ComponentId> to) {
  bool hit = false;
  for (ComponentId f : from) {
    auto it = std::lower_bound(group.begin(), group.end(), f);
    if (it != group.end() && *it == f) {
      group.erase(it);
      hit = true;
    }
  }
  if (!hit) return;
  for (ComponentId t : to) group.push_back(t);
  std::sort(group.begin(), group.end());
  group.erase(std::unique(group.begin(), group.end()), group.end());
}

}  // namespace

ConstraintTree::ConstraintTree() : ConstraintTree(ConnectivityGraph{}, ConnectivityGraph{}) {}

ConstraintTree::ConstraintTree(ConnectivityGraph source, ConnectivityGraph target)
    : graphs_{std::move(source), std::move(target)} {
  root_ = new_node();
  const LeafId all = new_leaf(root_);
  grow_index();
  for (Side side : {Side::kSource, Side::kTarget}) {
    const ConnectivityGraph& g = graphs_[side_index(side)];
    for (int s = 0; s < g.component_slots(); ++s)
      if (g.component_alive(s)) {
        leaves_[all].items[list(side, false)].push_back(s);
        leaf_of_[list(side, false)][s] = all;
      }
    for (int s = 0; s < g.connection_slots(); ++s)
      if (g.connection_alive(s)) {
        leaves_[all].items[list(side, true)].push_back(s);
        leaf_of_[list(side, true)][s] = all;
      }
  }
}

void ConstraintTree::set_position(Side side, ComponentId id, std::optional<Eigen::Vector3d> position) {
  graphs_[side_index(side)].component(id);  // throws if unknown
  graphs_[side_index(side)].set_position(id, position);
}

// ---------------------------------------------------------------------------------------------
// Node storage

int ConstraintTree::new_node() {
  if (!free_nodes_.empty()) {
    const int n = free_nodes_.back();
    free_nodes_.pop_back();
    nodes_[n] = Node{};
    return n;
  }
  nodes_.emplace_back();
  return static_cast<int>(nodes_.size()) - 1;
}

void ConstraintTree::free_node(int node) {
  MM_ASSERT(nodes_[node].leaf < 0, "freeing a node that still holds leaf ", nodes_[node].leaf);
  nodes_[node] = Node{};
  nodes_[node].parent = -2;  // marks a free node for check_invariants
  free_nodes_.push_back(node);
}

LeafId ConstraintTree::new_leaf(int node) {
  LeafId leaf;
  if (!free_leaves_.empty()) {
    leaf = free_leaves_.back();
    free_leaves_.pop_back();
  } else {
    leaf = static_cast<LeafId>(leaves_.size());
    leaves_.emplace_back();
  }
  leaves_[leaf].node = node;
  nodes_[node].leaf = leaf;
  return leaf;
}

void ConstraintTree::free_leaf(LeafId leaf) {
  const int node = leaves_[leaf].node;
  if (node >= 0 && nodes_[node].leaf == leaf) nodes_[node].leaf = -1;
  for (auto& items : leaves_[leaf].items) items.clear();
  leaves_[leaf].node = -1;
  free_leaves_.push_back(leaf);
}

std::size_t ConstraintTree::leaf_size(LeafId leaf) const {
  std::size_t size = 0;
  for (const auto& items : leaves_[leaf].items) size += items.size();
  return size;
}

bool ConstraintTree::node_empty(int node) const {
  const Node& n = nodes_[node];
  if (n.child[0] >= 0 || n.child[1] >= 0) return false;
  return n.leaf < 0 || leaf_size(n.leaf) == 0;
}

void ConstraintTree::move_contents(int from, int to) {
  MM_ASSERT(node_empty(to) && nodes_[to].leaf < 0, "moving into a non-empty node");
  nodes_[to].child = nodes_[from].child;
  nodes_[from].child = {-1, -1};
  for (int c : nodes_[to].child)
    if (c >= 0) nodes_[c].parent = to;
  if (nodes_[from].leaf >= 0) {
    nodes_[to].leaf = nodes_[from].leaf;
    leaves_[nodes_[to].leaf].node = to;
    nodes_[from].leaf = -1;
  }
}

std::vector<int> ConstraintTree::nodes_at_depth(int depth) const {
  std::vector<int> found;
  if (depth == depth_ || depth == depth_ - 1) {
    // The leaves, or their parents: no need to walk the tree (constrain and undoing the newest
    // constraint then cost O(leaves), not O(nodes)).
    for (const Leaf& leaf : leaves_)
      if (leaf.node >= 0) found.push_back(depth == depth_ ? leaf.node : nodes_[leaf.node].parent);
    if (depth != depth_) {
      std::sort(found.begin(), found.end());
      found.erase(std::unique(found.begin(), found.end()), found.end());
    }
    return found;
  }
  std::vector<std::pair<int, int>> stack{{root_, 0}};
  while (!stack.empty()) {
    auto [n, d] = stack.back();
    stack.pop_back();
    if (d == depth) {
      found.push_back(n);
      continue;
    }
    for (int c : nodes_[n].child)
      if (c >= 0) stack.emplace_back(c, d + 1);
  }
  return found;
}

void ConstraintTree::grow_index() {
  for (Side side : {Side::kSource, Side::kTarget}) {
    leaf_of_[list(side, false)].resize(graphs_[side_index(side)].component_slots(), -1);
    leaf_of_[list(side, true)].resize(graphs_[side_index(side)].connection_slots(), -1);
  }
}

// ---------------------------------------------------------------------------------------------
// Constraints

int ConstraintTree::find_record(ConstraintId id) const {
  if (id < 1 || id > static_cast<int>(history_.size()))
    throw Error(cat("there is no constraint ", id, "; constraints are numbered 1 to ", history_.size()));
  return id - 1;  // records are never erased, so the id is the position in the history plus one
}

const ConstraintRecord& ConstraintTree::record(ConstraintId id) const {
  return history_[find_record(id)];
}

std::vector<ConstraintId> ConstraintTree::active_constraints() const {
  std::vector<ConstraintId> ids;
  for (const ConstraintRecord& r : history_)
    if (r.state == ConstraintState::kActive) ids.push_back(r.id);
  return ids;
}

int ConstraintTree::level_of(ConstraintId id) const {
  int level = 0;
  for (const ConstraintRecord& r : history_) {
    if (r.state == ConstraintState::kActive) ++level;
    if (r.id == id) return level;
  }
  MM_ASSERT(false, "constraint ", id, " not found");
  return -1;
}

Constraint ConstraintTree::normalised(const Constraint& constraint) const {
  Constraint result = constraint;
  for (Side side : {Side::kSource, Side::kTarget}) {
    auto& group = side == Side::kSource ? result.source : result.target;
    const ConnectivityGraph& g = graph(side);
    if (group.empty())
      throw Error(cat("the constraint's ", side_name(side),
                      " group is empty; a constraint pairs a non-empty group of each mesh"));
    for (ComponentId id : group)
      if (!g.has_component(id))
        throw Error(
            cat("the constraint names component id ", id, ", which the ", side_name(side), " mesh does not have"));
    std::sort(group.begin(), group.end());
    auto dup = std::adjacent_find(group.begin(), group.end());
    if (dup != group.end())
      throw Error(cat("the constraint lists ", side_name(side), " component '", g.component(*dup).name,
                      "' twice; list each component once"));
  }
  return result;
}

ConstraintTree::Membership ConstraintTree::membership(const Constraint& constraint) const {
  Membership in;
  for (Side side : {Side::kSource, Side::kTarget}) {
    const ConnectivityGraph& g = graph(side);
    auto& comps = in[list(side, false)];
    auto& conns = in[list(side, true)];
    comps.assign(g.component_slots(), 0);
    conns.assign(g.connection_slots(), 0);
    for (ComponentId id : side == Side::kSource ? constraint.source : constraint.target) {
      const int s = g.component_slot(id);
      comps[s] = 1;
      for (int e : g.incident_slots(s)) conns[e] = 1;  // E: connections incident to X (4.1.3.2)
    }
  }
  return in;
}

std::string ConstraintTree::describe(const Constraint& constraint) const {
  std::string text = "<{";
  for (std::size_t i = 0; i < constraint.source.size(); ++i)
    text += (i ? ", " : "") + graph(Side::kSource).component(constraint.source[i]).name;
  text += "}, {";
  for (std::size_t i = 0; i < constraint.target.size(); ++i)
    text += (i ? ", " : "") + graph(Side::kTarget).component(constraint.target[i]).name;
  return text + "}>";
}

std::array<std::vector<std::string>, 2> ConstraintTree::names_of(const Constraint& constraint) const {
  std::array<std::vector<std::string>, 2> names;
  for (ComponentId id : constraint.source) names[0].push_back(graph(Side::kSource).component(id).name);
  for (ComponentId id : constraint.target) names[1].push_back(graph(Side::kTarget).component(id).name);
  return names;
}

ConstraintId ConstraintTree::constrain(const Constraint& constraint) {
  Constraint c = normalised(constraint);
  insert_level(depth_ + 1, c);
  history_.push_back(ConstraintRecord{next_constraint_id_, std::move(c), ConstraintState::kActive, {}});
  return next_constraint_id_++;
}

void ConstraintTree::undo(ConstraintId id) {
  ConstraintRecord& r = history_[find_record(id)];
  if (r.state != ConstraintState::kActive)
    throw Error(cat("constraint ", id, " is not active (it was ",
                    r.state == ConstraintState::kUndone ? "undone" : "removed by a merge", "); nothing to undo"));
  remove_level(level_of(id));
  r.state = ConstraintState::kUndone;
}

void ConstraintTree::redo(ConstraintId id) {
  ConstraintRecord& r = history_[find_record(id)];
  if (r.state == ConstraintState::kActive) throw Error(cat("constraint ", id, " is active; nothing to redo"));
  if (r.state == ConstraintState::kRemoved)
    throw Error(cat("constraint ", id, " cannot be redone: ", r.removal_reason));
  int level = 1;
  for (const ConstraintRecord& other : history_) {
    if (other.id == id) break;
    if (other.state == ConstraintState::kActive) ++level;
  }
  insert_level(level, r.constraint);
  r.state = ConstraintState::kActive;
}

std::pair<std::vector<ConnectionId>, std::vector<ConnectionId>> ConstraintTree::deduced_connections(
    const Constraint& constraint) const {
  const Constraint c = normalised(constraint);
  const Membership in = membership(c);
  std::pair<std::vector<ConnectionId>, std::vector<ConnectionId>> result;
  for (Side side : {Side::kSource, Side::kTarget}) {
    auto& out = side == Side::kSource ? result.first : result.second;
    const ConnectivityGraph& g = graph(side);
    for (int s = 0; s < g.connection_slots(); ++s)
      if (g.connection_alive(s) && in[list(side, true)][s]) out.push_back(g.connection_at(s).id);
  }
  return result;
}

// Splits the subtree rooted at `node` into two subtrees of the same shape holding the elements
// inside / outside the new constraint; returns their roots (-1 for an empty one). `node` itself is
// reused for one of them, so no element moves unless it has to.
std::pair<int, int> ConstraintTree::restrict_subtree(int node, const Membership& inside) {
  if (is_leaf(node)) {
    const LeafId leaf = nodes_[node].leaf;
    std::array<std::vector<int>, 4> in_items;
    bool any_in = false, any_out = false;
    for (int l = 0; l < 4; ++l) {
      auto& items = leaves_[leaf].items[l];
      std::size_t kept = 0;
      for (int s : items) {
        if (inside[l][s])
          in_items[l].push_back(s);
        else
          items[kept++] = s;
      }
      items.resize(kept);
      any_in |= !in_items[l].empty();
      any_out |= kept > 0;
    }
    if (!any_in && !any_out) {
      free_leaf(leaf);
      free_node(node);
      return {-1, -1};
    }
    if (!any_out) {
      leaves_[leaf].items = std::move(in_items);  // everything inside: the leaf stays as it is
      return {node, -1};
    }
    if (!any_in) return {-1, node};
    const int in_node = new_node();
    const LeafId in_leaf = new_leaf(in_node);
    for (int l = 0; l < 4; ++l)
      for (int s : in_items[l]) leaf_of_[l][s] = in_leaf;
    leaves_[in_leaf].items = std::move(in_items);
    return {in_node, node};
  }
  const std::array<int, 2> child = nodes_[node].child;
  std::array<std::pair<int, int>, 2> split{std::pair{-1, -1}, std::pair{-1, -1}};
  for (int k = 0; k < 2; ++k)
    if (child[k] >= 0) split[k] = restrict_subtree(child[k], inside);
  const bool has_in = split[0].first >= 0 || split[1].first >= 0;
  const bool has_out = split[0].second >= 0 || split[1].second >= 0;
  if (!has_in && !has_out) {
    free_node(node);
    return {-1, -1};
  }
  int in_node = -1, out_node = -1;
  if (has_out) {
    out_node = node;
    nodes_[node].child = {split[0].second, split[1].second};
  }
  if (has_in) {
    in_node = has_out ? new_node() : node;
    nodes_[in_node].child = {split[0].first, split[1].first};
  }
  for (int n : {in_node, out_node})
    if (n >= 0)
      for (int c : nodes_[n].child)
        if (c >= 0) nodes_[c].parent = n;
  return {in_node, out_node};
}

// Inserts a level for `constraint` so that it becomes the level-th constraint: every node at
// level-1 gets, as its two children, the parts of its former subtree inside and outside the
// constraint. With level = m+1 this is the constraint processing of 4.1.3.2 (each leaf <P_i, Q_i>
// is partitioned into <P_i', Q_i'> and <P_i'', Q_i''>); a lower level is the inverse of Algorithm
// 4.1, used by redo.
void ConstraintTree::insert_level(int level, const Constraint& constraint) {
  MM_ASSERT(level >= 1 && level <= depth_ + 1, "bad level ", level);
  const Membership inside = membership(constraint);
  for (int p : nodes_at_depth(level - 1)) {
    const int q = new_node();
    move_contents(p, q);
    const auto [in_node, out_node] = restrict_subtree(q, inside);
    nodes_[p].child = {in_node, out_node};
    for (int c : nodes_[p].child)
      if (c >= 0) nodes_[c].parent = p;
  }
  ++depth_;
}

// Superimposes two subtrees of the same depth (the Merge of Algorithm 4.1): corresponding nodes
// are combined, leaves by uniting their contents. Returns the root of the result, reusing a or b.
int ConstraintTree::superimpose(int a, int b) {
  if (a < 0) return b;
  if (b < 0) return a;
  if (is_leaf(a)) {
    MM_ASSERT(is_leaf(b), "superimposing subtrees of different depths");
    if (leaf_size(nodes_[a].leaf) < leaf_size(nodes_[b].leaf)) std::swap(a, b);  // move the smaller leaf
    const LeafId into = nodes_[a].leaf, from = nodes_[b].leaf;
    for (int l = 0; l < 4; ++l) {
      auto& dst = leaves_[into].items[l];
      for (int s : leaves_[from].items[l]) {
        dst.push_back(s);
        leaf_of_[l][s] = into;
      }
    }
    free_leaf(from);
    free_node(b);
    return a;
  }
  MM_ASSERT(!is_leaf(b), "superimposing subtrees of different depths");
  const std::array<int, 2> ca = nodes_[a].child, cb = nodes_[b].child;
  const int c0 = superimpose(ca[0], cb[0]);
  const int c1 = superimpose(ca[1], cb[1]);
  nodes_[a].child = {c0, c1};
  for (int c : nodes_[a].child)
    if (c >= 0) nodes_[c].parent = a;
  free_node(b);
  return a;
}

// Algorithm 4.1 (Undo_Constraint): for every node n_p at level-1, its two children n_l and n_r at
// `level` are merged by superimposing their subtrees (Merge(n_l, n_r): n_ll with n_rl into n_l',
// n_lr with n_rr into n_r', recursively down to the leaves), and the results n_l', n_r' become the
// children of n_p, so the level disappears. When `level` is the last one, n_p becomes a leaf holding
// the union of its children.
void ConstraintTree::remove_level(int level) {
  MM_ASSERT(level >= 1 && level <= depth_, "bad level ", level);
  for (int p : nodes_at_depth(level - 1)) {
    const auto [l, r] = nodes_[p].child;
    const int merged = superimpose(l, r);
    MM_ASSERT(merged >= 0, "a node without children above the leaf level");
    nodes_[p].child = {-1, -1};
    move_contents(merged, p);
    free_node(merged);
  }
  --depth_;
}

// ---------------------------------------------------------------------------------------------
// Queries

bool ConstraintTree::permissible(ComponentId x, ComponentId y) const {
  return leaf_of(Side::kSource, x) == leaf_of(Side::kTarget, y);
}

bool ConstraintTree::permissible_connections(const ConnectionId& e, const ConnectionId& f) const {
  return leaf_of_connection(Side::kSource, e) == leaf_of_connection(Side::kTarget, f);
}

LeafId ConstraintTree::leaf_of(Side side, ComponentId id) const {
  const ConnectivityGraph& g = graph(side);
  if (!g.has_component(id)) throw Error(cat("the ", side_name(side), " mesh has no component with id ", id));
  return leaf_of_[list(side, false)][g.component_slot(id)];
}

LeafId ConstraintTree::leaf_of_connection(Side side, const ConnectionId& id) const {
  const ConnectivityGraph& g = graph(side);
  if (!g.has_connection(id)) throw Error(cat("the ", side_name(side), " mesh has no connection '", id, "'"));
  return leaf_of_[list(side, true)][g.connection_slot(id)];
}

std::vector<LeafId> ConstraintTree::leaves() const {
  std::vector<LeafId> found;
  std::vector<int> stack{root_};
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    if (is_leaf(n)) {
      found.push_back(nodes_[n].leaf);
      continue;
    }
    if (nodes_[n].child[1] >= 0) stack.push_back(nodes_[n].child[1]);
    if (nodes_[n].child[0] >= 0) stack.push_back(nodes_[n].child[0]);
  }
  return found;
}

LeafContents ConstraintTree::leaf_contents(LeafId leaf) const {
  if (leaf < 0 || leaf >= static_cast<int>(leaves_.size()) || leaves_[leaf].node < 0)
    throw Error(cat("leaf ", leaf, " is not a leaf of the current constraint tree; leaf ids change with the tree"));
  LeafContents contents;
  for (Side side : {Side::kSource, Side::kTarget}) {
    const ConnectivityGraph& g = graph(side);
    std::vector<int> comps = leaves_[leaf].items[list(side, false)];
    std::vector<int> conns = leaves_[leaf].items[list(side, true)];
    std::sort(comps.begin(), comps.end());
    std::sort(conns.begin(), conns.end());
    for (int s : comps) contents.components[side_index(side)].push_back(g.component_at(s).id);
    for (int s : conns) contents.connections[side_index(side)].push_back(g.connection_at(s).id);
  }
  return contents;
}

// ---------------------------------------------------------------------------------------------
// Decomposition maintenance (4.1.4.2)

void ConstraintTree::split(Side side, ComponentId c, const std::array<ConnectivityGraph::SplitPart, 2>& parts,
                           const ConnectionId& new_connection) {
  ConnectivityGraph& g = graphs_[side_index(side)];
  g.validate_split(c, parts, new_connection);
  const int old_slot = g.component_slot(c);
  const int leaf = leaf_of_[list(side, false)][old_slot];
  g.split_component(c, parts, new_connection);
  grow_index();
  // Splitting only replaces c in its leaf: the parts inherit c's membership in every constraint, the
  // connections keep their ends' memberships, and the new connection lies where c lay.
  auto& comps = leaves_[leaf].items[list(side, false)];
  comps.erase(std::find(comps.begin(), comps.end(), old_slot));
  leaf_of_[list(side, false)][old_slot] = -1;
  for (const auto& part : parts) {
    const int s = g.component_slot(part.id);
    comps.push_back(s);
    leaf_of_[list(side, false)][s] = leaf;
  }
  const int e = g.connection_slot(new_connection);
  leaves_[leaf].items[list(side, true)].push_back(e);
  leaf_of_[list(side, true)][e] = leaf;
  for (ConstraintRecord& r : history_) {
    if (r.state == ConstraintState::kRemoved) continue;
    substitute(side == Side::kSource ? r.constraint.source : r.constraint.target, {c}, {parts[0].id, parts[1].id});
  }
}

std::vector<ConstraintId> ConstraintTree::separating_constraints(Side side, ComponentId a, ComponentId b) const {
  graph(side).component(a);  // throw mm::Error if unknown
  graph(side).component(b);
  std::vector<ConstraintId> ids;
  for (const ConstraintRecord& r : history_) {
    if (r.state != ConstraintState::kActive) continue;
    const auto& group = side == Side::kSource ? r.constraint.source : r.constraint.target;
    if (contains(group, a) != contains(group, b)) ids.push_back(r.id);
  }
  return ids;
}

// Algorithm 4.2 (Update_Constraint_Tree_for_Merging).
MergeReport ConstraintTree::merge(Side side, ComponentId c1, ComponentId c2, ComponentId merged_id,
                                  const std::string& merged_name, std::optional<Eigen::Vector3d> position) {
  ConnectivityGraph& g = graphs_[side_index(side)];
  g.validate_merge(c1, c2, merged_id, merged_name);
  const std::string name1 = g.component(c1).name, name2 = g.component(c2).name;
  const int s1 = g.component_slot(c1), s2 = g.component_slot(c2);
  auto reason = [&](const ConstraintRecord& r, bool active) {
    const auto& group = side == Side::kSource ? r.constraint.source : r.constraint.target;
    const bool has1 = contains(group, c1);
    return cat("constraint ", r.id, " ", describe(r.constraint), " holds ", side_name(side), " component '",
               has1 ? name1 : name2, "' but not '", has1 ? name2 : name1, "', so it separates the merged components '",
               name1, "' and '", name2, "'", active ? "" : " (it had been undone and can no longer be redone)");
  };
  MergeReport report;
  const auto comp_list = list(side, false);
  while (true) {
    // Step 1: the leaves of c1 and c2; Step 5 once they share one.
    int a = leaf_of_[comp_list][s1], b = leaf_of_[comp_list][s2];
    if (a == b) break;
    a = leaves_[a].node;
    b = leaves_[b].node;
    // Step 2: the nearest common ancestor, at level i.
    int level = depth_;
    while (a != b) {
      a = nodes_[a].parent;
      b = nodes_[b].parent;
      --level;
    }
    // Step 3: remove the (i+1)-th constraint by Algorithm 4.1; Step 4: repeat.
    ConstraintRecord& r = history_[find_record(active_constraints()[level])];
    RemovedConstraint removed{r.id, r.constraint, names_of(r.constraint), true, reason(r, true)};
    remove_level(level + 1);
    r.state = ConstraintState::kRemoved;
    r.removal_reason = removed.reason;
    report.removed.push_back(std::move(removed));
  }
  for (ConstraintRecord& r : history_) {
    if (r.state != ConstraintState::kUndone) continue;
    const auto& group = side == Side::kSource ? r.constraint.source : r.constraint.target;
    if (contains(group, c1) == contains(group, c2)) continue;
    RemovedConstraint removed{r.id, r.constraint, names_of(r.constraint), false, reason(r, false)};
    r.state = ConstraintState::kRemoved;
    r.removal_reason = removed.reason;
    report.removed.push_back(std::move(removed));
  }
  // Steps 5 and 6: replace c1 and c2 by the merged component in their leaf; the connections that
  // joined them disappear (they lie in the same leaf, as their ends do).
  const int leaf = leaf_of_[comp_list][s1];
  std::vector<int> gone;
  for (const ConnectionId& e : g.connections_between(c1, c2)) gone.push_back(g.connection_slot(e));
  report.removed_connections = g.merge_components(c1, c2, merged_id, merged_name, position);
  grow_index();
  report.merged = merged_id;
  const int merged_slot = g.component_slot(merged_id);
  auto& comps = leaves_[leaf].items[comp_list];
  std::erase_if(comps, [&](int s) { return s == s1 || s == s2; });
  comps.push_back(merged_slot);
  leaf_of_[comp_list][s1] = leaf_of_[comp_list][s2] = -1;
  leaf_of_[comp_list][merged_slot] = leaf;
  auto& conns = leaves_[leaf].items[list(side, true)];
  for (int e : gone) {
    MM_ASSERT(leaf_of_[list(side, true)][e] == leaf, "a connection between merged components lies in another leaf");
    conns.erase(std::find(conns.begin(), conns.end(), e));
    leaf_of_[list(side, true)][e] = -1;
  }
  for (ConstraintRecord& r : history_) {
    if (r.state == ConstraintState::kRemoved) continue;
    substitute(side == Side::kSource ? r.constraint.source : r.constraint.target, {c1, c2}, {merged_id});
  }
  return report;
}

// ---------------------------------------------------------------------------------------------

void ConstraintTree::check_invariants() const {
  MM_ASSERT(root_ >= 0 && nodes_[root_].parent == -1, "bad root");
  const std::vector<ConstraintId> active = active_constraints();
  MM_ASSERT(static_cast<int>(active.size()) == depth_, "depth ", depth_, " but ", active.size(), " active constraints");
  std::vector<const Constraint*> level_constraint;
  for (ConstraintId id : active) level_constraint.push_back(&record(id).constraint);

  std::size_t reached = 0, leaf_nodes = 0;
  std::array<std::size_t, 4> items_seen{};
  // Depth-first, carrying the inside/outside path from the root.
  struct Frame {
    int node;
    std::vector<char> path;
  };
  std::vector<Frame> stack{{root_, {}}};
  while (!stack.empty()) {
    Frame f = std::move(stack.back());
    stack.pop_back();
    ++reached;
    const Node& n = nodes_[f.node];
    const int depth = static_cast<int>(f.path.size());
    if (is_leaf(f.node)) {
      MM_ASSERT(depth == depth_, "leaf node ", f.node, " at depth ", depth, " in a tree of depth ", depth_);
      MM_ASSERT(f.node == root_ || !node_empty(f.node), "empty leaf node ", f.node);
      MM_ASSERT(n.child[0] < 0 && n.child[1] < 0, "leaf node ", f.node, " has children");
      MM_ASSERT(leaves_[n.leaf].node == f.node, "leaf ", n.leaf, " does not know its node ", f.node);
      ++leaf_nodes;
      const auto& leaf_items = leaves_[n.leaf].items;
      for (Side side : {Side::kSource, Side::kTarget}) {
        const ConnectivityGraph& g = graph(side);
        for (int s : leaf_items[list(side, false)]) {
          MM_ASSERT(g.component_alive(s), "dead component slot ", s, " in leaf ", n.leaf);
          MM_ASSERT(leaf_of_[list(side, false)][s] == n.leaf, "leaf index of component slot ", s, " is stale");
          const ComponentId id = g.component_at(s).id;
          for (int level = 0; level < depth_; ++level) {
            const auto& group =
                side == Side::kSource ? level_constraint[level]->source : level_constraint[level]->target;
            MM_ASSERT(contains(group, id) == (f.path[level] == 1), "component '", g.component_at(s).name,
                      "' is on the wrong side of level ", level + 1);
          }
        }
        for (int e : leaf_items[list(side, true)]) {
          MM_ASSERT(g.connection_alive(e), "dead connection slot ", e, " in leaf ", n.leaf);
          MM_ASSERT(leaf_of_[list(side, true)][e] == n.leaf, "leaf index of connection slot ", e, " is stale");
          for (int level = 0; level < depth_; ++level) {
            const auto& group =
                side == Side::kSource ? level_constraint[level]->source : level_constraint[level]->target;
            bool end_inside = false;
            for (int end : g.connection_end_slots(e)) end_inside |= contains(group, g.component_at(end).id);
            MM_ASSERT(end_inside == (f.path[level] == 1), "connection '", g.connection_at(e).id,
                      "' is on the wrong side of level ", level + 1);
          }
        }
      }
      for (int l = 0; l < 4; ++l) items_seen[l] += leaf_items[l].size();
      continue;
    }
    MM_ASSERT(n.child[0] >= 0 || n.child[1] >= 0, "internal node ", f.node, " has no children");
    for (int k = 0; k < 2; ++k) {
      const int c = n.child[k];
      if (c < 0) continue;
      MM_ASSERT(nodes_[c].parent == f.node, "child ", c, " of ", f.node, " has parent ", nodes_[c].parent);
      std::vector<char> path = f.path;
      path.push_back(k == 0 ? 1 : 0);
      stack.push_back({c, std::move(path)});
    }
  }
  MM_ASSERT(reached + free_nodes_.size() == nodes_.size(), "unreachable nodes in the tree");
  MM_ASSERT(leaf_nodes + free_leaves_.size() == leaves_.size(), "leaf records without a node");
  for (Side side : {Side::kSource, Side::kTarget}) {
    MM_ASSERT(items_seen[list(side, false)] == static_cast<std::size_t>(graph(side).component_count()),
              "a component is missing from the leaves, or appears twice");
    MM_ASSERT(items_seen[list(side, true)] == static_cast<std::size_t>(graph(side).connection_count()),
              "a connection is missing from the leaves, or appears twice");
  }
}

}  // namespace mm::global
