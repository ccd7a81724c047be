#include "core/global/graph.h"

#include <algorithm>

#include "core/base/error.h"

namespace mm::global {


int ConnectivityGraph::new_component_slot(ComponentId id, std::string name, std::optional<Eigen::Vector3d> position) {
  const int slot = static_cast<int>(components_.size());
  components_.push_back(Component{id, name, position});
  alive_components_.push_back(1);
  incident_.emplace_back();
  component_slot_.emplace(id, slot);
  name_slot_.emplace(std::move(name), slot);
  next_id_ = std::max(next_id_, id + 1);
  return slot;
}

void ConnectivityGraph::move_connection_end(int connection_slot, int from_slot, int to_slot) {
  auto& ends = connection_ends_[connection_slot];
  const int which = ends[0] == from_slot ? 0 : 1;
  MM_ASSERT(ends[which] == from_slot, "connection '", connections_[connection_slot].id, "' is not incident to slot ",
            from_slot);
  MM_ASSERT(ends[1 - which] != to_slot, "moving connection '", connections_[connection_slot].id,
            "' would make it a loop");
  auto& old_list = incident_[from_slot];
  old_list.erase(std::find(old_list.begin(), old_list.end(), connection_slot));
  auto& new_list = incident_[to_slot];
  new_list.insert(std::lower_bound(new_list.begin(), new_list.end(), connection_slot), connection_slot);
  ends[which] = to_slot;
  connections_[connection_slot].ends[which] = components_[to_slot].id;
}

void ConnectivityGraph::add_component(ComponentId id, std::string name, std::optional<Eigen::Vector3d> position) {
  if (name.empty()) throw Error(cat("component ", id, " has an empty name; give every component a name"));
  if (component_slot_.count(id))
    throw Error(cat("component id ", id, " is used twice (by '", component(id).name, "' and '", name,
                    "'); component ids must be unique within a mesh"));
  if (name_slot_.count(name))
    throw Error(cat("component name '", name, "' is used twice; component names must be unique within a mesh"));
  new_component_slot(id, std::move(name), position);
}

void ConnectivityGraph::add_connection(ConnectionId id, ComponentId a, ComponentId b,
                                       std::optional<Eigen::Vector3d> position) {
  if (id.empty()) throw Error("a connection has an empty id; give every connection an id");
  if (connection_slot_.count(id))
    throw Error(cat("connection id '", id, "' is used twice; connection ids must be unique within a mesh"));
  if (!has_component(a) || !has_component(b))
    throw Error(cat("connection '", id, "' names the unknown component id ", has_component(a) ? b : a));
  if (a == b)
    throw Error(cat("connection '", id, "' joins component '", component(a).name,
                    "' to itself; a connection needs two distinct components"));
  const int slot = static_cast<int>(connections_.size());
  const int sa = component_slot_.at(a), sb = component_slot_.at(b);
  connections_.push_back(Connection{id, {a, b}, position});
  alive_connections_.push_back(1);
  connection_ends_.push_back({sa, sb});
  incident_[sa].push_back(slot);  // slots only grow, so the lists stay sorted
  incident_[sb].push_back(slot);
  connection_slot_.emplace(std::move(id), slot);
}

void ConnectivityGraph::validate_split(ComponentId c, const std::array<SplitPart, 2>& parts,
                                       const ConnectionId& new_connection) const {
  const Component& split = component(c);
  if (parts[0].id == parts[1].id)
    throw Error(cat("splitting '", split.name, "': both parts have the id ", parts[0].id, "; give them distinct ids"));
  if (parts[0].name == parts[1].name)
    throw Error(
        cat("splitting '", split.name, "': both parts are named '", parts[0].name, "'; give them distinct names"));
  for (const SplitPart& part : parts) {
    if (part.name.empty()) throw Error(cat("splitting '", split.name, "': a part has an empty name"));
    if (part.id != c && has_component(part.id))
      throw Error(cat("splitting '", split.name, "': the part id ", part.id, " is already used by '",
                      component(part.id).name, "'"));
    auto named = find_component(part.name);
    if (named && *named != c)
      throw Error(
          cat("splitting '", split.name, "': the part name '", part.name, "' is already used by another component"));
  }
  if (new_connection.empty()) throw Error(cat("splitting '", split.name, "': the new connection needs an id"));
  if (has_connection(new_connection))
    throw Error(cat("splitting '", split.name, "': the new connection id '", new_connection, "' is already used"));
  const std::vector<ConnectionId> own = connections_of(c);
  std::unordered_map<ConnectionId, int> assigned;
  for (int p = 0; p < 2; ++p)
    for (const ConnectionId& e : parts[p].connections) {
      if (std::find(own.begin(), own.end(), e) == own.end())
        throw Error(cat("splitting '", split.name, "': part '", parts[p].name, "' lists connection '", e,
                        "', which is not a connection of '", split.name, "'"));
      if (!assigned.emplace(e, p).second)
        throw Error(cat("splitting '", split.name, "': connection '", e,
                        "' is listed more than once; give each connection to exactly one part"));
    }
  for (const ConnectionId& e : own)
    if (!assigned.count(e))
      throw Error(cat("splitting '", split.name, "': connection '", e,
                      "' is given to neither part; give each connection to exactly one part"));
}

void ConnectivityGraph::split_component(ComponentId c, const std::array<SplitPart, 2>& parts,
                                        const ConnectionId& new_connection) {
  validate_split(c, parts, new_connection);
  const int old_slot = component_slot(c);
  // Free the id and name of c first: a part may take them over.
  name_slot_.erase(components_[old_slot].name);
  component_slot_.erase(c);
  std::array<int, 2> part_slot{};
  for (int p = 0; p < 2; ++p) part_slot[p] = new_component_slot(parts[p].id, parts[p].name, parts[p].position);
  for (int p = 0; p < 2; ++p)
    for (const ConnectionId& e : parts[p].connections)
      move_connection_end(connection_slot_.at(e), old_slot, part_slot[p]);
  MM_ASSERT(incident_[old_slot].empty(), "split left connections on '", components_[old_slot].name, "'");
  alive_components_[old_slot] = 0;
  add_connection(new_connection, parts[0].id, parts[1].id);
}

void ConnectivityGraph::validate_merge(ComponentId a, ComponentId b, ComponentId merged_id,
                                       const std::string& merged_name) const {
  const Component& ca = component(a);
  const Component& cb = component(b);
  if (a == b) throw Error(cat("cannot merge '", ca.name, "' with itself; name two different components"));
  if (!adjacent(a, b))
    throw Error(cat("cannot merge '", ca.name, "' and '", cb.name,
                    "': they are not adjacent (no connection joins them); only connected components can be merged"));
  if (merged_name.empty()) throw Error(cat("merging '", ca.name, "' and '", cb.name, "': the result needs a name"));
  if (merged_id != a && merged_id != b && has_component(merged_id))
    throw Error(cat("merging '", ca.name, "' and '", cb.name, "': the id ", merged_id, " is already used by '",
                    component(merged_id).name, "'"));
  auto named = find_component(merged_name);
  if (named && *named != a && *named != b)
    throw Error(cat("merging '", ca.name, "' and '", cb.name, "': the name '", merged_name,
                    "' is already used by another component"));
}

std::vector<ConnectionId> ConnectivityGraph::merge_components(ComponentId a, ComponentId b, ComponentId merged_id,
                                                              const std::string& merged_name,
                                                              std::optional<Eigen::Vector3d> position) {
  validate_merge(a, b, merged_id, merged_name);
  std::vector<ConnectionId> removed = connections_between(a, b);
  for (const ConnectionId& e : removed) {
    const int slot = connection_slot_.at(e);
    for (int end : connection_ends_[slot]) {
      auto& list = incident_[end];
      list.erase(std::find(list.begin(), list.end(), slot));
    }
    alive_connections_[slot] = 0;
    connection_slot_.erase(e);
  }
  const int sa = component_slot(a), sb = component_slot(b);
  for (int s : {sa, sb}) {
    name_slot_.erase(components_[s].name);
    component_slot_.erase(components_[s].id);
  }
  const int merged = new_component_slot(merged_id, merged_name, position);
  for (int s : {sa, sb}) {
    const std::vector<int> incident = incident_[s];
    for (int e : incident) move_connection_end(e, s, merged);
    alive_components_[s] = 0;
  }
  return removed;
}

void ConnectivityGraph::set_position(ComponentId id, std::optional<Eigen::Vector3d> position) {
  components_[component_slot(id)].position = position;
}

const Component& ConnectivityGraph::component(ComponentId id) const {
  auto it = component_slot_.find(id);
  if (it == component_slot_.end()) throw Error(cat("there is no component with id ", id));
  return components_[it->second];
}

const Connection& ConnectivityGraph::connection(const ConnectionId& id) const {
  auto it = connection_slot_.find(id);
  if (it == connection_slot_.end()) throw Error(cat("there is no connection with id '", id, "'"));
  return connections_[it->second];
}

std::optional<ComponentId> ConnectivityGraph::find_component(const std::string& name) const {
  auto it = name_slot_.find(name);
  if (it == name_slot_.end()) return std::nullopt;
  return components_[it->second].id;
}

std::vector<ComponentId> ConnectivityGraph::component_ids() const {
  std::vector<ComponentId> ids;
  ids.reserve(component_slot_.size());
  for (std::size_t s = 0; s < components_.size(); ++s)
    if (alive_components_[s]) ids.push_back(components_[s].id);
  return ids;
}

std::vector<ConnectionId> ConnectivityGraph::connection_ids() const {
  std::vector<ConnectionId> ids;
  ids.reserve(connection_slot_.size());
  for (std::size_t s = 0; s < connections_.size(); ++s)
    if (alive_connections_[s]) ids.push_back(connections_[s].id);
  return ids;
}

std::vector<ConnectionId> ConnectivityGraph::connections_of(ComponentId id) const {
  std::vector<ConnectionId> ids;
  for (int e : incident_[component_slot(id)]) ids.push_back(connections_[e].id);
  return ids;
}

std::vector<ConnectionId> ConnectivityGraph::connections_between(ComponentId a, ComponentId b) const {
  std::vector<ConnectionId> ids;
  const int sa = component_slot(a), sb = component_slot(b);
  for (int e : incident_[sa]) {
    const auto& ends = connection_ends_[e];
    if ((ends[0] == sa && ends[1] == sb) || (ends[0] == sb && ends[1] == sa)) ids.push_back(connections_[e].id);
  }
  return ids;
}

bool ConnectivityGraph::adjacent(ComponentId a, ComponentId b) const {
  return !connections_between(a, b).empty();
}

int ConnectivityGraph::component_slot(ComponentId id) const {
  auto it = component_slot_.find(id);
  MM_ASSERT(it != component_slot_.end(), "no component with id ", id);
  return it->second;
}

int ConnectivityGraph::connection_slot(const ConnectionId& id) const {
  auto it = connection_slot_.find(id);
  MM_ASSERT(it != connection_slot_.end(), "no connection with id '", id, "'");
  return it->second;
}

}  // namespace mm::global
