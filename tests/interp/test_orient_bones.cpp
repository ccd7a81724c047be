// orient_bones_by_map (core/interp/stage.h; issue 17, item 1): an automatic bone that points against
// the way the meta-mesh carries the component is replaced by the carried bone; bones the user drew
// are left alone with a warning; agreeing bones are untouched. And on the peer pair where a reversed
// body bone flattened the body (SHREC'07 fourleg 381 -> 383), the default morph keeps its volume.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "core/interp/frames.h"
#include "core/interp/stage.h"
#include "core/mesh/load.h"
#include "core/mesh/shapes.h"
#include "core/param/meta_mesh.h"
#include "core/project/morph.h"
#include "../param/peer_pairs.h"

using namespace mm;
using ::testing::HasSubstr;

namespace {

// A cylinder along z (height 2) as a meta-mesh whose target is the source turned by 90 degrees
// about x, scaled by 2 and moved; one meta-bone along the axis with the given target bone.
struct Case {
  MetaMesh meta;
  MetaSkeleton skeleton;
  Eigen::Matrix3d rotation;
};

Case make_case(bool target_reversed, bool automatic) {
  Case c;
  c.meta.mesh = *load_mesh_from_memory(cylinder_obj(8, 16, 0.5, 2.0), MeshFormat::kObj, "c.obj").mesh;
  c.rotation = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d shift(3, 0, 1);
  for (auto v : c.meta.mesh.vertices()) {
    const auto& p = c.meta.mesh.point(v);
    const Eigen::Vector3d x(p[0], p[1], p[2]);
    c.meta.source_position.push_back(x);
    c.meta.target_position.push_back(2 * c.rotation * x + shift);
  }
  c.meta.face_component.assign(c.meta.n_faces(), 0);
  MetaBone mb;
  mb.node = 0;
  mb.ref = {{"tube"}, {"tube"}};
  double zmin = 1e9, zmax = -1e9;
  for (const auto& x : c.meta.source_position) {
    zmin = std::min(zmin, x.z());
    zmax = std::max(zmax, x.z());
  }
  for (int k = 0; k <= 4; ++k) mb.bones[0].points.emplace_back(0, 0, zmin + (zmax - zmin) * k / 4.0);
  for (const auto& p : mb.bones[0].points) mb.bones[1].points.push_back(2 * c.rotation * p + shift);
  if (target_reversed) std::reverse(mb.bones[1].points.begin(), mb.bones[1].points.end());
  mb.automatic = {automatic, automatic};
  c.skeleton.bones.push_back(mb);
  return c;
}

}  // namespace

TEST(OrientBonesByMap, AReversedAutomaticBoneIsReplacedByTheCarriedBone) {
  auto c = make_case(true, true);
  orient_bones_by_map(c.skeleton, c.meta);
  const auto& b = c.skeleton.bones[0].bones;
  ASSERT_EQ(b[1].points.size(), b[0].points.size());
  // The carried bone: the source bone through the fitted similarity (exact here).
  for (size_t k = 0; k < b[0].points.size(); ++k)
    EXPECT_LT((b[1].points[k] - (2 * c.rotation * b[0].points[k] + Eigen::Vector3d(3, 0, 1))).norm(), 1e-9) << k;
  ASSERT_EQ(c.skeleton.warnings.size(), 1u);
  EXPECT_THAT(c.skeleton.warnings[0], HasSubstr("the target's automatic bone of meta-bone tube|tube pointed 180 degrees away"));
}

TEST(OrientBonesByMap, BonesThatAgreeOrThatTheUserDrewStay) {
  auto agree = make_case(false, true);
  const auto before = agree.skeleton.bones[0].bones;
  orient_bones_by_map(agree.skeleton, agree.meta);
  EXPECT_EQ(agree.skeleton.bones[0].bones[1], before[1]);
  EXPECT_TRUE(agree.skeleton.warnings.empty());

  auto drawn = make_case(true, false);
  const auto drawn_before = drawn.skeleton.bones[0].bones;
  orient_bones_by_map(drawn.skeleton, drawn.meta);
  EXPECT_EQ(drawn.skeleton.bones[0].bones[0], drawn_before[0]);
  EXPECT_EQ(drawn.skeleton.bones[0].bones[1], drawn_before[1]);
  ASSERT_EQ(drawn.skeleton.warnings.size(), 1u);
  EXPECT_THAT(drawn.skeleton.warnings[0], HasSubstr("the bones you drew for meta-bone tube|tube point 180 degrees apart"));
}

// Before: the body bone of 383 was 180 degrees off the map and the t = 0.5 frame kept 1 % of the
// blend of the end volumes (1108 folds); now 93 % (2026-12-19).
TEST(OrientBonesByMap, TheFourlegWhoseBodyFlattenedKeepsItsVolume) {
  const auto pairs = test_peer::peer_pairs();
  if (pairs.empty()) GTEST_SKIP() << "skipped: needs " << test_peer::peer_folder() << "/PAIRS.tsv (the peer benchmark)";
  for (const auto& pair : pairs) {
    if (pair.name != "fourleg_star_381_383") continue;
    const auto doc = Document::from_project(pair.project, test_peer::peer_folder(), pair.name);
    const auto stage = compute_morph(doc);
    auto frames = MorphFrames::of(doc, stage.global, stage.result.meta, interpolation_spec(doc).settings);
    for (const double t : {0.25, 0.5, 0.75}) frames.positions(t);
    const auto report = frames.report();
    ASSERT_EQ(report["frames"].size(), 3u);
    for (const auto& f : report["frames"]) EXPECT_GE(f["volume_kept"].get<double>(), 0.7) << "t = " << f["t"];
    return;
  }
  FAIL() << "PAIRS.tsv has no fourleg_star_381_383";
}
