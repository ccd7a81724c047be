// Compatible layouts on the demo meshes (issue 5, "Checked by"): every component pair of T-U and
// cow-triceratops with and without the user's feature pairs, and seeded random extra vertex pairs
// on the demo components (refusal rate reported; the target is 0 %).
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "core/base/error.h"
#include "core/local/layout_input.h"
#include "core/patches/layout.h"
#include "core/project/pipeline.h"
#include "tests/support.h"

using namespace mm;

namespace {

void expect_all_pairs_compatible(const Document& doc) {
  const auto global = compute_global(doc);
  const auto local = local::compute_local(doc, global);
  ASSERT_FALSE(local.pairs.empty());
  for (const auto& p : local.pairs) {
    SCOPED_TRACE(p.name);
    const auto l = build_compatible_layouts(local::to_layout_input(doc, p));
    EXPECT_EQ(layout_problem(l), "");
    EXPECT_GE(l.source.patches.size(), 1u);
  }
}

Document without_user_features(const std::string& project) {
  Project p = read_project_file(test::asset(project));
  p.features.clear();
  return Document::from_project(p, test::asset(""), project);
}

// Extra vertex pairs placed by position in each region's bounding box, away from the features.
std::vector<LayoutFeaturePair> random_vertex_pairs(const LayoutInput& in, int n, std::mt19937& rng) {
  std::set<int> used[2];
  for (const auto& fp : in.pairs) {
    for (auto v : fp.source.vertices) used[0].insert(v.idx());
    for (auto v : fp.target.vertices) used[1].insert(v.idx());
  }
  auto vertices_of = [](const TriMesh& m, const std::vector<FaceHandle>& faces) {
    std::set<int> vs;
    for (auto f : faces)
      for (auto v : m.fv_range(f)) vs.insert(v.idx());
    return std::vector<int>(vs.begin(), vs.end());
  };
  const auto sv = vertices_of(*in.source_mesh, in.source_faces), tv = vertices_of(*in.target_mesh, in.target_faces);
  auto box = [](const TriMesh& m, const std::vector<int>& vs) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    for (int v : vs) lo = lo.cwiseMin(to_eigen(m.point(m.vertex_handle(v)))), hi = hi.cwiseMax(to_eigen(m.point(m.vertex_handle(v))));
    return std::make_pair(lo, hi);
  };
  const auto [slo, shi] = box(*in.source_mesh, sv);
  const auto [tlo, thi] = box(*in.target_mesh, tv);
  std::vector<LayoutFeaturePair> out;
  std::uniform_int_distribution<size_t> pick(0, sv.size() - 1);
  for (int attempt = 0; attempt < 50 * n && static_cast<int>(out.size()) < n; ++attempt) {
    const int s = sv[pick(rng)];
    if (used[0].count(s)) continue;
    const Eigen::Vector3d rel = (to_eigen(in.source_mesh->point(in.source_mesh->vertex_handle(s))) - slo).cwiseQuotient(shi - slo);
    const Eigen::Vector3d want = tlo + rel.cwiseProduct(thi - tlo);
    int best = -1;
    double bd = 1e300;
    for (int t : tv) {
      const double d = (to_eigen(in.target_mesh->point(in.target_mesh->vertex_handle(t))) - want).squaredNorm();
      if (d < bd && !used[1].count(t)) bd = d, best = t;
    }
    if (best < 0) continue;
    // Keep the extra vertices apart, so that the pairs stay plausible.
    used[0].insert(s);
    used[1].insert(best);
    for (auto w : in.source_mesh->vv_range(in.source_mesh->vertex_handle(s))) used[0].insert(w.idx());
    for (auto w : in.target_mesh->vv_range(in.target_mesh->vertex_handle(best))) used[1].insert(w.idx());
    out.push_back({{FeatureType::kVertex, {in.source_mesh->vertex_handle(s)}}, {FeatureType::kVertex, {in.target_mesh->vertex_handle(best)}},
                   cat("random pair ", out.size() + 1)});
  }
  return out;
}

}  // namespace

TEST(LayoutDemos, TUWithAndWithoutUserFeatures) {
  expect_all_pairs_compatible(Document::open(test::asset("T-U.mmproj")));
  expect_all_pairs_compatible(without_user_features("T-U.mmproj"));
}

TEST(LayoutDemos, CowTriceratopsWithAndWithoutUserFeatures) {
  MM_REQUIRE_DEMO_MESHES();
  expect_all_pairs_compatible(Document::open(test::asset("cow-triceratops.mmproj")));
  expect_all_pairs_compatible(without_user_features("cow-triceratops.mmproj"));
}

TEST(LayoutDemos, RandomExtraVertexPairsOnDemoComponents) {
  MM_REQUIRE_DEMO_MESHES();
  const auto doc = Document::open(test::asset("cow-triceratops.mmproj"));
  const auto global = compute_global(doc);
  const auto local = local::compute_local(doc, global);
  int attempts = 0, refused = 0;
  for (int seed = 0; seed < 24; ++seed) {
    std::mt19937 rng(seed);
    const auto& pair = local.pairs[seed % local.pairs.size()];
    auto in = local::to_layout_input(doc, pair);
    const int n = 3 + seed % 10;
    for (auto& extra : random_vertex_pairs(in, n, rng)) in.pairs.push_back(extra);
    ++attempts;
    try {
      const auto l = build_compatible_layouts(in);
      EXPECT_EQ(layout_problem(l), "") << "seed " << seed;
    } catch (const Error& e) {
      ++refused;
      // A refusal must say why; it must never be a crash or an incompatible layout.
      EXPECT_NE(std::string(e.what()).find(pair.name), std::string::npos) << e.what();
    }
  }
  RecordProperty("refusal_rate", cat(refused, "/", attempts));
  std::printf("random extra vertex pairs on demo components: %d of %d refused\n", refused, attempts);
  EXPECT_EQ(refused, 0) << "target refusal rate 0 %";
}
