// Bad user pairs are refused by AddFeaturePairCommand with a message naming the problem, and the
// project is unchanged (issue 4, "Checked by"); compute_local lists a pair that a later edit broke
// as inactive instead of failing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/local/helpers.h"

using namespace mm;
using ::testing::HasSubstr;

namespace {

void expect_refused(Document& doc, const FeaturePairSpec& pair, const std::string& message) {
  const std::string text = doc.text();
  const size_t history = doc.history_size();
  try {
    doc.execute(std::make_unique<AddFeaturePairCommand>(pair));
    ADD_FAILURE() << "accepted; expected: " << message;
    doc.undo();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(message));
    EXPECT_THAT(e.what(), HasSubstr("feature pair"));
  }
  EXPECT_TRUE(doc.text() == text) << "a refused pair changes nothing";
  EXPECT_EQ(doc.history_size(), history);
}

std::vector<int> first(const std::set<int>& s, size_t n) {
  std::vector<int> v(s.begin(), s.end());
  v.resize(n);
  return v;
}

}  // namespace

TEST(FeatureValidation, RefusedWithAClearMessage) {
  MM_REQUIRE_DEMO_MESHES();
  auto doc = Document::open(test::asset("cow-triceratops.mmproj"));
  const int cow_head = test::interior_vertex(doc, Side::kSource, "head", 10);
  const int cow_body = test::interior_vertex(doc, Side::kSource, "body", 10);
  const int cow_body2 = test::interior_vertex(doc, Side::kSource, "body", 200);
  const int cow_teat = test::interior_vertex(doc, Side::kSource, "teat-back-left");
  const int tri_body = test::interior_vertex(doc, Side::kTarget, "body", 10);
  const int tri_body2 = test::interior_vertex(doc, Side::kTarget, "body", 50);
  const int tri_head = test::interior_vertex(doc, Side::kTarget, "head", 10);
  using T = FeatureType;
  // A pair across non-corresponding components.
  expect_refused(doc, {{T::kVertex, {cow_head}}, {T::kVertex, {tri_body}}}, "not corresponding components");
  // A vertex of a component without counterpart merged back into the body is in the body's pair
  // (4.2.6, last case); one constructed on its own is in no pair: T-U's central-T.
  doc.execute(
      std::make_unique<AddFeaturePairCommand>(FeaturePairSpec{{T::kVertex, {cow_teat}}, {T::kVertex, {tri_body2}}}));
  doc.undo();
  {
    auto tu = Document::open(test::asset("T-U.mmproj"));
    expect_refused(tu, {{T::kVertex, {test::interior_vertex(tu, Side::kSource, "central")}}, {T::kVertex, {3}}},
                   "`central`, which has no counterpart");
  }
  // A line whose picks lie in two components (a vertex outside the feature's component).
  expect_refused(doc, {{T::kLine, {cow_body, cow_head}}, {T::kLine, {tri_body, tri_head}}},
                 "lie in different components");
  // Lines and loops that cannot be built.
  expect_refused(doc,
                 {{T::kLoop, {cow_body, cow_body2, cow_body}},
                  {T::kLoop, {tri_body, tri_body2, test::interior_vertex(doc, Side::kTarget, "body", 100)}}},
                 "picked twice");
  const auto neck = test::boundary_between(doc, Side::kSource, "body", "head");
  const auto tri_neck = test::boundary_between(doc, Side::kTarget, "body", "head");
  expect_refused(doc, {{T::kLine, {first(neck, 1)[0], cow_body}}, {T::kLine, {tri_body2, tri_body}}},
                 "does not lie on the corresponding loop");
  // A boundary with an interior loop; a boundary between corresponding components with a vertex.
  expect_refused(doc,
                 {{T::kLoop, first(neck, 3)},
                  {T::kLoop, {tri_body, tri_body2, test::interior_vertex(doc, Side::kTarget, "body", 100)}}},
                 "interior loop");
  expect_refused(doc, {{T::kLoop, first(neck, 3)}, {T::kVertex, {tri_body}}}, "can only be paired with a boundary");
  // Different types outside the mixed case.
  expect_refused(doc, {{T::kVertex, {cow_body}}, {T::kLine, {tri_body, tri_body2}}}, "features of different types");
  // A vertex paired twice.
  doc.execute(
      std::make_unique<AddFeaturePairCommand>(FeaturePairSpec{{T::kVertex, {cow_body}}, {T::kVertex, {tri_body}}}));
  expect_refused(doc, {{T::kVertex, {cow_body}}, {T::kVertex, {tri_body2}}}, "already paired");
  // A valid boundary pair is accepted (and repeats what G_st implies: no duplicate loop pair).
  doc.execute(std::make_unique<AddFeaturePairCommand>(
      FeaturePairSpec{{T::kLoop, first(neck, 3)}, {T::kLoop, first(tri_neck, 3)}}));
  const auto stage = test::stage_of(doc);
  EXPECT_TRUE(stage.inactive.empty());
  const auto& body = test::pair_named(doc, stage, "body");
  EXPECT_EQ(test::count_rule(body, local::Rule::kConnectionPair), 5);
  EXPECT_EQ(body.count(local::Origin::kUser), 2);
}

// A project file may hold pairs that no longer fit (a later decomposition edit, a hand-edited file):
// the stage reports them instead of failing, and the CLI keeps working.
TEST(FeatureValidation, BrokenPairsInAFileAreInactive) {
  MM_REQUIRE_DEMO_MESHES();
  const auto doc0 = Document::open(test::asset("cow-triceratops.mmproj"));
  const int cow_head = test::interior_vertex(doc0, Side::kSource, "head", 10);
  const int tri_body = test::interior_vertex(doc0, Side::kTarget, "body", 10);
  const auto doc = test::demo_with("cow-triceratops.mmproj",
                                   {{{FeatureType::kVertex, {cow_head}}, {FeatureType::kVertex, {tri_body}}}});
  const auto stage = test::stage_of(doc);
  ASSERT_EQ(stage.inactive.size(), 1u);
  EXPECT_EQ(stage.inactive[0].user_index, 0);
  EXPECT_THAT(stage.inactive[0].reason, HasSubstr("feature pair 1: it pairs a feature of `head`"));
  EXPECT_EQ(stage.count(local::Origin::kUser), 0);
}
