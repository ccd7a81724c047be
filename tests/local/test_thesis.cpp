// The thesis's worked examples of local-level correspondence: the T-U deduction of Fig 4.14, the
// T-U design of Fig 6.8 (two user line pairs), and the cow-triceratops bodies of Fig 4.13, 4.15 and
// 4.16 with only heads and bodies paired.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "tests/local/helpers.h"

using namespace mm;
using local::Origin;
using local::Rule;

// Fig 4.14: left-T and right-T each have one boundary with central-T (which has no counterpart);
// both are paired with the boundary between left-U and right-U.
TEST(ThesisLocal, TUNullComponentDeduction) {
  const auto doc = test::demo_with("T-U.mmproj", {});
  const auto stage = test::stage_of(doc);
  ASSERT_EQ(stage.pairs.size(), 2u);
  ASSERT_EQ(stage.nulls.size(), 1u);
  const auto u_boundary = test::boundary_between(doc, Side::kTarget, "left", "right");
  for (const char* arm : {"left", "right"}) {
    SCOPED_TRACE(arm);
    const auto& pair = test::pair_named(doc, stage, arm);
    EXPECT_TRUE(pair.potential.empty());
    EXPECT_TRUE(pair.merged_source.empty());
    ASSERT_EQ(test::count_rule(pair, Rule::kNullComponent), 1);
    const auto* loops = test::find_rule(pair, Rule::kNullComponent);
    EXPECT_EQ(loops->origin, Origin::kImplied);
    EXPECT_EQ(loops->source.type, FeatureType::kLoop);
    EXPECT_EQ(test::index_set(doc, Side::kSource, loops->source.path),
              test::boundary_between(doc, Side::kSource, arm, "central"));
    EXPECT_EQ(test::index_set(doc, Side::kTarget, loops->target.path), u_boundary);
    EXPECT_THAT(loops->reason, ::testing::HasSubstr("`central` has no counterpart"));
    // No connection pair of G_st is non-null here: the only loop pair is the deduced one.
    EXPECT_EQ(test::count_rule(pair, Rule::kConnectionPair), 0);
  }
  // central-T: both boundaries have a counterpart, so it is constructed (4.2.6), not merged back.
  const auto& central = stage.nulls[0];
  EXPECT_EQ(central.side, Side::kSource);
  EXPECT_EQ(central.merged_into, -1);
  ASSERT_EQ(central.boundaries.size(), 2u);
  for (const auto& b : central.boundaries) {
    ASSERT_TRUE(b.counterpart.has_value());
    EXPECT_EQ(test::index_set(doc, Side::kTarget, b.counterpart->path), u_boundary);
  }
}

