// The compatible remesh of the meta-mesh (core/param/remesh.h; issue 16): on T-U and cow-triceratops
// it is a closed manifold of the same genus, every vertex a vertex of the exact overlay (a point of
// the map at both ends), within the tolerance of both inputs, with the patch corners (feature
// vertices) kept, far fewer vertices and fewer folds mid-morph.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <tuple>

#include "core/interp/frames.h"
#include "core/interp/stage.h"
#include "core/param/fidelity.h"
#include "core/param/remesh.h"
#include "core/project/document.h"
#include "core/project/morph.h"
#include "tests/demo_meshes.h"
#include "tests/support.h"

using namespace mm;

namespace {

std::vector<char> null_nodes(const MorphStage& stage) {
  std::vector<char> out;
  for (const auto& n : stage.global.common.nodes) out.push_back(n.null());
  return out;
}

using Key = std::tuple<double, double, double, double, double, double>;
Key key(const MetaMesh& m, size_t v) {
  const auto &s = m.source_position[v], &t = m.target_position[v];
  return {s.x(), s.y(), s.z(), t.x(), t.y(), t.z()};
}

// The invariants every remesh keeps, and its size against the overlay.
void check_remesh(const Document& doc, const MorphStage& stage, const RemeshResult& r) {
  const auto& exact = stage.result.meta;
  const auto& meta = r.meta;
  const auto& source = doc.model(Side::kSource).decomposition.mesh();
  const auto& target = doc.model(Side::kTarget).decomposition.mesh();
  const auto before = check_meta_mesh(exact, source, target);
  const auto after = check_meta_mesh(meta, source, target);
  EXPECT_TRUE(after.closed);
  EXPECT_TRUE(after.manifold);
  EXPECT_EQ(after.genus, before.genus);
  EXPECT_LT(meta.n_vertices(), exact.n_vertices() / 4);
  // Both inputs within the tolerance (0.002 of the diagonal) of the remesh at their end, and the
  // remesh's vertices on them.
  EXPECT_LE(after.source_coverage_error, 0.002);
  EXPECT_LE(after.target_coverage_error, 0.002);
  EXPECT_LT(after.source_max_distance, 1e-9);
  EXPECT_LT(after.target_max_distance, 1e-9);
  // Every vertex is an overlay vertex with both its positions and its attributes; every patch
  // corner of the overlay survives.
  std::map<Key, size_t> exact_vertex;
  for (size_t v = 0; v < exact.n_vertices(); ++v) exact_vertex[key(exact, v)] = v;
  std::set<size_t> kept;
  for (size_t v = 0; v < meta.n_vertices(); ++v) {
    const auto it = exact_vertex.find(key(meta, v));
    ASSERT_NE(it, exact_vertex.end()) << "remesh vertex " << v << " is not an overlay vertex";
    EXPECT_EQ(meta.on_feature[v], exact.on_feature[it->second]);
    EXPECT_EQ(meta.source_vertex[v], exact.source_vertex[it->second]);
    kept.insert(it->second);
  }
  for (size_t v = 0; v < exact.n_vertices(); ++v)
    if (exact.on_feature[v] && exact.origin[v] == MetaVertexOrigin::kBothVertices) EXPECT_TRUE(kept.count(v)) << v;
  // Every component keeps faces.
  EXPECT_EQ(std::set<int>(meta.face_component.begin(), meta.face_component.end()),
            std::set<int>(exact.face_component.begin(), exact.face_component.end()));
}

int mid_frame_folds(const Document& doc, const MorphStage& stage, const MetaMesh& meta) {
  auto frames = MorphFrames::of(doc, stage.global, meta, interpolation_spec(doc).settings);
  for (const double t : {0.25, 0.5, 0.75}) frames.positions(t);
  int folds = 0;
  const auto report = frames.report();
  for (const auto& f : report["frames"]) folds += f["folds"].get<int>();
  return folds;
}

}  // namespace

