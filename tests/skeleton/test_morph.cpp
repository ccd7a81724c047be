// The skeleton morph (thesis 5.3.2) and skeleton keyframes (5.5).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "core/base/error.h"
#include "core/interp/stage.h"
#include "core/skeleton/morph.h"
#include "tests/skeleton/fixtures.h"
#include "tests/support.h"

namespace mm {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

double max_point_error(const BonePose& pose, const Bone& bone) {
  double e = 0;
  for (size_t i = 0; i < bone.points.size(); ++i) e = std::max(e, (pose.points[i] - bone.points[i]).norm());
  return e;
}

// A tube whose top swings about the joint with the middle by `angle` about the x axis.
struct Swing {
  Decomposition source = test::tube();
  Decomposition target;
  global::CommonGraph graph;
  explicit Swing(double angle)
      : target(test::same_labels(source, test::transformed(source.mesh(), [angle](const Vector3d& p) {
          if (p.z() < 0.5 - 1e-9) return p;  // the top and its boundary ring turn rigidly
          const Vector3d joint(0, 0, 0.5);
          return Vector3d(joint + Eigen::AngleAxisd(angle, Vector3d::UnitX()) * (p - joint));
        }))),
        graph(test::pair_by_name(source, target)) {}
  MetaSkeleton skeleton() const { return build_meta_skeleton(source, target, graph, {}); }
};

TEST(SkeletonMorph, EndFramesReproduceTheSourceAndTargetBones) {
  Document doc = Document::open(test::asset("T-U.mmproj"));
  const auto global = compute_global(doc);
  const auto morph = skeleton_morph(doc, global);
  SkeletonPose p0, p1;
  morph.pose(0.0, p0);
  morph.pose(1.0, p1);
  for (size_t b = 0; b < morph.bone_count(); ++b) {
    SCOPED_TRACE(describe(morph.skeleton().bones[b].ref));
    EXPECT_LT(max_point_error(p0.bones[b], morph.skeleton().bones[b].bones[0]), 1e-12);
    EXPECT_LT(max_point_error(p1.bones[b], morph.skeleton().bones[b].bones[1]), 1e-12);
  }
}

TEST(SkeletonMorph, NullBoneShrinksLinearlyInPlace) {
  Document doc = Document::open(test::asset("T-U.mmproj"));
  const auto global = compute_global(doc);
  const auto morph = skeleton_morph(doc, global);
  const int c = *morph.skeleton().find(BoneRef{{"central"}, {}});
  const double l0 = morph.skeleton().bones[c].bones[0].length();
  SkeletonPose p;
  for (double f : {0.25, 0.5, 0.75}) {
    morph.pose(f, p);
    EXPECT_NEAR(p.bones[c].length(), (1 - f) * l0, 1e-12);
  }
}

TEST(SkeletonMorph, ParametersFollowARigidRotationOfTheWholeSkeleton) {
  const auto source = test::tube();
  const Eigen::Matrix3d r = Eigen::AngleAxisd(75 * M_PI / 180, Vector3d::UnitY()).toRotationMatrix();
  const auto target = test::same_labels(source, test::transformed(source.mesh(), [&](const Vector3d& p) { return Vector3d(r * p); }));
  const auto ms = build_meta_skeleton(source, target, test::pair_by_name(source, target), {});
  const auto ends = parameterize(ms);
  for (size_t b = 0; b < ms.bones.size(); ++b) {
    SCOPED_TRACE(b);
    if (static_cast<int>(b) == ms.traversal.anchor) {
      EXPECT_NEAR(ends[1][b].rotation.angularDistance(Quaterniond(r) * ends[0][b].rotation), 0, 1e-9);
      continue;
    }
    EXPECT_NEAR((ends[0][b].translation - ends[1][b].translation).norm(), 0, 1e-9);
    EXPECT_NEAR(ends[0][b].rotation.angularDistance(ends[1][b].rotation), 0, 1e-9);
    for (size_t j = 0; j < ends[0][b].lengths.size(); ++j) {
      EXPECT_NEAR(ends[0][b].lengths[j], ends[1][b].lengths[j], 1e-12);
      EXPECT_NEAR(ends[0][b].segment_rotations[j].angularDistance(ends[1][b].segment_rotations[j]), 0, 1e-9);
    }
  }
}

// Property (issue 7): a swinging bone keeps its length at every frame, whatever keyframes rotate or
// move bones, with linear and spline tracks; interpolating skeletal vertex positions would not.
TEST(SkeletonMorph, SwingingBoneKeepsItsLengthUnderRandomKeyframes) {
  const unsigned seed = 20261213;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 40; ++trial) {
    SCOPED_TRACE(testing::Message() << "seed " << seed << " trial " << trial);
    const double angle = 0.3 + 2.6 * unit(rng);
    const Swing swing(angle);
    const auto ms = swing.skeleton();
    const int top = *ms.find(BoneRef{{"top"}, {"top"}});
    ASSERT_NEAR(ms.bones[top].bones[0].length(), ms.bones[top].bones[1].length(), 1e-9);
    const SkeletonMorph plain(ms, {});
    KeyframeSpec keys;
    const int count = static_cast<int>(unit(rng) * 4);
    for (int k = 0; k < count; ++k) {
      const int bone = static_cast<int>(unit(rng) * ms.bones.size()) % static_cast<int>(ms.bones.size());
      const double f = 0.05 + 0.9 * unit(rng);
      if (find_bone_keyframe(keys, ms.bones[bone].ref, f)) continue;
      BoneKeyframe key = unit(rng) < 0.5
                             ? plain.rotate_key(bone, f, Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized())
                             : plain.move_key(bone, f, Vector3d(g(rng), g(rng), g(rng)) * 0.3);
      keys.bones.push_back(key);
    }
    for (CurveKind kind : {CurveKind::kLinear, CurveKind::kSpline}) {
      const SkeletonMorph morph(ms, keys, {kind, kind});
      SkeletonPose pose;
      for (int i = 0; i <= 50; ++i) {
        morph.pose(i / 50.0, pose);
        for (size_t b = 0; b < ms.bones.size(); ++b) {
          const double l0 = ms.bones[b].bones[0].length(), l1 = ms.bones[b].bones[1].length();
          if (std::abs(l0 - l1) > 1e-9) continue;
          double len = 0;
          for (size_t j = 0; j + 1 < pose.bones[b].points.size(); ++j)
            len += (pose.bones[b].points[j + 1] - pose.bones[b].points[j]).norm();
          ASSERT_NEAR(len, l0, 1e-9 * std::max(1.0, l0)) << "bone " << b << " frame " << i / 50.0;
        }
      }
    }
    // Sanity: the same swing by interpolated positions loses length at f = 0.5.
    const auto& b0 = ms.bones[top].bones[0].points;
    const auto& b1 = ms.bones[top].bones[1].points;
    double chord = 0;
    for (size_t j = 0; j + 1 < b0.size(); ++j) chord += (0.5 * (b0[j + 1] + b1[j + 1]) - 0.5 * (b0[j] + b1[j])).norm();
    EXPECT_LT(chord, ms.bones[top].bones[0].length() * std::cos(angle / 2) + 1e-9);
  }
}

