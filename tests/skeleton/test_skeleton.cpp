// Automatic bones, traversal, per-mesh skeletons, the meta-skeleton (thesis 5.2, 5.3.1) and the
// project sections.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/base/error.h"
#include "core/interp/stage.h"
#include "core/project/document.h"
#include "core/skeleton/meta_skeleton.h"
#include "core/skeleton/skeleton.h"
#include "tests/skeleton/fixtures.h"
#include "tests/support.h"

namespace mm {
namespace {

using Eigen::Vector3d;
using testing::HasSubstr;

ComponentId id_of(const Decomposition& d, const std::string& name) { return d.require(name).id; }

TEST(AutomaticBone, LimbRunsFromItsBoundaryToItsTipAlongTheAxis) {
  const auto d = test::tube();
  const ComponentId top[1] = {id_of(d, "top")};
  const Bone b = automatic_bone(d, top);
  ASSERT_EQ(b.points.size(), 4u);  // three segments
  EXPECT_NEAR((b.points.front() - Vector3d(0, 0, 0.5)).norm(), 0, 1e-9);
  EXPECT_NEAR(b.points.back().z(), 1.5, 0.05);
  for (size_t i = 0; i < b.points.size(); ++i) {
    EXPECT_NEAR(b.points[i].head<2>().norm(), 0, 1e-9) << i;  // on the axis (the tube is symmetric)
    if (i > 0) EXPECT_GT(b.points[i].z(), b.points[i - 1].z());
  }
}

TEST(AutomaticBone, SegmentBetweenTwoBoundariesJoinsTheirCentroids) {
  const auto d = test::tube();
  const ComponentId middle[1] = {id_of(d, "middle")};
  const Bone b = automatic_bone(d, middle);
  EXPECT_NEAR(std::abs(b.points.front().z()), 0.5, 1e-9);
  EXPECT_NEAR(b.points.front().z() + b.points.back().z(), 0, 1e-9);
}

TEST(AutomaticBone, FollowsABentLimb) {
  const double r = 0.2;
  const auto straight = test::tube(60, 16, r);
  auto curve = [](double s) { return test::bend(Vector3d(0, 0, 0.5 + s), 0.5, 1.0, M_PI / 2); };
  auto bent_mesh = test::transformed(straight.mesh(), [](const Vector3d& p) { return test::bend(p, 0.5, 1.0, M_PI / 2); });
  const auto bent = test::same_labels(straight, bent_mesh);
  const ComponentId top[1] = {id_of(bent, "top")};
  const Bone b = automatic_bone(bent, top);
  // The inner skeletal vertices lie near the bent centre line; the tip (the end region's centroid)
  // within one limb radius of the centre line's end.
  for (size_t i = 0; i + 1 < b.points.size(); ++i) {
    double best = 1e9;
    for (int k = 0; k <= 200; ++k) best = std::min(best, (b.points[i] - curve(k / 200.0)).norm());
    EXPECT_LT(best, 0.25 * r) << b.points[i].transpose();
  }
  EXPECT_LT((b.points.back() - curve(1.0)).norm(), r) << b.points.back().transpose();
}

TEST(AutomaticBone, BodyWithoutBoundariesLiesOnItsPrincipalAxis) {
  const auto mesh = test::mesh_from_obj(cylinder_obj(10, 12, 0.5, 4.0));
  const Decomposition d(mesh, std::vector<int>(mesh->n_faces(), 0), {"body"});
  const ComponentId all[1] = {d.components().front().id};
  const Bone b = automatic_bone(d, all);
  EXPECT_EQ(b.points.size(), 3u);
  EXPECT_NEAR(std::abs(b.points.front().z()), 2, 1e-9);
  EXPECT_NEAR(b.points.front().head<2>().norm() + b.points.back().head<2>().norm(), 0, 1e-9);
}

TEST(Traversal, BreadthAndDepthFirstFromTheAnchor) {
  // 0 - 1 - 2, 1 - 3, 3 - 4; 5 is isolated.
  const std::vector<std::vector<int>> adj{{1}, {0, 2, 3}, {1}, {1, 4}, {3}, {}};
  const auto bfs = traverse(adj, 1, TraversalOrder::kBreadthFirst);
  EXPECT_THAT(bfs.order, testing::ElementsAre(1, 0, 2, 3, 4, 5));
  EXPECT_THAT(bfs.reference, testing::ElementsAre(1, -1, 1, 1, 3, 1));
  EXPECT_THAT(bfs.adjacent, testing::ElementsAre(1, 0, 1, 1, 1, 0));
  const auto dfs = traverse(adj, 0, TraversalOrder::kDepthFirst);
  EXPECT_THAT(dfs.order, testing::ElementsAre(0, 1, 2, 3, 4, 5));
  EXPECT_THAT(dfs.reference, testing::ElementsAre(-1, 0, 1, 1, 3, 0));
}

TEST(MeshSkeleton, AnchorIsTheBodyAndLimbsPointAway) {
  const auto d = test::tube();
  const auto s = compute_skeleton(d, Side::kSource, {});
  ASSERT_EQ(s.components.size(), 3u);
  const int middle = 1;  // bottom, middle, top in creation order
  EXPECT_EQ(s.traversal.anchor, middle);
  EXPECT_NEAR(s.bones[0].points.front().z(), -0.5, 1e-9);  // bottom starts at the middle
  EXPECT_LT(s.bones[0].points.back().z(), -1.3);
  EXPECT_NEAR(s.bones[2].points.front().z(), 0.5, 1e-9);
}

TEST(MeshSkeleton, UserBonesWinAndUnknownNamesWarn) {
  const auto d = test::tube();
  SkeletonSpec spec;
  spec.bones[0]["top"] = Bone{{{0, 0, 1.5}, {0, 0, 0.5}}};  // drawn tip-first: kept as drawn
  spec.bones[0]["ghost"] = Bone{{{0, 0, 0}, {1, 0, 0}}};
  const auto s = compute_skeleton(d, Side::kSource, spec);
  EXPECT_EQ(s.bones[2], spec.bones[0]["top"]);
  EXPECT_FALSE(s.automatic[2]);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_THAT(s.warnings[0], HasSubstr("`ghost`"));
}

struct TU {
  Document doc = Document::open(test::asset("T-U.mmproj"));
  GlobalStage global = compute_global(doc);
};

TEST(MetaSkeleton, TUHasANullBoneWhereTheCentralTWouldAttachToTheU) {
  TU tu;
  const auto ms = meta_skeleton(tu.doc, tu.global, {});
  ASSERT_EQ(ms.bones.size(), 3u);
  auto central = ms.find(BoneRef{{"central"}, {}});
  ASSERT_TRUE(central.has_value());
  const MetaBone& c = ms.bones[*central];
  EXPECT_TRUE(c.null[1]);
  EXPECT_FALSE(c.null[0]);
  EXPECT_NEAR(c.bones[1].length(), 0, 1e-15);
  // Central-T meets left-T and right-T where the left and right bones start; on the U those bones
  // start at the bottom, where left-U and right-U meet.
  EXPECT_NEAR((c.bones[1].points.front() - Vector3d(0, 0.5, 0)).norm(), 0, 0.15) << c.bones[1].points.front().transpose();
  for (const auto& mb : ms.bones) {
    EXPECT_EQ(mb.bones[0].points.size(), mb.bones[1].points.size()) << describe(mb.ref);
    if (!mb.null[0] && !mb.null[1]) {
      // Aligned by relative length: equal ratios on both sides.
      const auto r0 = mb.bones[0].ratios(), r1 = mb.bones[1].ratios();
      for (size_t i = 0; i < r0.size(); ++i) EXPECT_NEAR(r0[i], r1[i], 1e-9) << describe(mb.ref) << " " << i;
    }
  }
  // The anchor is a non-null meta-bone and left|left and right|right hang from it or are it.
  EXPECT_FALSE(ms.bones[ms.traversal.anchor].null[0] || ms.bones[ms.traversal.anchor].null[1]);
  EXPECT_TRUE(ms.warnings.empty());
}

TEST(MetaSkeleton, BoneDirectionsAgreeOnBothSides) {
  TU tu;
  const auto ms = meta_skeleton(tu.doc, tu.global, {});
  for (const char* name : {"left", "right"}) {
    const MetaBone& b = ms.bones[*ms.find(BoneRef{{name}, {name}})];
    // Both start at the inner end (the T's bar centre, the U's bottom) and end at the outer tip.
    EXPECT_LT(std::abs(b.bones[0].points.front().x()), std::abs(b.bones[0].points.back().x())) << name;
    EXPECT_LT(b.bones[1].points.front().y(), b.bones[1].points.back().y()) << name;
  }
}

TEST(MetaSkeleton, UserAnchorAndMissingAnchorWarns) {
  TU tu;
  SkeletonSpec spec;
  spec.anchor = BoneRef{{"right"}, {"right"}};
  auto ms = meta_skeleton(tu.doc, tu.global, spec);
  EXPECT_EQ(ms.traversal.anchor, *ms.find(*spec.anchor));
  spec.anchor = BoneRef{{"nothing"}, {}};
  ms = meta_skeleton(tu.doc, tu.global, spec);
  ASSERT_EQ(ms.warnings.size(), 1u);
  EXPECT_THAT(ms.warnings[0], HasSubstr("nothing|-"));
}

TEST(SkeletonSpec, RoundTripsThroughJson) {
  SkeletonSpec s;
  s.bones[0]["left"] = Bone{{{0, 1, 2}, {3, 4, 5}, {6, 7, 8.5}}};
  s.bones[1]["right"] = Bone{{{0, 0, 0}, {1, 0, 0}}};
  s.anchor = BoneRef{{"left"}, {"left"}};
  s.traversal = TraversalOrder::kDepthFirst;
  EXPECT_EQ(skeleton_spec_from_json(skeleton_spec_to_json(s), "x"), s);
  EXPECT_TRUE(skeleton_spec_to_json(SkeletonSpec{}).is_null());
  KeyframeSpec k;
  k.bones.push_back({0.5, {{"a"}, {"b"}}, Vector3d(1, 2, 3), Eigen::Quaterniond(Eigen::AngleAxisd(1, Vector3d::UnitY())), std::nullopt});
  k.bones.push_back({0.25, {{"a"}, {}}, std::nullopt, std::nullopt, std::vector<SegmentKey>{{Eigen::Quaterniond::Identity(), 2.0}}});
  k.vertices.push_back({0.5, Side::kTarget, 7, Vector3d(0, 1, 0)});
  const auto again = keyframe_spec_from_json(keyframe_spec_to_json(k), "x");
  ASSERT_EQ(again.bones.size(), 2u);
  EXPECT_NEAR(again.bones[0].rotation->angularDistance(*k.bones[0].rotation), 0, 1e-15);
  EXPECT_EQ(again.vertices, k.vertices);
}

TEST(SkeletonSpec, ErrorsNameTheJsonPath) {
  auto error = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  using nlohmann::json;
  EXPECT_THAT(error([] { skeleton_spec_from_json(json::parse(R"({"bones": {"source": {"left": [[0,0,0]]}}})"), "p.mmproj"); }),
              HasSubstr("p.mmproj: skeleton.bones.source.left: a bone needs at least two skeletal vertices"));
  EXPECT_THAT(error([] { skeleton_spec_from_json(json::parse(R"({"bones": []})"), "p.mmproj"); }), HasSubstr("skeleton.bones"));
  EXPECT_THAT(error([] { skeleton_spec_from_json(json::parse(R"({"traversal": "random"})"), "p.mmproj"); }),
              HasSubstr("breadth-first"));
  EXPECT_THAT(error([] {
                keyframe_spec_from_json(json::parse(R"({"bones": [{"frame": 1, "bone": {"source": ["a"]}, "translation": [0,0,0]}]})"), "p");
              }),
              HasSubstr("keyframes.bones[0].frame: a keyframe's frame lies strictly between 0 and 1"));
  EXPECT_THAT(error([] { keyframe_spec_from_json(json::parse(R"({"bones": [{"frame": 0.5, "bone": {"source": ["a"]}}]})"), "p"); }),
              HasSubstr("sets at least one of"));
  EXPECT_THAT(error([] {
                keyframe_spec_from_json(json::parse(R"({"vertices": [{"frame": 0.5, "side": "left", "vertex": 1, "position": [0,0,0]}]})"), "p");
              }),
              HasSubstr("keyframes.vertices[0].side"));
  // An old-style section (written before this module existed) is refused when it is interpreted, with
  // the path, while the project itself still loads and round-trips (tests/project).
  EXPECT_THAT(error([] { skeleton_spec_from_json(json::parse(R"({"bones": [{"name": "spine"}]})"), "old.mmproj"); }),
              HasSubstr("old.mmproj: skeleton.bones"));
}

}  // namespace
}  // namespace mm
