#include "tests/global/helpers.h"

#include <algorithm>
#include <functional>

#include "core/global/report.h"

using namespace mm::global;  // NOLINT: the module under test

namespace mm::test {

ConnectivityGraph make_graph(const std::vector<std::string>& components,
                             const std::vector<std::tuple<std::string, std::string, std::string>>& connections) {
  ConnectivityGraph g;
  for (std::size_t i = 0; i < components.size(); ++i) g.add_component(static_cast<ComponentId>(i), components[i]);
  for (const auto& [id, a, b] : connections) g.add_connection(id, *g.find_component(a), *g.find_component(b));
  return g;
}

ComponentId id_of(const ConstraintTree& tree, Side side, const std::string& name) {
  auto id = tree.graph(side).find_component(name);
  EXPECT_TRUE(id.has_value()) << side_name(side) << " has no component " << name;
  return id.value_or(-1);
}

std::vector<ComponentId> ids_of(const ConstraintTree& tree, Side side, const std::vector<std::string>& names) {
  std::vector<ComponentId> ids;
  for (const auto& n : names) ids.push_back(id_of(tree, side, n));
  return ids;
}

std::string name_of(const ConstraintTree& tree, Side side, ComponentId id) {
  return tree.graph(side).component(id).name;
}

std::set<std::string> names_of(const ConstraintTree& tree, Side side, const std::vector<ComponentId>& ids) {
  std::set<std::string> names;
  for (ComponentId id : ids) names.insert(name_of(tree, side, id));
  return names;
}

Constraint by_name(const ConstraintTree& tree, const std::vector<std::string>& source,
                   const std::vector<std::string>& target) {
  return Constraint{ids_of(tree, Side::kSource, source), ids_of(tree, Side::kTarget, target)};
}

namespace {

std::string join(std::vector<std::string> items) {
  std::sort(items.begin(), items.end());
  std::string text;
  for (std::size_t i = 0; i < items.size(); ++i) text += (i ? "," : "") + items[i];
  return text;
}

std::string canonical_node(const ConstraintTree& tree, int node) {
  if (node < 0) return "-";
  if (tree.is_leaf(node)) {
    const LeafContents c = tree.leaf_contents(tree.node_leaf(node));
    std::vector<std::string> s, t;
    for (ComponentId id : c.components[0]) s.push_back(name_of(tree, Side::kSource, id));
    for (ComponentId id : c.components[1]) t.push_back(name_of(tree, Side::kTarget, id));
    std::string text = "{";
    bool first = true;
    for (const std::string& part : {join(s), join(t), join(c.connections[0]), join(c.connections[1])}) {
      if (!first) text += '|';
      text += part;
      first = false;
    }
    return text += '}';
  }
  const auto ch = tree.children(node);
  std::string text = "(";
  text += canonical_node(tree, ch[0]);
  text += ',';
  text += canonical_node(tree, ch[1]);
  return text += ')';
}

bool in_group(const std::vector<ComponentId>& group, ComponentId id) {
  return std::find(group.begin(), group.end(), id) != group.end();
}

// Membership vectors over the active constraints, in level order.
std::vector<char> component_vector(const ConstraintTree& tree, Side side, ComponentId id) {
  std::vector<char> v;
  for (ConstraintId c : tree.active_constraints()) {
    const Constraint& k = tree.record(c).constraint;
    v.push_back(in_group(side == Side::kSource ? k.source : k.target, id));
  }
  return v;
}

std::vector<char> connection_vector(const ConstraintTree& tree, Side side, const ConnectionId& e) {
  const Connection& c = tree.graph(side).connection(e);
  std::vector<char> a = component_vector(tree, side, c.ends[0]);
  const std::vector<char> b = component_vector(tree, side, c.ends[1]);
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = a[i] || b[i];
  return a;
}

}  // namespace

std::string canonical(const ConstraintTree& tree) {
  return canonical_node(tree, tree.root());
}

Partition partition(const ConstraintTree& tree) {
  Partition p;
  for (LeafId leaf : tree.leaves()) {
    const LeafContents c = tree.leaf_contents(leaf);
    std::set<std::string> cls;
    for (ComponentId id : c.components[0]) cls.insert("s:" + name_of(tree, Side::kSource, id));
    for (ComponentId id : c.components[1]) cls.insert("t:" + name_of(tree, Side::kTarget, id));
    for (const auto& e : c.connections[0]) cls.insert("se:" + e);
    for (const auto& e : c.connections[1]) cls.insert("te:" + e);
    p.insert(cls);
  }
  return p;
}

Partition brute_force_partition(const ConstraintTree& tree) {
  std::map<std::vector<char>, std::set<std::string>> classes;
  for (Side side : {Side::kSource, Side::kTarget}) {
    const std::string prefix = side == Side::kSource ? "s" : "t";
    const ConnectivityGraph& g = tree.graph(side);
    for (ComponentId id : g.component_ids())
      classes[component_vector(tree, side, id)].insert(prefix + ":" + g.component(id).name);
    for (const ConnectionId& e : g.connection_ids())
      classes[connection_vector(tree, side, e)].insert(prefix + "e:" + e);
  }
  Partition p;
  for (auto& [key, cls] : classes) p.insert(cls);
  if (p.empty()) p.insert({});  // an empty problem still has its root leaf
  return p;
}

std::vector<ComponentId> brute_force_candidates(const ConstraintTree& tree, Side side,
                                                const std::vector<ComponentId>& selection) {
  using Key = std::vector<char>;
  // Group and neighbouring leaves of a component of mesh `s`, from membership vectors alone.
  auto analyse = [&](Side s, ComponentId start) {
    const ConnectivityGraph& g = tree.graph(s);
    const Key leaf = component_vector(tree, s, start);
    std::set<ComponentId> group{start};
    std::vector<ComponentId> todo{start};
    std::set<Key> neighbours;
    while (!todo.empty()) {
      const ComponentId x = todo.back();
      todo.pop_back();
      for (const ConnectionId& e : g.connections_of(x)) {
        const Connection& c = g.connection(e);
        const ComponentId y = c.ends[0] == x ? c.ends[1] : c.ends[0];
        const Key ek = connection_vector(tree, s, e), yk = component_vector(tree, s, y);
        if (ek != leaf)
          neighbours.insert(ek);
        else if (yk != leaf)
          neighbours.insert(yk);
        if (yk == leaf && group.insert(y).second) todo.push_back(y);
      }
    }
    return std::tuple{leaf, group, neighbours};
  };
  std::set<ComponentId> found;
  const Side o = opposite(side);
  for (ComponentId x : selection) {
    const auto [leaf, group, neighbours] = analyse(side, x);
    for (ComponentId y : tree.graph(o).component_ids()) {
      const auto [yleaf, ygroup, yneighbours] = analyse(o, y);
      if (yleaf == leaf && yneighbours == neighbours) found.insert(y);
    }
  }
  std::vector<ComponentId> result;
  for (ComponentId slot_order : tree.graph(o).component_ids())
    if (found.count(slot_order)) result.push_back(slot_order);
  return result;
}

std::set<std::pair<std::set<std::string>, std::set<std::string>>> pair_names(const ConstraintTree& tree,
                                                                             const CommonGraph& graph) {
  std::set<std::pair<std::set<std::string>, std::set<std::string>>> pairs;
  for (const ComponentPair& n : graph.nodes)
    pairs.insert({names_of(tree, Side::kSource, n.source), names_of(tree, Side::kTarget, n.target)});
  return pairs;
}

void expect_valid_correspondence(const ConstraintTree& tree, const CommonGraph& graph, const std::string& context) {
  SCOPED_TRACE(context);
  const ConnectivityGraph* g[2] = {&tree.graph(Side::kSource), &tree.graph(Side::kTarget)};
  // Every component exactly once; node shapes.
  std::map<ComponentId, int> node_of[2];
  for (std::size_t n = 0; n < graph.nodes.size(); ++n) {
    const ComponentPair& node = graph.nodes[n];
    EXPECT_FALSE(node.source.empty() && node.target.empty()) << "node " << n << " pairs null with null";
    if (!node.source.empty() && !node.target.empty()) {
      EXPECT_TRUE(node.source.size() == 1 && node.target.size() == 1) << "node " << n << " pairs groups";
    }
    for (int k = 0; k < 2; ++k)
      for (ComponentId id : k == 0 ? node.source : node.target) {
        EXPECT_TRUE(g[k]->has_component(id));
        EXPECT_TRUE(node_of[k].emplace(id, static_cast<int>(n)).second) << "component " << id << " twice";
      }
  }
  for (int k = 0; k < 2; ++k)
    EXPECT_EQ(node_of[k].size(), static_cast<std::size_t>(g[k]->component_count())) << "a component is missing";

  const std::vector<ConstraintId> active = tree.active_constraints();
  // Component pairs respect every constraint.
  for (const ComponentPair& node : graph.nodes) {
    if (node.null()) continue;
    const ComponentId x = node.source[0], y = node.target[0];
    EXPECT_TRUE(tree.permissible(x, y)) << name_of(tree, Side::kSource, x) << "-" << name_of(tree, Side::kTarget, y);
    for (ConstraintId c : active) {
      const Constraint& k = tree.record(c).constraint;
      EXPECT_EQ(in_group(k.source, x), in_group(k.target, y)) << "pair violates constraint " << c;
    }
  }
  // Every connection exactly once; connection pairs respect every constraint; G_st is a graph.
  std::set<ConnectionId> seen[2];
  for (const CommonGraph::Edge& edge : graph.edges) {
    const ConnectionPair& p = edge.connections;
    EXPECT_TRUE(p.source || p.target) << "an edge pairs two null connections";
    std::array<int, 2> ends_nodes[2];
    for (int k = 0; k < 2; ++k) {
      const auto& id = k == 0 ? p.source : p.target;
      if (!id) continue;
      EXPECT_TRUE(seen[k].insert(*id).second) << "connection " << *id << " twice";
      const Connection& c = g[k]->connection(*id);
      ends_nodes[k] = {node_of[k].at(c.ends[0]), node_of[k].at(c.ends[1])};
    }
    const int first = p.source ? 0 : 1;
    EXPECT_EQ(edge.nodes, ends_nodes[first]) << "edge not incident to its connection's end nodes";
    if (p.source && p.target) {
      EXPECT_TRUE(tree.permissible_connections(*p.source, *p.target)) << *p.source << "-" << *p.target;
      for (ConstraintId c : active) {
        const Constraint& k = tree.record(c).constraint;
        const Connection& e = g[0]->connection(*p.source);
        const Connection& f = g[1]->connection(*p.target);
        const bool in_e = in_group(k.source, e.ends[0]) || in_group(k.source, e.ends[1]);
        const bool in_f = in_group(k.target, f.ends[0]) || in_group(k.target, f.ends[1]);
        EXPECT_EQ(in_e, in_f) << "connection pair violates constraint " << c;
      }
      std::array<int, 2> a = ends_nodes[0], b = ends_nodes[1];
      std::sort(a.begin(), a.end());
      std::sort(b.begin(), b.end());
      EXPECT_EQ(a, b) << "connection pair " << *p.source << "-" << *p.target << " joins different nodes";
      EXPECT_NE(a[0], a[1]) << "a non-null edge is a loop";
      EXPECT_FALSE(graph.nodes[a[0]].null() || graph.nodes[a[1]].null()) << "a non-null edge at a null node";
    }
  }
  for (int k = 0; k < 2; ++k)
    EXPECT_EQ(seen[k].size(), static_cast<std::size_t>(g[k]->connection_count())) << "a connection is missing";

  // Heuristic 2: no two adjacent components of one mesh in different null nodes, and each null
  // node's components are connected.
  for (int k = 0; k < 2; ++k) {
    for (const ConnectionId& e : g[k]->connection_ids()) {
      const Connection& c = g[k]->connection(e);
      const int a = node_of[k].at(c.ends[0]), b = node_of[k].at(c.ends[1]);
      if (graph.nodes[a].null() && graph.nodes[b].null()) {
        EXPECT_EQ(a, b) << "adjacent null components not merged";
      }
    }
  }
  for (const ComponentPair& node : graph.nodes) {
    if (!node.null()) continue;
    const int k = node.source.empty() ? 1 : 0;
    const auto& members = k == 0 ? node.source : node.target;
    std::set<ComponentId> reached{members[0]};
    std::vector<ComponentId> todo{members[0]};
    while (!todo.empty()) {
      const ComponentId x = todo.back();
      todo.pop_back();
      for (const ConnectionId& e : g[k]->connections_of(x)) {
        const Connection& c = g[k]->connection(e);
        const ComponentId y = c.ends[0] == x ? c.ends[1] : c.ends[0];
        if (in_group(members, y) && reached.insert(y).second) todo.push_back(y);
      }
    }
    EXPECT_EQ(reached.size(), members.size()) << "a null node's components are not connected";
  }

  // A leaf of the user's tree holding exactly one component of each mesh keeps them paired.
  for (LeafId leaf : tree.leaves()) {
    const LeafContents c = tree.leaf_contents(leaf);
    if (c.components[0].size() == 1 && c.components[1].size() == 1) {
      const int n = node_of[0].at(c.components[0][0]);
      EXPECT_EQ(node_of[1].at(c.components[1][0]), n) << "an implied pair was broken";
    }
  }

  // Deterministic: again, and on a copy.
  const ConstraintTree copy = tree;
  const CommonGraph again = complete_correspondence(copy);
  EXPECT_EQ(correspondence_json(tree, again), correspondence_json(tree, graph)) << "not deterministic";
}

}  // namespace mm::test