// Fig 6.8: with the thesis's two user line pairs (the top-front edge of each T arm with the outer
// front crease of each U arm, docs/local.md) the set is complete: the lines, the deduced loops, and
// on every loop two vertex pairs (the line end and the opposite vertices), the same U vertices in
// both pairs.
TEST(ThesisLocal, TUWithTheUserLinePairsOfFig68) {
  const auto doc = Document::open(test::asset("T-U.mmproj"));
  ASSERT_EQ(doc.project().features.size(), 2u);
  const auto stage = test::stage_of(doc);
  EXPECT_TRUE(stage.inactive.empty());
  std::set<int> u_feature_vertices[2];
  int arm_index = 0;
  for (const char* arm : {"left", "right"}) {
    SCOPED_TRACE(arm);
    const auto& pair = test::pair_named(doc, stage, arm);
    EXPECT_EQ(pair.count(Origin::kUser), 1);
    EXPECT_EQ(pair.count(Origin::kImplied), 1);
    EXPECT_EQ(pair.count(Origin::kAssumed), 1);
    EXPECT_EQ(test::count_rule(pair, Rule::kTip), 0) << "two features on each side: no tip";
    const auto* line = test::find_rule(pair, Rule::kUser);
    ASSERT_NE(line, nullptr);
    EXPECT_EQ(line->source.type, FeatureType::kLine);
    EXPECT_EQ(line->user_index, arm_index);
    // The user pair as given: the picks, and a path between them.
    const auto& spec = doc.project().features[arm_index];
    EXPECT_EQ(test::indices(doc, Side::kSource, line->source.picks), spec.source.vertices);
    EXPECT_EQ(test::indices(doc, Side::kTarget, line->target.picks), spec.target.vertices);
    EXPECT_EQ(test::indices(doc, Side::kSource, line->source.path), spec.source.vertices);  // one edge of the T
    // The U line follows the outer front crease: z = 0.5, on the outer side of the arm.
    const auto& mu = doc.model(Side::kTarget).decomposition.mesh();
    EXPECT_GT(line->target.path.size(), 10u);
    for (auto v : line->target.path) {
      const auto p = to_eigen(mu.point(v));
      EXPECT_NEAR(p.z(), 0.5, 1e-9);
      const double outer = p.y() >= 1.5 ? std::abs(p.x()) : std::hypot(p.x(), p.y() - 1.5);
      EXPECT_NEAR(outer, 1.5, 1e-9) << "U vertex " << file_index(mu, v) << " is off the outer crease";
    }
    // Its end on the boundary is a feature vertex of the loop; the opposite pair is assumed.
    const auto* loops = test::find_rule(pair, Rule::kNullComponent);
    ASSERT_NE(loops, nullptr);
    const auto& loop_t = loops->target.path;
    EXPECT_NE(std::find(loop_t.begin(), loop_t.end(), line->target.path.front()), loop_t.end());
    for (const auto& fp : pair.pairs) {
      if (fp.source.type != FeatureType::kVertex) continue;
      EXPECT_EQ(fp.origin, Origin::kAssumed);
      EXPECT_TRUE(fp.rule == Rule::kLoopOpposite || fp.rule == Rule::kSharedLoop) << local::rule_name(fp.rule);
      u_feature_vertices[arm_index].insert(file_index(mu, fp.target.path[0]));
    }
    u_feature_vertices[arm_index].insert(file_index(mu, line->target.path.front()));
    ++arm_index;
  }
  // The boundary between left-U and right-U carries the same two feature vertices in both pairs.
  EXPECT_EQ(u_feature_vertices[0], u_feature_vertices[1]);
  EXPECT_EQ(u_feature_vertices[0].size(), 2u);
  // The T vertex opposite the line end across the square boundary: (-0.5, 2, -0.5) on the left.
  const auto& left = test::pair_named(doc, stage, "left");
  const auto* opposite = test::find_rule(left, Rule::kLoopOpposite);
  ASSERT_NE(opposite, nullptr);
  const auto p = to_eigen(doc.model(Side::kSource).decomposition.mesh().point(opposite->source.path[0]));
  EXPECT_NEAR((p - Eigen::Vector3d(-0.5, 2, -0.5)).norm(), 0, 1e-12);
}

