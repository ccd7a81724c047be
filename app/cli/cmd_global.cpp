// metamorph-cli global GRAPHS.json: global-level correspondence (thesis 4.1) on abstract
// connectivity graphs. Reads two graphs and a list of operations (constrain, undo, redo, merge,
// split, candidates), applies them in order and prints the constraints, the constraints removed by
// merges, the leaves of the constraint tree, the candidates asked for, and the complete
// correspondence (docs/global.md has the format; issue 3 is its contract).
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/cli/command.h"
#include "core/base/error.h"
#include "core/global/candidates.h"
#include "core/global/constraint_tree.h"
#include "core/global/correspondence.h"
#include "core/global/report.h"
#include "core/project/json_reader.h"

namespace mm::cli {

using namespace mm::global;
namespace {

using json = nlohmann::ordered_json;

const char* type_name(const json& j) {
  return j.type_name();
}

const json& field(const json& object, const char* key, const std::string& where) {
  auto it = object.find(key);
  if (it == object.end()) throw Error(cat(where, ": the field \"", key, "\" is missing"));
  return *it;
}

std::string string_field(const json& object, const char* key, const std::string& where) {
  const json& value = field(object, key, where);
  if (!value.is_string()) throw Error(cat(where, ": \"", key, "\" must be a string, not ", type_name(value)));
  return value.get<std::string>();
}

const json& array_field(const json& object, const char* key, const std::string& where) {
  const json& value = field(object, key, where);
  if (!value.is_array()) throw Error(cat(where, ": \"", key, "\" must be an array, not ", type_name(value)));
  return value;
}

void only_fields(const json& object, std::initializer_list<const char*> allowed, const std::string& where) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    bool known = false;
    for (const char* a : allowed) known |= it.key() == a;
    if (!known) {
      std::string list;
      for (const char* a : allowed) list += cat(list.empty() ? "" : ", ", "\"", a, "\"");
      throw Error(cat(where, ": unknown field \"", it.key(), "\" (expected ", list, ")"));
    }
  }
}

std::optional<Eigen::Vector3d> position_field(const json& object, const std::string& where) {
  auto it = object.find("position");
  if (it == object.end()) return std::nullopt;
  if (!it->is_array() || it->size() != 3 || !(*it)[0].is_number() || !(*it)[1].is_number() || !(*it)[2].is_number())
    throw Error(cat(where, ": \"position\" must be an array of three numbers"));
  return Eigen::Vector3d((*it)[0].get<double>(), (*it)[1].get<double>(), (*it)[2].get<double>());
}

// Connection ids are strings; whole numbers are accepted and written as their decimal text.
std::string connection_id(const json& value, const std::string& where) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_integer()) return std::to_string(value.get<long long>());
  throw Error(cat(where, ": a connection id must be a string, not ", type_name(value)));
}

ConnectivityGraph parse_graph(const json& doc, Side side) {
  const std::string where = side_name(side);
  const json& mesh = field(doc, side_name(side), "the input");
  if (!mesh.is_object()) throw Error(cat(where, ": must be an object with \"components\" and \"connections\""));
  only_fields(mesh, {"components", "connections"}, where);
  ConnectivityGraph g;
  const json& components = array_field(mesh, "components", where);
  for (std::size_t i = 0; i < components.size(); ++i) {
    const std::string at = cat(where, ".components[", i, "]");
    const json& c = components[i];
    std::string name;
    std::optional<Eigen::Vector3d> position;
    if (c.is_string()) {
      name = c.get<std::string>();
    } else if (c.is_object()) {
      only_fields(c, {"name", "position"}, at);
      name = string_field(c, "name", at);
      position = position_field(c, at);
    } else {
      throw Error(cat(at, ": a component is a name or {\"name\": ..., \"position\": [x, y, z]}"));
    }
    try {
      g.add_component(static_cast<ComponentId>(i), name, position);
    } catch (const Error& e) {
      throw Error(cat(at, ": ", e.what()));
    }
  }
  auto connections = mesh.find("connections");
  if (connections == mesh.end()) return g;
  if (!connections->is_array()) throw Error(cat(where, ": \"connections\" must be an array"));
  for (std::size_t i = 0; i < connections->size(); ++i) {
    const std::string at = cat(where, ".connections[", i, "]");
    const json& c = (*connections)[i];
    if (!c.is_object()) throw Error(cat(at, ": a connection is {\"id\": ..., \"components\": [a, b]}"));
    only_fields(c, {"id", "components", "position"}, at);
    const std::string id = connection_id(field(c, "id", at), at);
    const json& ends = array_field(c, "components", at);
    if (ends.size() != 2 || !ends[0].is_string() || !ends[1].is_string())
      throw Error(cat(at, ": \"components\" must name exactly two components"));
    std::array<ComponentId, 2> end_ids{};
    for (int k = 0; k < 2; ++k) {
      auto found = g.find_component(ends[k].get<std::string>());
      if (!found)
        throw Error(cat(at, ": connection '", id, "' names the unknown component '", ends[k].get<std::string>(), "'"));
      end_ids[k] = *found;
    }
    try {
      g.add_connection(id, end_ids[0], end_ids[1], position_field(c, at));
    } catch (const Error& e) {
      throw Error(cat(at, ": ", e.what()));
    }
  }
  return g;
}

