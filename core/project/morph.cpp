#include "core/project/morph.h"

#include <chrono>

#include "core/base/error.h"
#include "core/local/layout_input.h"

namespace mm {

namespace {
double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

MorphStage compute_morph(const Document& doc, const std::function<void(const std::string&, int, int)>& progress,
                         MetaMeshMode mode) {
  MorphStage stage;
  auto t = std::chrono::steady_clock::now();
  stage.global = compute_global(doc);
  stage.timings.global = ms_since(t);
  t = std::chrono::steady_clock::now();
  stage.local = local::compute_local(doc, stage.global);
  stage.timings.local = ms_since(t);
  for (const auto& node : stage.global.common.nodes) stage.node_names.push_back(local::node_name(doc, node));

  std::vector<PairJob> pairs;
  for (const auto& p : stage.local.pairs) pairs.push_back({p.node, local::to_layout_input(doc, p)});
  std::vector<NullJob> nulls;
  for (const auto& n : stage.local.nulls) {
    if (n.merged_into >= 0) continue;  // merged back into a neighbour: part of that pair's region
    NullJob job{n.node, n.side, {}, stage.node_names[n.node]};
    const auto& d = doc.model(n.side).decomposition;
    for (auto c : n.components) {
      const auto faces = d.faces_of(c);
      job.faces.insert(job.faces.end(), faces.begin(), faces.end());
    }
    nulls.push_back(std::move(job));
  }
  stage.result = build_meta_mesh(doc.model(Side::kSource).decomposition.mesh(), doc.model(Side::kTarget).decomposition.mesh(),
                                 pairs, nulls, [&](int done, int total) {
                                   if (progress) progress("meta-mesh", done, total);
                                 },
                                 mode);
  stage.timings.patches = stage.result.patches_ms;
  stage.timings.param = stage.result.param_ms;
  stage.timings.merge = stage.result.merge_ms;
  return stage;
}

nlohmann::ordered_json morph_report(const Document& doc, const MorphStage& stage, const MetaMeshCheck& check) {
  nlohmann::ordered_json j;
  j["meta_mesh"] = {{"vertices", check.vertices}, {"triangles", check.triangles}, {"closed", check.closed},
                    {"manifold", check.manifold}, {"genus", check.genus}};
  j["param"] = {{"flipped_triangles", stage.result.stats.flipped_triangles},
                {"degenerate_triangles", check.degenerate_source},
                {"degenerate_at_target", check.degenerate_target},
                {"patches", stage.result.stats.patches},
                {"uniform_fallbacks", stage.result.stats.uniform_fallbacks}};
  j["fidelity"] = {{"source_max_distance", check.source_max_distance}, {"target_max_distance", check.target_max_distance},
                   {"source_coverage_error", check.source_coverage_error},
                   {"target_coverage_error", check.target_coverage_error},
                   {"source_area", check.source_area}, {"target_area", check.target_area},
                   {"source_mesh_area", total_area(doc.model(Side::kSource).decomposition.mesh())},
                   {"target_mesh_area", total_area(doc.model(Side::kTarget).decomposition.mesh())}};
  j["features"] = {{"user", stage.local.count(local::Origin::kUser)},
                   {"implied", stage.local.count(local::Origin::kImplied)},
                   {"assumed", stage.local.count(local::Origin::kAssumed)}};
  int null_nodes = 0;
  for (const auto& n : stage.global.common.nodes) null_nodes += n.null();
  j["components"] = {{"pairs", static_cast<int>(stage.global.common.nodes.size()) - null_nodes}, {"null", null_nodes}};
  nlohmann::ordered_json pairs = nlohmann::ordered_json::array();
  for (const auto& p : stage.result.pairs)
    pairs.push_back({{"pair", p.name},
                     {"patches", p.patches},
                     {"refinement_vertices", {{"source", p.source_refinement}, {"target", p.target_refinement}}},
                     {"links", {{"first_tree", p.first_tree_links}, {"second_tree", p.second_tree_links}, {"splitting", p.splitting_links}}},
                     {"layout_ms", p.layout_ms},
                     {"param_ms", p.param_ms}});
  j["pairs"] = pairs;
  const auto& t = stage.timings;
  j["timings_ms"] = {{"load", t.load},       {"global", t.global}, {"local", t.local}, {"patches", t.patches},
                     {"param", t.param},     {"merge", t.merge},   {"frames", t.frames}};
  return j;
}

}  // namespace mm