// Fig 4.13, 4.15, 4.16: with only the heads and the bodies paired, every boundary of the two bodies
// is paired except the cow's teats' (no counterpart: potential features, merged back), every paired
// loop gets two vertex pairs, and the tails, legs and ears (with the triceratops's horns) get tips.
TEST(ThesisLocal, CowTriceratopsWithHeadsAndBodiesPaired) {
  MM_REQUIRE_DEMO_MESHES();
  const auto doc = Document::open(test::asset("cow-triceratops.mmproj"));
  ASSERT_EQ(doc.project().constraints.size(), 2u);
  ASSERT_TRUE(doc.project().features.empty());
  const auto stage = test::stage_of(doc);
  const auto& body = test::pair_named(doc, stage, "body");
  // Loop features of the body pair by the component across them.
  for (Side side : {Side::kSource, Side::kTarget}) {
    SCOPED_TRACE(side_name(side));
    const auto& dec = doc.model(side).decomposition;
    const ComponentId id = dec.require("body").id;
    int paired = 0, potential = 0;
    for (auto nb : dec.neighbours(id)) {
      const std::string name = dec.find(nb)->name;
      const auto loop = test::boundary_between(doc, side, "body", name);
      bool in_pairs = false;
      for (const auto& fp : body.pairs)
        if (fp.source.type == FeatureType::kLoop &&
            test::index_set(doc, side, side == Side::kSource ? fp.source.path : fp.target.path) == loop) {
          in_pairs = true;
          EXPECT_EQ(fp.origin, Origin::kImplied);
          EXPECT_EQ(fp.rule, Rule::kConnectionPair);
        }
      bool listed_potential = false;
      for (const auto& pot : body.potential)
        if (pot.side == side && test::index_set(doc, side, pot.loop) == loop) listed_potential = true;
      if (name.rfind("teat", 0) == 0) {
        EXPECT_FALSE(in_pairs) << name;
        EXPECT_TRUE(listed_potential) << name << " is prompted as a potential feature";
        ++potential;
      } else {
        EXPECT_TRUE(in_pairs) << "the boundary with " << name << " is paired";
        EXPECT_FALSE(listed_potential);
        ++paired;
      }
    }
    EXPECT_EQ(paired, 6);  // head, four legs, tail
    EXPECT_EQ(potential, side == Side::kSource ? 4 : 0);
  }
  for (const auto& pot : body.potential) EXPECT_FALSE(pot.blocks_layout) << pot.note;
  EXPECT_EQ(body.merged_source.size(), 4u);  // the teats merge back into the body (4.2.6)
  EXPECT_EQ(body.count(Origin::kImplied), 6);
  // Every loop pair has two vertex pairs, assumed (Fig 4.15): 6 loops, 12 vertex pairs.
  EXPECT_EQ(body.count(Origin::kAssumed), 12);
  for (const auto& lp : stage.loop_pairs) EXPECT_EQ(lp.vertices.size(), 2u);
  // Tips (Fig 4.16) where each side has exactly one local feature; none elsewhere.
  for (const char* name :
       {"tail", "leg-front-left", "leg-front-right", "leg-back-left", "leg-back-right", "ear-left", "ear-right"}) {
    const auto& pair = test::pair_named(doc, stage, name);
    EXPECT_EQ(test::count_rule(pair, Rule::kTip), 1) << name;
    const auto* tip = test::find_rule(pair, Rule::kTip);
    if (!tip) continue;
    EXPECT_EQ(tip->origin, Origin::kAssumed);
    // The tip is the vertex farthest from the boundary: not on it.
    const auto* loop = test::find_rule(pair, Rule::kConnectionPair);
    ASSERT_NE(loop, nullptr);
    EXPECT_EQ(std::find(loop->source.path.begin(), loop->source.path.end(), tip->source.path[0]),
              loop->source.path.end());
  }
  EXPECT_EQ(test::count_rule(body, Rule::kTip), 0);
  EXPECT_EQ(test::count_rule(test::pair_named(doc, stage, "head"), Rule::kTip), 0);
  // The cow's ears pair with the triceratops's horns; its own horns have no counterpart and merge
  // back into the head; so do the teats into the body.
  EXPECT_EQ(test::pair_named(doc, stage, "ear-left").name, "ear-left \u2194 horn-left");
  for (const auto& n : stage.nulls) {
    ASSERT_GE(n.merged_into, 0);
    EXPECT_EQ(n.side, Side::kSource);
    const std::string name = doc.model(Side::kSource).decomposition.find(n.components[0])->name;
    EXPECT_EQ(stage.pairs[n.merged_into].name,
              name.rfind("teat", 0) == 0 ? body.name : std::string("head \u2194 head"));
  }
  EXPECT_TRUE(stage.inactive.empty());
}
