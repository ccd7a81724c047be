// Test fixtures for the skeleton and interpolation tests: decomposed meshes built in memory,
// transformed copies with the same connectivity, G_st by pairing equal names, and the meta-mesh of
// two meshes that share their connectivity (a mesh morphed into a moved copy of itself needs no
// overlay: every vertex is its own correspondent).
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/decomposition/decomposition.h"
#include "core/global/constraint_tree.h"
#include "core/global/correspondence.h"
#include "core/mesh/load.h"
#include "core/mesh/shapes.h"
#include "core/param/meta_mesh.h"
#include "core/project/pipeline.h"

namespace mm::test {

inline std::shared_ptr<TriMesh> mesh_from_obj(const std::string& obj) {
  return load_mesh_from_memory(obj, MeshFormat::kObj, "fixture").mesh;
}

// Components by the z of each face's centroid: faces with centroid z below cuts[0] are names[0],
// between cuts[0] and cuts[1] names[1], and so on.
inline Decomposition decompose_by_z(std::shared_ptr<TriMesh> mesh, const std::vector<double>& cuts,
                                    const std::vector<std::string>& names) {
  std::vector<int> labels;
  for (auto f : mesh->faces()) {
    const double z = face_centroid(*mesh, f).z();
    int k = 0;
    while (k < static_cast<int>(cuts.size()) && z > cuts[k]) ++k;
    labels.push_back(k);
  }
  return Decomposition(mesh, labels, names);
}

inline std::shared_ptr<TriMesh> transformed(const TriMesh& mesh, const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& map) {
  auto copy = std::make_shared<TriMesh>(mesh);
  for (auto v : copy->vertices()) copy->set_point(v, to_om(map(to_eigen(copy->point(v)))));
  return copy;
}

// The same components (names and faces) on a copy of the mesh with other positions.
inline Decomposition same_labels(const Decomposition& d, std::shared_ptr<TriMesh> mesh) {
  std::vector<std::string> names;
  std::map<ComponentId, int> index;
  for (const auto& c : d.components()) {
    index[c.id] = static_cast<int>(names.size());
    names.push_back(c.name);
  }
  std::vector<int> labels;
  for (ComponentId id : d.face_labels()) labels.push_back(index[id]);
  return Decomposition(mesh, labels, names);
}

// G_st with every component paired to the component of the same name (the others deduced).
inline global::CommonGraph pair_by_name(const Decomposition& s, const Decomposition& t) {
  global::ConstraintTree tree(connectivity_graph(s), connectivity_graph(t));
  for (const auto& c : s.components()) {
    if (const auto* other = t.find(c.name)) tree.constrain(global::Constraint{{c.id}, {other->id}});
  }
  return global::complete_correspondence(tree);
}

// G_st from explicit constraints by names.
inline global::CommonGraph correspond(const Decomposition& s, const Decomposition& t,
                                      const std::vector<std::pair<std::vector<std::string>, std::vector<std::string>>>& pairs) {
  global::ConstraintTree tree(connectivity_graph(s), connectivity_graph(t));
  for (const auto& [a, b] : pairs) {
    global::Constraint c;
    for (const auto& n : a) c.source.push_back(s.require(n).id);
    for (const auto& n : b) c.target.push_back(t.require(n).id);
    std::sort(c.source.begin(), c.source.end());
    std::sort(c.target.begin(), c.target.end());
    tree.constrain(c);
  }
  return global::complete_correspondence(tree);
}

// The meta-mesh of two decompositions of meshes with the same connectivity, paired in `graph`.
inline MetaMesh same_connectivity_meta_mesh(const Decomposition& s, const Decomposition& t, const global::CommonGraph& graph) {
  MetaMesh m;
  m.mesh = s.mesh();
  const size_t n = m.mesh.n_vertices();
  for (size_t v = 0; v < n; ++v) {
    m.source_position.push_back(to_eigen(s.mesh().point(s.mesh().vertex_handle(static_cast<int>(v)))));
    m.target_position.push_back(to_eigen(t.mesh().point(t.mesh().vertex_handle(static_cast<int>(v)))));
    m.origin.push_back(MetaVertexOrigin::kBothVertices);
    m.source_vertex.push_back(static_cast<int>(v));
    m.target_vertex.push_back(static_cast<int>(v));
    m.on_feature.push_back(0);
  }
  std::map<ComponentId, int> node_of;
  for (size_t i = 0; i < graph.nodes.size(); ++i)
    for (ComponentId c : graph.nodes[i].source) node_of[c] = static_cast<int>(i);
  for (auto f : s.mesh().faces()) m.face_component.push_back(node_of.at(s.component_of(f)));
  return m;
}

// A tube along z: radius `r`, from z = -h/2 to h/2, in three components bottom / middle / top.
inline Decomposition tube(int stacks = 30, int segments = 16, double r = 0.3, double h = 3.0,
                          std::vector<double> cuts = {-0.5, 0.5}) {
  return decompose_by_z(mesh_from_obj(cylinder_obj(stacks, segments, r, h)), cuts, {"bottom", "middle", "top"});
}

// Bends a point of the z-axis tube: above z = z0 the tube turns about the x axis (toward -y) by
// `angle` in total, spread along an arc of length `arc` (a smooth elbow), straight again beyond it.
inline Eigen::Vector3d bend(const Eigen::Vector3d& p, double z0, double arc, double angle) {
  if (p.z() <= z0) return p;
  const double radius = arc / angle;  // of the elbow's centre line
  const double s = std::min(p.z() - z0, arc);
  const double a = angle * s / arc;
  // Frame along the bent centre line: the line turns in the y-z plane toward -y.
  const Eigen::Vector3d centre(0, -radius * (1 - std::cos(a)), z0 + radius * std::sin(a));
  const Eigen::Vector3d tangent(0, -std::sin(a), std::cos(a)), normal(0, std::cos(a), std::sin(a));
  const double beyond = p.z() - z0 - s;
  return centre + beyond * tangent + p.x() * Eigen::Vector3d::UnitX() + p.y() * normal;
}

}  // namespace mm::test