Side mesh_field(const json& op, const std::string& where) {
  const std::string mesh = string_field(op, "mesh", where);
  if (mesh == "source") return Side::kSource;
  if (mesh == "target") return Side::kTarget;
  throw Error(cat(where, ": \"mesh\" must be \"source\" or \"target\", not \"", mesh, "\""));
}

ComponentId component_by_name(const ConstraintTree& tree, Side side, const json& name, const std::string& where) {
  if (!name.is_string()) throw Error(cat(where, ": component names must be strings, not ", type_name(name)));
  auto id = tree.graph(side).find_component(name.get<std::string>());
  if (!id) throw Error(cat(where, ": the ", side_name(side), " mesh has no component '", name.get<std::string>(), "'"));
  return *id;
}

// A non-empty group of distinct components named in `array`.
std::vector<ComponentId> group(const ConstraintTree& tree, Side side, const json& array, const std::string& where) {
  if (array.empty()) throw Error(cat(where, ": the ", side_name(side), " group is empty; name at least one component"));
  std::vector<ComponentId> ids;
  for (const json& name : array) {
    const ComponentId id = component_by_name(tree, side, name, where);
    if (std::find(ids.begin(), ids.end(), id) != ids.end())
      throw Error(cat(where, ": the ", side_name(side), " component '", name.get<std::string>(),
                      "' is listed twice; list each component once"));
    ids.push_back(id);
  }
  return ids;
}

