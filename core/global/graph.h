// Abstract connectivity graph of one mesh's component decomposition (thesis 3.2, 4.1.2).
//
// A node is a component (a stable integer id chosen by the caller and a unique, user-visible name);
// an edge is a connection (a string id unique within the mesh, and two distinct end components).
// Two components may share several connections (e.g. a handle attached to a body at two places).
// Optional positions (component centroids, connection boundary centroids) in the caller's aligned
// frame serve only to break ties in the complete correspondence (docs/global.md).
//
// Internally each component and connection has a dense "slot" (its insertion index). Slots are never
// reused, so a slot stays valid for the lifetime of the graph even after the element is removed;
// the core/global algorithms work on slots, callers on ids.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/base/side.h"

namespace mm::global {

using ComponentId = int;
using ConnectionId = std::string;

struct Component {
  ComponentId id = 0;
  std::string name;
  std::optional<Eigen::Vector3d> position;  // centroid in the aligned frame, or none
};

struct Connection {
  ConnectionId id;
  std::array<ComponentId, 2> ends{};        // two distinct components
  std::optional<Eigen::Vector3d> position;  // boundary centroid in the aligned frame, or none
};

class ConnectivityGraph {
 public:
  ConnectivityGraph() = default;

  // Adds a component. Throws mm::Error if the id or the name is already used or the name is empty.
  void add_component(ComponentId id, std::string name, std::optional<Eigen::Vector3d> position = {});
  // Adds a connection between two distinct existing components. Throws mm::Error if the id is
  // empty or used, an end is unknown, or both ends are the same component.
  void add_connection(ConnectionId id, ComponentId a, ComponentId b, std::optional<Eigen::Vector3d> position = {});

  // One of the two parts of a split (4.1.4.2). `id` and `name` must be unused in the graph or be
  // those of the component being split; `connections` lists the connections of the split component
  // that this part keeps (each of them goes to exactly one part).
  struct SplitPart {
    ComponentId id = 0;
    std::string name;
    std::vector<ConnectionId> connections;
    std::optional<Eigen::Vector3d> position;
  };

  // Throws mm::Error (naming the problem) unless split_component(c, parts, new_connection) is valid.
  void validate_split(ComponentId c, const std::array<SplitPart, 2>& parts, const ConnectionId& new_connection) const;
  // Replaces component c by the two parts, joined by a new connection `new_connection`; every
  // connection of c moves to the part that lists it. Validates first (graph unchanged on error).
  void split_component(ComponentId c, const std::array<SplitPart, 2>& parts, const ConnectionId& new_connection);

  // Throws mm::Error unless merge_components(a, b, merged_id, merged_name) is valid: a and b exist,
  // differ and are adjacent; merged_id and merged_name are unused or belong to a or b.
  void validate_merge(ComponentId a, ComponentId b, ComponentId merged_id, const std::string& merged_name) const;
  // Replaces the adjacent components a and b by one component; the connections between a and b are
  // removed (their ids are returned, in slot order) and the merged component inherits the others.
  // Validates first (graph unchanged on error).
  std::vector<ConnectionId> merge_components(ComponentId a, ComponentId b, ComponentId merged_id,
                                             const std::string& merged_name,
                                             std::optional<Eigen::Vector3d> position = {});
  void set_position(ComponentId id, std::optional<Eigen::Vector3d> position);

  bool has_component(ComponentId id) const { return component_slot_.count(id) != 0; }
  bool has_connection(const ConnectionId& id) const { return connection_slot_.count(id) != 0; }
  // Throw mm::Error if unknown.
  const Component& component(ComponentId id) const;
  const Connection& connection(const ConnectionId& id) const;
  std::optional<ComponentId> find_component(const std::string& name) const;
  // The smallest id greater than every id ever used in this graph.
  ComponentId unused_component_id() const { return next_id_; }

  // Live components in slot (insertion) order.
  std::vector<ComponentId> component_ids() const;
  // Live connections in slot (insertion) order.
  std::vector<ConnectionId> connection_ids() const;
  int component_count() const { return static_cast<int>(component_slot_.size()); }
  int connection_count() const { return static_cast<int>(connection_slot_.size()); }
  // Connections incident to a component, in slot order.
  std::vector<ConnectionId> connections_of(ComponentId id) const;
  // Connections joining a and b (either orientation), in slot order.
  std::vector<ConnectionId> connections_between(ComponentId a, ComponentId b) const;
  bool adjacent(ComponentId a, ComponentId b) const;

  // ---- Slot-level access for the core/global algorithms. ----
  // Number of slots ever allocated (live or removed).
  int component_slots() const { return static_cast<int>(components_.size()); }
  int connection_slots() const { return static_cast<int>(connections_.size()); }
  bool component_alive(int slot) const { return alive_components_[slot]; }
  bool connection_alive(int slot) const { return alive_connections_[slot]; }
  const Component& component_at(int slot) const { return components_[slot]; }
  const Connection& connection_at(int slot) const { return connections_[slot]; }
  int component_slot(ComponentId id) const;  // MM_ASSERT if unknown
  int connection_slot(const ConnectionId& id) const;
  // End slots of a connection slot.
  const std::array<int, 2>& connection_end_slots(int slot) const { return connection_ends_[slot]; }
  // Connection slots incident to a component slot (live ones only, in slot order).
  const std::vector<int>& incident_slots(int component_slot) const { return incident_[component_slot]; }

 private:
  int new_component_slot(ComponentId id, std::string name, std::optional<Eigen::Vector3d> position);
  void move_connection_end(int connection_slot, int from_slot, int to_slot);

  std::vector<Component> components_;
  std::vector<char> alive_components_;
  std::vector<std::vector<int>> incident_;
  std::vector<Connection> connections_;
  std::vector<char> alive_connections_;
  std::vector<std::array<int, 2>> connection_ends_;
  std::unordered_map<ComponentId, int> component_slot_;
  std::unordered_map<std::string, int> name_slot_;
  std::unordered_map<ConnectionId, int> connection_slot_;
  ComponentId next_id_ = 0;
};

}  // namespace mm::global