TEST(Remesh, TUKeepsItsShapeAndFeaturesWithAFifthOfTheVertices) {
  const auto doc = Document::open(test::asset("T-U.mmproj"));
  const auto stage = compute_morph(doc);
  const auto r = remesh_meta_mesh(stage.result.meta, null_nodes(stage), {164, 0.002});
  EXPECT_GT(r.collapses, 0);
  check_remesh(doc, stage, r);
  // 2026-12-19: 2908 -> 445 vertices; mid-frame folds of the default method 196 -> 14.
  EXPECT_LT(mid_frame_folds(doc, stage, r.meta), mid_frame_folds(doc, stage, stage.result.meta) / 4);
}

TEST(Remesh, CowTriceratopsHasFewerSliversAndFolds) {
  MM_REQUIRE_DEMO_MESHES();
  const auto doc = Document::open(test::asset("cow-triceratops.mmproj"));
  const auto stage = compute_morph(doc);
  const auto nulls = null_nodes(stage);
  const auto r = remesh_meta_mesh(stage.result.meta, nulls, {2904, 0.002});
  check_remesh(doc, stage, r);
  for (int end = 0; end < 2; ++end)
    EXPECT_LT(angle_stats(r.meta, end, nulls).under_20, angle_stats(stage.result.meta, end, nulls).under_20 - 0.15) << end;
  // 2026-12-19: 31787 -> 7230 vertices; folds at t = .25/.5/.75: 277 -> 114.
  EXPECT_LT(mid_frame_folds(doc, stage, r.meta), mid_frame_folds(doc, stage, stage.result.meta) / 2);
}

TEST(Remesh, RefusesABudgetOrToleranceThatIsNotPositive) {
  const auto doc = Document::open(test::asset("T-U.mmproj"));
  const auto stage = compute_morph(doc);
  EXPECT_THROW(remesh_meta_mesh(stage.result.meta, null_nodes(stage), {0, 0.002}), Error);
  EXPECT_THROW(remesh_meta_mesh(stage.result.meta, null_nodes(stage), {100, 0.0}), Error);
}

TEST(Remesh, TheProjectSettingRoundTripsAndBadValuesAreRefused) {
  Project p;
  p.source.mesh = "a.obj";
  p.target.mesh = "b.obj";
  EXPECT_FALSE(project_to_json(p).contains("meta_mesh"));  // the default is not written
  p.meta_mesh = {"remeshed", 5000, 0.001};
  EXPECT_EQ(project_from_json(project_to_json(p), "x.mmproj").meta_mesh, p.meta_mesh);
  for (const auto& [key, value, message] : std::vector<std::tuple<std::string, nlohmann::json, std::string>>{
           {"mesh", "smooth", "x.mmproj: meta_mesh.mesh: unknown mesh \"smooth\""},
           {"vertices", -3, "x.mmproj: meta_mesh.vertices: the vertex budget is positive"},
           {"tolerance", 0.5, "x.mmproj: meta_mesh.tolerance: the tolerance is a fraction"}}) {
    auto j = project_to_json(p);
    j["meta_mesh"][key] = value;
    try {
      project_from_json(j, "x.mmproj");
      ADD_FAILURE() << key << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

// The project's setting reaches compute_morph (and so the frame view and every export).
TEST(Remesh, ComputeMorphRemeshesWhenTheProjectSaysSo) {
  auto project = read_project_file(test::asset("T-U.mmproj"));
  project.meta_mesh.mesh = "remeshed";
  const auto stage = compute_morph(Document::from_project(project, test::asset(""), "T-U"));
  EXPECT_EQ(stage.remesh["mesh"], "remeshed");
  EXPECT_EQ(stage.remesh["budget"], 164);
  EXPECT_EQ(stage.remesh["remeshed"]["vertices"].get<size_t>(), stage.result.meta.n_vertices());
  EXPECT_LT(stage.result.meta.n_vertices(), stage.remesh["exact"]["vertices"].get<size_t>());
}