// Fig 6.15: one keyframe of the anchor at f = 0.5 turns the whole skeleton there, and is met exactly.
TEST(SkeletonMorph, AnchorKeyframeIsReproducedExactlyAndTurnsEverything) {
  const Swing swing(1.0);
  const auto ms = swing.skeleton();
  const SkeletonMorph plain(ms, {});
  const int anchor = ms.traversal.anchor;
  const Quaterniond turn(Eigen::AngleAxisd(2.0, Vector3d::UnitY()));
  KeyframeSpec keys;
  keys.bones.push_back(plain.rotate_key(anchor, 0.5, turn));
  for (CurveKind kind : {CurveKind::kLinear, CurveKind::kSpline}) {
    const SkeletonMorph keyed(ms, keys, {kind, kind});
    SkeletonPose a, b;
    plain.pose(0.5, a);
    keyed.pose(0.5, b);
    const Vector3d pivot = a.bones[anchor].points.front();
    for (size_t bone = 0; bone < ms.bones.size(); ++bone)
      for (size_t i = 0; i < a.bones[bone].points.size(); ++i)
        EXPECT_NEAR((b.bones[bone].points[i] - (pivot + turn * (a.bones[bone].points[i] - pivot))).norm(), 0, 1e-12);
    // The end frames do not move; an intermediate frame does.
    for (double f : {0.0, 1.0}) {
      plain.pose(f, a);
      keyed.pose(f, b);
      for (size_t bone = 0; bone < ms.bones.size(); ++bone) EXPECT_LT(max_point_error(b.bones[bone], Bone{a.bones[bone].points}), 1e-12);
    }
    plain.pose(0.25, a);
    keyed.pose(0.25, b);
    EXPECT_GT((b.bones[0].points.back() - a.bones[0].points.back()).norm(), 0.1);
  }
}

TEST(SkeletonMorph, MoveAndPoseKeysAreMetExactly) {
  const Swing swing(0.8);
  const auto ms = swing.skeleton();
  const SkeletonMorph plain(ms, {});
  const int top = *ms.find(BoneRef{{"top"}, {"top"}});
  KeyframeSpec keys;
  keys.bones.push_back(plain.move_key(top, 0.3, Vector3d(0.5, 0, 0)));
  const SkeletonMorph moved(ms, keys);
  SkeletonPose a, b;
  plain.pose(0.3, a);
  moved.pose(0.3, b);
  for (size_t i = 0; i < a.bones[top].points.size(); ++i)
    EXPECT_NEAR((b.bones[top].points[i] - a.bones[top].points[i] - Vector3d(0.5, 0, 0)).norm(), 0, 1e-12);
  // A pose key freezes a bone's parameters as they are: the morph is unchanged at every frame.
  KeyframeSpec freeze;
  freeze.bones.push_back(plain.pose_key(top, 0.6));
  const SkeletonMorph frozen(ms, freeze);
  frozen.pose(0.6, b);
  plain.pose(0.6, a);
  EXPECT_LT(max_point_error(b.bones[top], Bone{a.bones[top].points}), 1e-12);
}

TEST(SkeletonMorph, StaleKeyframesWarn) {
  const Swing swing(0.5);
  KeyframeSpec keys;
  keys.bones.push_back({0.5, BoneRef{{"gone"}, {"gone"}}, Vector3d::Zero(), std::nullopt, std::nullopt});
  keys.bones.push_back({0.5, BoneRef{{"top"}, {"top"}}, std::nullopt, std::nullopt, std::vector<SegmentKey>(1)});
  const SkeletonMorph morph(swing.skeleton(), keys);
  ASSERT_EQ(morph.warnings().size(), 2u);
  EXPECT_THAT(morph.warnings()[0], testing::HasSubstr("gone|gone"));
  EXPECT_THAT(morph.warnings()[1], testing::HasSubstr("lists 1 segments"));
}

}  // namespace
}  // namespace mm
