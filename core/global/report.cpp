#include "core/global/report.h"

namespace mm::global {

namespace {

nlohmann::ordered_json names(const ConnectivityGraph& g, const std::vector<ComponentId>& ids) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (ComponentId id : ids) list.push_back(g.component(id).name);
  return list;
}

}  // namespace

nlohmann::ordered_json constraint_json(const ConstraintTree& tree, const Constraint& constraint) {
  return {{"source", names(tree.graph(Side::kSource), constraint.source)},
          {"target", names(tree.graph(Side::kTarget), constraint.target)}};
}

nlohmann::ordered_json constraints_json(const ConstraintTree& tree) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (ConstraintId id : tree.active_constraints()) list.push_back(constraint_json(tree, tree.record(id).constraint));
  return list;
}

nlohmann::ordered_json removed_constraint_json(const RemovedConstraint& removed) {
  return {{"source", removed.names[0]}, {"target", removed.names[1]}, {"reason", removed.reason}};
}

nlohmann::ordered_json leaves_json(const ConstraintTree& tree) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (LeafId leaf : tree.leaves()) {
    const LeafContents c = tree.leaf_contents(leaf);
    list.push_back({{"source", names(tree.graph(Side::kSource), c.components[0])},
                    {"target", names(tree.graph(Side::kTarget), c.components[1])},
                    {"source_connections", c.connections[0]},
                    {"target_connections", c.connections[1]}});
  }
  return list;
}

nlohmann::ordered_json candidates_json(const ConstraintTree& tree, Side side, const std::vector<ComponentId>& selection,
                                       const std::vector<ComponentId>& found) {
  return {{"mesh", side_name(side)},
          {"components", names(tree.graph(side), selection)},
          {"candidates", names(tree.graph(opposite(side)), found)}};
}

nlohmann::ordered_json correspondence_json(const ConstraintTree& tree, const CommonGraph& graph) {
  nlohmann::ordered_json components = nlohmann::ordered_json::array();
  for (const ComponentPair& node : graph.nodes)
    components.push_back({{"source", names(tree.graph(Side::kSource), node.source)},
                          {"target", names(tree.graph(Side::kTarget), node.target)}});
  nlohmann::ordered_json connections = nlohmann::ordered_json::array();
  for (const CommonGraph::Edge& edge : graph.edges) {
    const ConnectionPair& p = edge.connections;
    connections.push_back({{"source", p.source ? nlohmann::ordered_json(*p.source) : nlohmann::ordered_json(nullptr)},
                           {"target", p.target ? nlohmann::ordered_json(*p.target) : nlohmann::ordered_json(nullptr)}});
  }
  return {{"components", std::move(components)}, {"connections", std::move(connections)}};
}

}  // namespace mm::global
