// Helpers shared by the local-correspondence tests: documents, vertex lookups by component, and
// views of a local stage by component names.
#pragma once

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "core/base/error.h"
#include "core/local/correspondence.h"
#include "core/project/commands.h"
#include "tests/support.h"

namespace mm::test {

// A shipped demo with its user feature pairs replaced by `features`.
inline Document demo_with(const std::string& project, std::vector<FeaturePairSpec> features) {
  Project p = read_project_file(asset(project));
  p.features = std::move(features);
  return Document::from_project(std::move(p), asset(""), project);
}

inline local::LocalStage stage_of(const Document& doc) {
  return local::compute_local(doc, compute_global(doc));
}

inline ComponentId component(const Document& doc, Side side, const std::string& name) {
  return doc.model(side).decomposition.require(name).id;
}

// The component pair whose source components include `source_name`.
inline const local::PairFeatures& pair_named(const Document& doc, const local::LocalStage& stage,
                                             const std::string& source_name) {
  const ComponentId id = component(doc, Side::kSource, source_name);
  for (const auto& p : stage.pairs)
    if (!p.source_components.empty() && p.source_components.front() == id) return p;
  throw Error("no pair for " + source_name);
}

// 0-based file indices of a path.
inline std::vector<int> indices(const Document& doc, Side side, const std::vector<VertexHandle>& path) {
  std::vector<int> out;
  for (auto v : path) out.push_back(file_index(doc.model(side).decomposition.mesh(), v));
  return out;
}
inline std::set<int> index_set(const Document& doc, Side side, const std::vector<VertexHandle>& path) {
  const auto v = indices(doc, side, path);
  return {v.begin(), v.end()};
}

// File indices of the vertices of the boundary loop of component `a` towards component `b`.
inline std::set<int> boundary_between(const Document& doc, Side side, const std::string& a, const std::string& b) {
  const auto& dec = doc.model(side).decomposition;
  const ComponentId ia = dec.require(a).id, ib = dec.require(b).id;
  std::set<int> out;
  for (const auto* c : dec.connections_between(ia, ib))
    for (auto h : c->halfedges) out.insert(file_index(dec.mesh(), dec.mesh().from_vertex_handle(h)));
  return out;
}

// A vertex all of whose faces are in component `name` (file index), the `skip`-th one found.
inline int interior_vertex(const Document& doc, Side side, const std::string& name, int skip = 0) {
  const auto& dec = doc.model(side).decomposition;
  const ComponentId id = dec.require(name).id;
  for (auto v : dec.mesh().vertices()) {
    bool all = true;
    for (auto f : dec.mesh().vf_range(v)) all &= dec.component_of(f) == id;
    if (all && skip-- == 0) return file_index(dec.mesh(), v);
  }
  throw Error("no interior vertex in " + name);
}

inline const local::FeaturePair* find_rule(const local::PairFeatures& p, local::Rule rule) {
  for (const auto& fp : p.pairs)
    if (fp.rule == rule) return &fp;
  return nullptr;
}
inline int count_rule(const local::PairFeatures& p, local::Rule rule) {
  return static_cast<int>(
      std::count_if(p.pairs.begin(), p.pairs.end(), [&](const auto& fp) { return fp.rule == rule; }));
}

}  // namespace mm::test
