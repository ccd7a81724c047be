#include "core/project/morph.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <chrono>
#include <optional>
#include <set>

#include "core/base/error.h"
#include "core/local/layout_input.h"
#include "core/param/distortion.h"
#include "core/param/remesh.h"
#include "core/skeleton/spec.h"

namespace mm {

namespace {
double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

std::string group_name(const std::string& node_name) {
  std::string name = node_name;
  auto replace_all = [&](const std::string& from, const std::string& to) {
    for (size_t at = name.find(from); at != std::string::npos; at = name.find(from, at + to.size()))
      name.replace(at, from.size(), to);
  };
  replace_all(" \u2194 ", "__");
  replace_all("(none)", "none");
  std::string out;
  for (unsigned char c : name) {
    if (c >= 0x80 && c < 0xC0) continue;  // a UTF-8 continuation byte: one '_' per character
    const bool plain = c < 128 && std::isalnum(c);
    out += plain || c == '+' || c == '-' || c == '.' || c == '_' ? static_cast<char>(c) : '_';
  }
  return out.empty() ? "_" : out;
}

namespace {

// The groups' names, unique (a suffix "_2", "_3" where two nodes' names fold to the same text).
std::vector<std::string> group_names(const std::vector<std::string>& node_names) {
  std::vector<std::string> out;
  std::set<std::string> used;
  for (const auto& n : node_names) {
    std::string g = group_name(n);
    for (int k = 2; used.count(g); ++k) g = cat(group_name(n), "_", k);
    used.insert(g);
    out.push_back(g);
  }
  return out;
}

// The first pair of the local stage with a boundary that blocks its layout, and why.
std::optional<std::pair<int, std::string>> refused_pair(const local::LocalStage& local) {
  for (const auto& p : local.pairs)
    for (const auto& pot : p.potential)
      if (pot.blocks_layout) return std::pair{p.node, pot.note};
  return std::nullopt;
}

std::string refusal_warning(const std::string& pair, const std::string& why) {
  return cat("the pair ", pair, " was refused (", why, "), so its components have no counterpart in this morph (null "
             "components); to morph them into each other, pair that boundary with a feature in the component view or "
             "change the constraints in the object view");
}

std::vector<std::string> names_of(const Document& doc, const GlobalStage& global) {
  std::vector<std::string> out;
  for (const auto& node : global.common.nodes) out.push_back(local::node_name(doc, node));
  return out;
}

// Nulls node `node` of `global` for the morph and says so.
RefusedPair refuse(const Document& doc, GlobalStage& global, int node, const std::string& why) {
  const auto& n = global.common.nodes[node];
  RefusedPair r{n.source, n.target, local::node_name(doc, n), why, {}};
  r.warning = refusal_warning(r.name, why);
  global.common = global::with_pairs_nulled(global.tree, global.common, {node});
  return r;
}

}  // namespace

std::vector<RefusedPair> null_refused_pairs(const Document& doc, GlobalStage& global, local::LocalStage& local) {
  std::vector<RefusedPair> out;
  // Each round nulls one refused pair, so there are at most as many rounds as pairs.
  while (true) {
    local = local::compute_local(doc, global);
    const auto refused = refused_pair(local);
    if (!refused) return out;
    out.push_back(refuse(doc, global, refused->first, refused->second));
  }
}

MorphStage compute_morph(const Document& doc, const std::function<void(const std::string&, int, int)>& progress,
                         MetaMeshMode mode) {
  const auto t = std::chrono::steady_clock::now();
  GlobalStage global = compute_global(doc);
  const double global_ms = ms_since(t);
  MorphStage stage = compute_morph(doc, std::move(global), progress, mode);
  stage.timings.global = global_ms;
  return stage;
}

std::pair<std::vector<PairJob>, std::vector<NullJob>> meta_mesh_jobs(const Document& doc, const MorphStage& stage) {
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
  return {std::move(pairs), std::move(nulls)};
}

MorphStage compute_morph(const Document& doc, GlobalStage global,
                         const std::function<void(const std::string&, int, int)>& progress, MetaMeshMode mode) {
  MorphStage stage;
  stage.global = std::move(global);
  // The compatible remesh (issue 16) replaces the overlay when the project asks for it; its builder
  // then keeps the patch maps' domains.
  const auto& spec = doc.project().meta_mesh;
  const bool remeshing = spec.mesh == "remeshed" && mode == MetaMeshMode::kOverlay;
  auto t = std::chrono::steady_clock::now();
  // Each round nulls the pairs whose layouts fail, one at a time, so there are at most as many
  // rounds as pairs.
  while (true) {
    t = std::chrono::steady_clock::now();
    for (auto& r : null_refused_pairs(doc, stage.global, stage.local)) {
      stage.warnings.push_back(r.warning);
      stage.refused.push_back(std::move(r));
    }
    stage.timings.local += ms_since(t);
    stage.node_names = names_of(doc, stage.global);
    auto [pairs, nulls] = meta_mesh_jobs(doc, stage);
    try {
      stage.result = build_meta_mesh(doc.model(Side::kSource).decomposition.mesh(),
                                     doc.model(Side::kTarget).decomposition.mesh(), pairs, nulls,
                                     [&](int done, int total) {
                                       if (progress) progress("meta-mesh", done, total);
                                     },
                                     mode, doc.project().maps != "harmonic", remeshing);
    } catch (const PairBuildError& e) {
      // The layouts of one pair failed: null it like a refused pair, unless it was the last pair
      // (nothing would be left to morph, and the error says more than a warning could).
      int non_null = 0;
      for (const auto& node : stage.global.common.nodes) non_null += !node.null();
      if (non_null <= 1) throw;
      RefusedPair r = refuse(doc, stage.global, e.node, e.what());
      stage.warnings.push_back(r.warning);
      stage.refused.push_back(std::move(r));
      continue;
    } catch (const Error& e) {
      if (stage.warnings.empty()) throw;
      // The null components that replaced a refused pair could not be glued in either: say so,
      // with the refusal that led there, instead of the bare gluing error.
      throw Error(cat(e.what(), "; this happened after ", stage.warnings.front(),
                      ". Pairing that boundary is the fix here"));
    }
    break;
  }
  stage.group_names = group_names(stage.node_names);
  // A correspondence that is a guess (issue 18, item 5): components that the user could have paired
  // and did not, or one component pair with fewer than three feature pairs. Two one-component
  // meshes with landmarks (the peer benchmark's pairs) are not a guess: there is nothing to pair.
  int non_null = 0;
  for (const auto& node : stage.global.common.nodes) non_null += !node.null();
  const int user_features = stage.local.count(local::Origin::kUser);
  const bool several = doc.model(Side::kSource).decomposition.components().size() > 1 ||
                       doc.model(Side::kTarget).decomposition.components().size() > 1;
  if ((doc.project().constraints.empty() && several) || (non_null == 1 && user_features < 3))
    stage.warnings.push_back(cat(
        "this correspondence is a guess: ",
        doc.project().constraints.empty() ? "no components are paired by you" : "one component pair",
        user_features < 3 ? cat(" and ", user_features, " feature pair", user_features == 1 ? "" : "s") : std::string(),
        "; cut both meshes into corresponding parts and pair them (object view), and pair at least three features at "
        "matching points such as the tips of limbs (component view)"));
  // The compatible remesh (issue 16): the exact overlay's figures first, then the remesh replaces it.
  std::vector<char> null_node;
  for (const auto& n : stage.global.common.nodes) null_node.push_back(n.null());
  auto shape = [&](const MetaMesh& m) {
    nlohmann::ordered_json j;
    j["vertices"] = m.n_vertices();
    j["triangles"] = m.n_faces();
    for (int end = 0; end < 2; ++end) {
      const auto a = angle_stats(m, end, null_node);
      j[end == 0 ? "source" : "target"] = {{"under_20_degrees", a.under_20}, {"smallest_angle", a.smallest}};
    }
    return j;
  };
  stage.remesh = {{"mesh", mode == MetaMeshMode::kOverlay ? spec.mesh : std::string("exact")},
                  {"exact", shape(stage.result.meta)}};
  if (remeshing) {
    const auto t0 = std::chrono::steady_clock::now();
    const int budget =
        spec.vertices > 0 ? spec.vertices
                          : static_cast<int>(std::max(doc.model(Side::kSource).decomposition.mesh().n_vertices(),
                                                      doc.model(Side::kTarget).decomposition.mesh().n_vertices()));
    // The vertices that carry a vertex keyframe stay (a keyframe on a vertex the remesh removed or
    // moved would be ignored). Keyframes that do not read are left to the interpolation stage,
    // which reports them.
    std::vector<int> keep;
    try {
      const auto keyframes = keyframe_spec_from_json(doc.project().keyframes, doc.name());
      for (const auto& k : keyframes.vertices) {
        const auto& ids = k.side == Side::kSource ? stage.result.meta.source_vertex : stage.result.meta.target_vertex;
        const auto it = std::find(ids.begin(), ids.end(), k.vertex);
        if (it != ids.end()) keep.push_back(static_cast<int>(it - ids.begin()));
      }
    } catch (const Error&) {
    }
    // So do the vertices of a small null component that the local stage merged into its neighbour's
    // pair (its faces belong to that pair, so the remesh would otherwise coarsen it away):
    // place_null_bones puts the component's bone where these vertices go.
    for (const auto& n : stage.local.nulls) {
      if (n.merged_into < 0) continue;
      const auto& d = doc.model(n.side).decomposition;
      std::vector<char> inside(d.mesh().n_vertices(), 0);
      for (auto c : n.components)
        for (auto f : d.faces_of(c))
          for (auto v : d.mesh().fv_range(f)) inside[v.idx()] = 1;
      const auto& ids = n.side == Side::kSource ? stage.result.meta.source_vertex : stage.result.meta.target_vertex;
      for (size_t v = 0; v < ids.size(); ++v)
        if (ids[v] >= 0 && static_cast<size_t>(ids[v]) < inside.size() && inside[ids[v]]) keep.push_back(static_cast<int>(v));
    }
    // Progress in thousandths; the editor's callback throws to cancel, which stops the remesh too.
    if (progress) progress("remesh", 0, 1000);
    RemeshOptions options;
    options.vertices = budget;
    options.tolerance = spec.tolerance;
    options.keep = keep;
    if (progress) options.progress = [&](double done) { progress("remesh", std::min(999, static_cast<int>(1000 * done)), 1000); };
    auto r = remesh_meta_mesh(stage.result.meta, null_node, options);
    stage.result.meta = std::move(r.meta);
    if (progress) progress("remesh", 1000, 1000);
    stage.remesh["budget"] = budget;
    stage.remesh["tolerance"] = spec.tolerance;
    stage.remesh["collapses"] = r.collapses;
    stage.remesh["flips"] = r.flips;
    stage.remesh["splits"] = r.splits;
    stage.remesh["moves"] = r.relaxed;
    stage.remesh["regions"] = r.regions;
    stage.remesh["remeshed"] = shape(stage.result.meta);
    stage.timings.remesh = ms_since(t0);
  }
  stage.timings.patches = stage.result.patches_ms;
  stage.timings.param = stage.result.param_ms;
  stage.timings.merge = stage.result.merge_ms;
  return stage;
}

std::vector<char> merged_null_faces(const Document& doc, const MorphStage& stage) {
  const MetaMesh& meta = stage.result.meta;
  std::vector<char> out;
  // Each mesh's bounding-box diagonal, measured once for all its merged nulls.
  std::optional<double> diagonal[2];
  for (const auto& n : stage.local.nulls) {
    if (n.merged_into < 0) continue;
    const auto& d = doc.model(n.side).decomposition;
    const TriMesh& mesh = d.mesh();
    auto point = [&](VertexHandle v) {
      const auto p = mesh.point(v);
      return Eigen::Vector3d(p[0], p[1], p[2]);
    };
    std::vector<char> in_null(mesh.n_faces(), 0);
    Eigen::AlignedBox3d box;
    for (auto c : n.components)
      for (auto f : d.faces_of(c)) {
        in_null[f.idx()] = 1;
        for (auto v : mesh.fv_range(f)) box.extend(point(v));
      }
    if (box.isEmpty()) continue;
    auto& whole = diagonal[side_index(n.side)];
    if (!whole) {
      Eigen::AlignedBox3d all;
      for (auto v : mesh.vertices()) all.extend(point(v));
      whole = all.diagonal().norm();
    }
    // Room for the remesh's chords (within its tolerance of the surface) around the component.
    const double pad = std::max(0.25 * box.diagonal().norm(), 0.01 * *whole);
    const Eigen::AlignedBox3d near(box.min() - Eigen::Vector3d::Constant(pad), box.max() + Eigen::Vector3d::Constant(pad));
    struct Candidate {
      std::array<Eigen::Vector3d, 3> p;
      Eigen::AlignedBox3d box;
      bool null = false;
    };
    std::vector<Candidate> candidates;
    for (auto f : mesh.faces()) {
      Candidate c;
      int k = 0;
      for (auto v : mesh.fv_range(f)) c.box.extend(c.p[k++] = point(v));
      if (!c.box.intersects(near)) continue;
      c.null = in_null[f.idx()];
      candidates.push_back(c);
    }
    const auto& at = n.side == Side::kSource ? meta.source_position : meta.target_position;
    if (out.empty()) out.assign(meta.n_faces(), 0);
    for (auto f : meta.mesh.faces()) {
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (auto v : meta.mesh.fv_range(f)) centre += at[v.idx()] / 3.0;
      if (!near.contains(centre)) continue;
      double best = INFINITY;
      bool null = false;
      for (const auto& c : candidates) {
        if (c.box.exteriorDistance(centre) >= best) continue;
        const double dist = point_triangle_distance(centre, c.p[0], c.p[1], c.p[2]);
        if (dist < best) best = dist, null = c.null;
      }
      if (null) out[f.idx()] = 1;
    }
  }
  return out;
}

nlohmann::ordered_json morph_report(const Document& doc, const MorphStage& stage, const MetaMeshCheck& check) {
  nlohmann::ordered_json j;
  j["meta_mesh"] = {{"vertices", check.vertices}, {"triangles", check.triangles}, {"closed", check.closed},
                    {"manifold", check.manifold}, {"genus", check.genus}};
  std::vector<char> judged;
  for (const auto& n : stage.global.common.nodes) judged.push_back(!n.null());
  const auto merged_nulls = merged_null_faces(doc, stage);
  const auto distortion = map_distortion(stage.result.meta, judged, merged_nulls);
  j["param"] = {{"maps", doc.project().maps},
                {"distortion", distortion.mean},
                {"distortion_p95", distortion.p95},
                {"distortion_max", distortion.max},
                {"distortion_faces", distortion.faces},
                {"near_degenerate_faces", distortion.near_degenerate},
                {"near_degenerate_share", kNearDegenerateShare},
                {"merged_null_faces", std::count(merged_nulls.begin(), merged_nulls.end(), 1)},
                {"flipped_triangles", stage.result.stats.flipped_triangles},
                {"degenerate_triangles", check.degenerate_source},
                {"degenerate_at_target", check.degenerate_target},
                {"patches", stage.result.stats.patches},
                {"uniform_fallbacks", stage.result.stats.uniform_fallbacks}};
  j["remesh"] = stage.remesh;
  // Two-sided distance of the mesh at its ends: its vertices lie on the surfaces (the fidelity
  // max distances), the inputs' vertices within the coverage errors of it.
  j["remesh"]["source_distance"] = std::max(check.source_max_distance, check.source_coverage_error);
  j["remesh"]["target_distance"] = std::max(check.target_max_distance, check.target_coverage_error);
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
  // Where each mesh lies in the morph's space when it is not where its file has it (issue 18).
  for (Side side : {Side::kSource, Side::kTarget})
    if (!doc.model(side).placement.is_identity())
      j["placement"][side_name(side)] = placement_to_json(doc.model(side).placement);
  nlohmann::ordered_json pairs = nlohmann::ordered_json::array();
  for (const auto& p : stage.result.pairs)
    pairs.push_back({{"pair", p.name},
                     {"patches", p.patches},
                     {"refinement_vertices", {{"source", p.source_refinement}, {"target", p.target_refinement}}},
                     {"links", {{"first_tree", p.first_tree_links}, {"second_tree", p.second_tree_links}, {"splitting", p.splitting_links}}},
                     {"layout_ms", p.layout_ms},
                     {"param_ms", p.param_ms}});
  j["pairs"] = pairs;
  j["warnings"] = stage.warnings;
  const auto& t = stage.timings;
  j["timings_ms"] = {{"load", t.load},       {"global", t.global}, {"local", t.local}, {"patches", t.patches},
                     {"param", t.param},     {"merge", t.merge},   {"remesh", t.remesh}, {"frames", t.frames}};
  return j;
}

}  // namespace mm
