// The hand-over to patch partitioning (4.2.4): for every non-null component pair of both demos,
// build_compatible_layouts accepts what to_layout_input makes, and the layouts are compatible.
// Also invariant (5) of the hand-over: a boundary shared by two component pairs carries the same
// vertex pairs in both, so the meta-mesh glues.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "core/base/error.h"
#include "core/local/layout_input.h"
#include "tests/support.h"

using namespace mm;

namespace {

struct Result {
  std::string pair;
  size_t patches = 0;
  std::string error;
};

std::vector<Result> layouts_of(const std::string& project) {
  const auto doc = Document::open(test::asset(project));
  const auto global = compute_global(doc);
  const auto stage = local::compute_local(doc, global);
  std::vector<Result> out;
  for (const auto& pair : stage.pairs) {
    Result r;
    r.pair = pair.name;
    try {
      const auto layouts = build_compatible_layouts(local::to_layout_input(doc, pair));
      r.error = layout_problem(layouts);
      r.patches = layouts.source.patches.size();
    } catch (const Error& e) {
      r.error = e.what();
    } catch (const InternalError& e) {
      r.error = cat("internal error: ", e.what());
    }
    out.push_back(r);
  }
  return out;
}

void expect_all_layouts(const std::string& project, size_t pairs) {
  const auto results = layouts_of(project);
  EXPECT_EQ(results.size(), pairs);
  for (const auto& r : results) {
    EXPECT_EQ(r.error, "") << project << ": " << r.pair;
    EXPECT_GE(r.patches, 1u) << project << ": " << r.pair;
    ::testing::Test::RecordProperty(r.pair, static_cast<int>(r.patches));
    std::cout << project << ": " << r.pair << ": " << r.patches << " patches"
              << (r.error.empty() ? "" : " ERROR " + r.error) << "\n";
  }
}

// Source/target vertex pairs that lie on a loop (by the loop's vertex set), per pair.
std::map<std::set<int>, std::set<std::pair<int, int>>> vertices_on_loops(const local::PairFeatures& pair, int side) {
  std::map<std::set<int>, std::set<std::pair<int, int>>> out;
  for (const auto& fp : pair.pairs) {
    if (fp.source.type != FeatureType::kLoop || fp.mixed()) continue;
    const auto& loop = side == 0 ? fp.source.path : fp.target.path;
    std::set<int> key;
    for (auto v : loop) key.insert(v.idx());
    auto& set = out[key];
    for (const auto& vp : pair.pairs) {
      if (vp.source.type == FeatureType::kLoop || vp.mixed()) continue;
      for (bool back : {false, true}) {
        const auto s = back ? vp.source.path.back() : vp.source.path.front();
        const auto t = back ? vp.target.path.back() : vp.target.path.front();
        const auto mine = side == 0 ? s : t;
        if (key.count(mine.idx())) set.insert({s.idx(), t.idx()});
      }
    }
  }
  return out;
}

}  // namespace

TEST(LayoutHandOver, EveryTUPairPartitions) {
  expect_all_layouts("T-U.mmproj", 2);
}

TEST(LayoutHandOver, EveryCowTriceratopsPairPartitions) {
  MM_REQUIRE_DEMO_MESHES();
  expect_all_layouts("cow-triceratops.mmproj", 9);
}

// Invariant (5): a loop pair listed in two component pairs carries identical vertex pairs in both.
TEST(LayoutHandOver, SharedBoundariesCarryTheSameVertexPairs) {
  MM_REQUIRE_DEMO_MESHES();
  for (const char* project : {"T-U.mmproj", "cow-triceratops.mmproj"}) {
    const auto doc = Document::open(test::asset(project));
    const auto stage = local::compute_local(doc, compute_global(doc));
    int shared = 0;
    for (const auto& lp : stage.loop_pairs) {
      if (lp.pairs.size() < 2) continue;
      ++shared;
      std::set<int> key[2];
      for (auto v : lp.source) key[0].insert(v.idx());
      for (auto v : lp.target) key[1].insert(v.idx());
      const auto a = vertices_on_loops(stage.pairs[lp.pairs[0]], 0).at(key[0]);
      const auto b = vertices_on_loops(stage.pairs[lp.pairs[1]], 0).at(key[0]);
      EXPECT_EQ(a, b) << project << ": " << stage.pairs[lp.pairs[0]].name << " / " << stage.pairs[lp.pairs[1]].name;
      EXPECT_GE(a.size(), 2u) << "the thesis wants two vertex pairs per loop pair (4.2.3)";
    }
    if (std::string(project) == "cow-triceratops.mmproj") EXPECT_EQ(shared, 8);  // 4 legs, tail, neck, 2 ears
  }
  // T-U: the U's boundary between left and right is in two loop pairs (one per T boundary, Fig 4.14):
  // the same U vertices on it in both.
  const auto doc = Document::open(test::asset("T-U.mmproj"));
  const auto stage = local::compute_local(doc, compute_global(doc));
  ASSERT_EQ(stage.pairs.size(), 2u);
  std::set<int> u_vertices[2];
  for (int p = 0; p < 2; ++p)
    for (const auto& [loop, vps] : vertices_on_loops(stage.pairs[p], 1))
      for (auto [s, t] : vps) u_vertices[p].insert(t);
  EXPECT_EQ(u_vertices[0], u_vertices[1]);
  EXPECT_EQ(u_vertices[0].size(), 2u);
}
