#include "core/project/report.h"

namespace mm {

nlohmann::json mesh_report(const MeshModel& model) {
  using nlohmann::json;
  const auto& mesh = *model.loaded.mesh;
  const auto& d = model.decomposition;
  // The validated mesh's topology as the loader found it (a hand-built LoadedMesh has none).
  const auto topo = model.loaded.topology.faces == static_cast<int>(mesh.n_faces()) &&
                            model.loaded.topology.vertices == static_cast<int>(mesh.n_vertices())
                        ? model.loaded.topology
                        : topology_summary(mesh);
  json j;
  j["file"] = model.loaded.display_name;
  j["vertices"] = mesh.n_vertices();
  j["triangles"] = mesh.n_faces();
  j["genus"] = topo.genus;
  j["closed"] = topo.closed();
  j["boundaries"] = topo.boundary_loops;
  json repairs = json::array();
  for (const auto& r : model.loaded.repairs) repairs.push_back({{"kind", r.kind}, {"count", r.count}, {"message", r.message}});
  j["repairs"] = repairs;
  j["notes"] = model.loaded.notes;
  if (!model.placement.is_identity()) j["placement"] = placement_to_json(model.placement);
  json components = json::array();
  const auto stats = d.all_stats();
  for (size_t i = 0; i < d.components().size(); ++i) {
    const auto& c = d.components()[i];
    const auto& s = stats[i];
    components.push_back({{"name", c.name},
                          {"triangles", s.triangles},
                          {"boundaries", s.boundaries},
                          {"genus", s.genus},
                          {"area", s.area},
                          {"centroid", {s.centroid.x(), s.centroid.y(), s.centroid.z()}}});
  }
  j["components"] = components;
  json connections = json::array();
  for (const auto& c : d.connections())
    connections.push_back({{"id", c.index},
                           {"components", {d.find(c.a)->name, d.find(c.b)->name}},
                           {"edges", c.halfedges.size()},
                           {"closed", c.closed}});
  j["connections"] = connections;
  j["problems"] = d.problems(stats);
  return j;
}

}  // namespace mm