std::string run_global(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(cat("cannot read '", path, "'; check that the file exists and is readable"));
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number too large for a double
    throw Error(json_error_text(e, path));
  } catch (const std::ios_base::failure&) {
    // libstdc++ throws from the stream buffer when read(2) fails, e.g. on a folder.
    throw Error(cat(path, ": cannot be read (", std::strerror(errno), "); give a JSON file"));
  }
  if (!doc.is_object())
    throw Error(cat(path, ": the input must be an object with \"source\", \"target\" and \"operations\""));
  try {
    only_fields(doc, {"source", "target", "operations"}, "the input");
    ConstraintTree tree(parse_graph(doc, Side::kSource), parse_graph(doc, Side::kTarget));
    json removed = json::array();
    json found = json::array();
    std::vector<ConstraintId> undone;  // for redo, most recent last
    json no_operations = json::array();
    auto ops_it = doc.find("operations");
    const json& operations = ops_it == doc.end() ? no_operations : *ops_it;
    if (!operations.is_array()) throw Error("the input: \"operations\" must be an array");
    for (std::size_t i = 0; i < operations.size(); ++i) {
      const json& op = operations[i];
      std::string where = cat("operations[", i, "]");
      if (!op.is_object()) throw Error(cat(where, ": an operation is an object with an \"op\" field"));
      const std::string kind = string_field(op, "op", where);
      where += cat(" (", kind, ")");
      if (kind == "constrain") {
        only_fields(op, {"op", "source", "target"}, where);
        const Constraint c{group(tree, Side::kSource, array_field(op, "source", where), where),
                           group(tree, Side::kTarget, array_field(op, "target", where), where)};
        const ConstraintCheck check = check_constraint(tree, c);
        if (!check.similar) std::cerr << "metamorph-cli: warning: " << where << ": " << check.warning << "\n";
        tree.constrain(c);
      } else if (kind == "undo") {
        only_fields(op, {"op", "constraint"}, where);
        const json& n = field(op, "constraint", where);
        const std::vector<ConstraintId> active = tree.active_constraints();
        if (!n.is_number_integer() || n.get<long long>() < 1 ||
            n.get<long long>() > static_cast<long long>(active.size()))
          throw Error(cat(where, ": \"constraint\" must be a number from 1 to ", active.size(),
                          " (the active constraints, in the order given), not ",
                          n.is_structured() ? std::string(type_name(n)) : n.dump()));
        const ConstraintId id = active[n.get<long long>() - 1];
        tree.undo(id);
        undone.push_back(id);
      } else if (kind == "redo") {
        only_fields(op, {"op"}, where);
        while (!undone.empty() && tree.record(undone.back()).state != ConstraintState::kUndone) undone.pop_back();
        if (undone.empty()) throw Error(cat(where, ": there is no undone constraint to redo"));
        tree.redo(undone.back());
        undone.pop_back();
      } else if (kind == "merge") {
        only_fields(op, {"op", "mesh", "components", "into"}, where);
        const Side side = mesh_field(op, where);
        const std::vector<ComponentId> parts = group(tree, side, array_field(op, "components", where), where);
        if (parts.size() < 2) throw Error(cat(where, ": name at least two components to merge"));
        const std::string into = string_field(op, "into", where);
        // Several components merge one by one, each into the result so far.
        ComponentId merged = parts[0];
        for (std::size_t k = 1; k < parts.size(); ++k) {
          const ComponentId id = tree.graph(side).unused_component_id();
          MergeReport report;
          try {
            report = tree.merge(side, merged, parts[k], id, into);
          } catch (const Error& e) {
            throw Error(cat(where, ": ", e.what()));
          }
          for (const RemovedConstraint& r : report.removed) removed.push_back(removed_constraint_json(r));
          merged = id;
        }
      } else if (kind == "split") {
        only_fields(op, {"op", "mesh", "component", "into", "new_connection"}, where);
        const Side side = mesh_field(op, where);
        const ComponentId c = component_by_name(tree, side, field(op, "component", where), where);
        const json& into = array_field(op, "into", where);
        if (into.size() != 2) throw Error(cat(where, ": \"into\" must list exactly two parts"));
        std::array<ConnectivityGraph::SplitPart, 2> parts;
        for (int k = 0; k < 2; ++k) {
          const std::string at = cat(where, ".into[", k, "]");
          if (!into[k].is_object()) throw Error(cat(at, ": a part is {\"name\": ..., \"connections\": [...]}"));
          only_fields(into[k], {"name", "connections", "position"}, at);
          parts[k].id = tree.graph(side).unused_component_id() + k;
          parts[k].name = string_field(into[k], "name", at);
          parts[k].position = position_field(into[k], at);
          for (const json& e : array_field(into[k], "connections", at))
            parts[k].connections.push_back(connection_id(e, at));
        }
        const std::string new_connection = connection_id(field(op, "new_connection", where), where);
        try {
          tree.split(side, c, parts, new_connection);
        } catch (const Error& e) {
          throw Error(cat(where, ": ", e.what()));
        }
      } else if (kind == "candidates") {
        only_fields(op, {"op", "mesh", "components"}, where);
        const Side side = mesh_field(op, where);
        const std::vector<ComponentId> selection = group(tree, side, array_field(op, "components", where), where);
        found.push_back(candidates_json(tree, side, selection, candidates(tree, side, selection)));
      } else {
        throw Error(cat(where, ": unknown operation; use constrain, undo, redo, merge, split or candidates"));
      }
    }
    const CommonGraph common = complete_correspondence(tree);
    const json out{{"constraints", constraints_json(tree)},
                   {"removed_constraints", std::move(removed)},
                   {"leaves", leaves_json(tree)},
                   {"candidates", std::move(found)},
                   {"correspondence", correspondence_json(tree, common)}};
    return out.dump(2) + "\n";
  } catch (const Error& e) {
    throw Error(cat(path, ": ", e.what()));
  }
}

void add_global_command(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "global",
      "Global-level correspondence on abstract connectivity graphs (thesis 4.1): constraints, flexible undo, "
      "merges and splits, candidates, and the complete correspondence. See docs/global.md for the JSON format.");
  sub->add_option("GRAPHS", *path, "JSON file with \"source\" and \"target\" graphs and \"operations\"")->required();
  sub->callback([path] { emit(run_global(*path)); });
}

static const Registration reg{"global", &add_global_command};

}  // namespace
}  // namespace mm::cli
