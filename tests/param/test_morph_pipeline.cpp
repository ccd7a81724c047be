// Issue 6, "Checked by": T-U and cow-triceratops end to end through the whole pipeline — the
// meta-mesh is closed, manifold, genus 0; every original vertex of both meshes is present; frame 0
// lies on the source surface and the last frame on the target surface; no flipped or degenerate
// triangle in any patch map.
#include <gtest/gtest.h>

#include <set>

#include "core/project/morph.h"
#include "tests/support.h"
#include "tests/exact_overlay.h"

using namespace mm;

namespace {

void expect_exact_meta_mesh(const Document& doc, const MorphStage& stage, bool null_collapses) {
  const auto& source = doc.model(Side::kSource).decomposition.mesh();
  const auto& target = doc.model(Side::kTarget).decomposition.mesh();
  const auto& meta = stage.result.meta;
  const auto check = check_meta_mesh(meta, source, target);
  EXPECT_TRUE(check.closed);
  EXPECT_TRUE(check.manifold);
  EXPECT_EQ(check.genus, 0);
  EXPECT_LE(check.source_max_distance, 1e-9);
  EXPECT_LE(check.target_max_distance, 1e-9);
  EXPECT_NEAR(check.source_area, total_area(source), 1e-9 * total_area(source));
  EXPECT_NEAR(check.target_area, total_area(target), 1e-9 * total_area(target));
  EXPECT_EQ(stage.result.stats.flipped_triangles, 0);
  EXPECT_EQ(check.degenerate_source, 0);
  if (!null_collapses) EXPECT_EQ(check.degenerate_target, 0);
  std::set<int> sv, tv;
  for (size_t v = 0; v < meta.n_vertices(); ++v) {
    if (meta.source_vertex[v] >= 0) sv.insert(meta.source_vertex[v]);
    if (meta.target_vertex[v] >= 0) tv.insert(meta.target_vertex[v]);
  }
  EXPECT_EQ(sv.size(), source.n_vertices()) << "every source vertex survives";
  EXPECT_EQ(tv.size(), target.n_vertices()) << "every target vertex survives";
  // Every face belongs to a correspondence node.
  for (int c : meta.face_component) EXPECT_TRUE(c >= 0 && c < static_cast<int>(stage.global.common.nodes.size()));
}

}  // namespace

TEST(MorphPipeline, TU) {
  const auto doc = test::open_exact(test::asset("T-U.mmproj"));
  const auto stage = compute_morph(doc);
  expect_exact_meta_mesh(doc, stage, true);
  EXPECT_EQ(stage.result.pairs.size(), 2u);
}

TEST(MorphPipeline, CowTriceratops) {
  MM_REQUIRE_DEMO_MESHES();
  const auto doc = test::open_exact(test::asset("cow-triceratops.mmproj"));
  const auto stage = compute_morph(doc);
  expect_exact_meta_mesh(doc, stage, false);
  EXPECT_EQ(stage.result.pairs.size(), 9u);
}

TEST(MorphPipeline, ResampleKeepsTheSourceConnectivity) {
  MM_REQUIRE_DEMO_MESHES();
  const auto doc = Document::open(test::asset("cow-triceratops.mmproj"));
  const auto stage = compute_morph(doc, {}, MetaMeshMode::kResample);
  const auto& source = doc.model(Side::kSource).decomposition.mesh();
  const auto& target = doc.model(Side::kTarget).decomposition.mesh();
  const auto check = check_meta_mesh(stage.result.meta, source, target);
  EXPECT_TRUE(check.closed);
  EXPECT_TRUE(check.manifold);
  EXPECT_EQ(check.genus, 0);
  // The source's vertices plus the few that layout refinement added.
  EXPECT_GE(stage.result.meta.n_vertices(), source.n_vertices());
  EXPECT_LT(stage.result.meta.n_vertices(), source.n_vertices() + source.n_vertices() / 20);
  // Frame 0 is the source exactly; frame 1 lies on the target surface but only approximates it.
  EXPECT_LE(check.source_max_distance, 1e-9);
  EXPECT_LE(check.source_coverage_error, 1e-9);
  EXPECT_LE(check.target_max_distance, 1e-9);
  EXPECT_GT(check.target_coverage_error, 0.0);
  EXPECT_LT(check.target_coverage_error, 0.2);
}

TEST(MorphPipeline, MugDonutIsGenusOne) {
  // The thesis's mug-donut (Fig 6.5, 6.14) on the shared assets: the handle is cut off the mug at both
  // roots with one plane, the donut cut in two halves; two connections between each pair's
  // neighbours.
  const auto project = test::data("mug-donut.mmproj");
  if (!std::filesystem::exists(test::shared_asset("mug.obj"))) GTEST_SKIP() << "shared assets not present";
  const auto doc = Document::open(project);
  const auto stage = compute_morph(doc);
  const auto check = check_meta_mesh(stage.result.meta, doc.model(Side::kSource).decomposition.mesh(),
                                     doc.model(Side::kTarget).decomposition.mesh());
  EXPECT_TRUE(check.closed);
  EXPECT_TRUE(check.manifold);
  EXPECT_EQ(check.genus, 1);
  EXPECT_LE(check.source_max_distance, 1e-9);
  EXPECT_LE(check.target_max_distance, 1e-9);
  EXPECT_EQ(stage.result.stats.flipped_triangles, 0);
  EXPECT_EQ(check.degenerate_source, 0);
  EXPECT_EQ(check.degenerate_target, 0);
}
