// Bone, keyframe and interpolation-settings commands: undo, redo, refusal, saving.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/base/error.h"
#include "core/interp/stage.h"
#include "core/project/commands.h"
#include "tests/support.h"

namespace mm {
namespace {

using Eigen::Vector3d;
using testing::HasSubstr;

Document tu() { return Document::open(test::asset("T-U.mmproj")); }

TEST(BoneCommands, EditUndoRedoAndSave) {
  auto doc = tu();
  const Bone automatic = current_bone(doc, Side::kSource, "left");
  doc.execute(std::make_unique<EditBoneCommand>(Side::kSource, "left", MoveSkeletalVertex{1, Vector3d(-1, 2.8, 0)}));
  EXPECT_TRUE(doc.modified());
  Bone edited = current_bone(doc, Side::kSource, "left");
  EXPECT_EQ(edited.points[1], Vector3d(-1, 2.8, 0));
  EXPECT_EQ(edited.points.size(), automatic.points.size());
  doc.execute(std::make_unique<EditBoneCommand>(Side::kSource, "left", InsertSkeletalVertex{1, Vector3d(-0.7, 2.6, 0)}));
  doc.execute(std::make_unique<EditBoneCommand>(Side::kSource, "left", ReverseBone{}));
  edited = current_bone(doc, Side::kSource, "left");
  EXPECT_EQ(edited.points.size(), automatic.points.size() + 1);
  EXPECT_EQ(edited.points.back(), automatic.points.front());
  EXPECT_EQ(doc.undo_name(), "Reverse bone of `left` (source)");
  // Saved and opened again, the bone is the same.
  const auto dir = test::scratch_dir("bone-commands");
  std::filesystem::copy_file(test::asset("T.obj"), dir / "T.obj");
  std::filesystem::copy_file(test::asset("U.obj"), dir / "U.obj");
  doc.save_as(dir / "p.mmproj");
  const auto again = Document::open(dir / "p.mmproj");
  EXPECT_EQ(current_bone(again, Side::kSource, "left"), edited);
  EXPECT_EQ(again.text(), doc.text());
  // The meta-skeleton uses it.
  const auto ms = meta_skeleton(again, compute_global(again), interpolation_spec(again).skeleton);
  const auto& left = ms.bones[*ms.find(BoneRef{{"left"}, {"left"}})];
  EXPECT_FALSE(left.automatic[0]);
  EXPECT_EQ(left.bones[0].points.front(), edited.points.front());
  // Undo everything: back to automatic and an unspecified section.
  doc.undo();
  doc.undo();
  doc.undo();
  EXPECT_TRUE(doc.project().skeleton.is_null());
  EXPECT_EQ(current_bone(doc, Side::kSource, "left"), automatic);
  doc.redo();
  EXPECT_EQ(current_bone(doc, Side::kSource, "left").points[1], Vector3d(-1, 2.8, 0));
  doc.execute(std::make_unique<ResetBoneCommand>(Side::kSource, "left"));
  EXPECT_EQ(current_bone(doc, Side::kSource, "left"), automatic);
  EXPECT_THROW(doc.execute(std::make_unique<ResetBoneCommand>(Side::kSource, "left")), Error);
}

TEST(BoneCommands, RefusalsLeaveTheDocumentAlone) {
  auto doc = tu();
  const std::string before = doc.text();
  EXPECT_THAT([&] { doc.execute(std::make_unique<EditBoneCommand>(Side::kSource, "left", DeleteSkeletalVertex{9})); },
              testing::ThrowsMessage<Error>(HasSubstr("no skeletal vertex 9")));
  EXPECT_THAT([&] { doc.execute(std::make_unique<EditBoneCommand>(Side::kTarget, "nose", ReverseBone{})); },
              testing::ThrowsMessage<Error>(HasSubstr("nose")));
  EXPECT_THROW(doc.execute(std::make_unique<SetSkeletonTraversalCommand>(BoneRef{{"ghost"}, {}}, TraversalOrder::kDepthFirst)), Error);
  EXPECT_EQ(doc.text(), before);
  EXPECT_EQ(doc.history_size(), 0u);
}

TEST(BoneCommands, BonesFollowARename) {
  auto doc = tu();
  doc.execute(std::make_unique<EditBoneCommand>(Side::kTarget, "right", ReverseBone{}));
  const Bone bone = current_bone(doc, Side::kTarget, "right");
  doc.execute(std::make_unique<SetBoneKeyframeCommand>(BoneKeyframe{0.5, {{"right"}, {"right"}}, Vector3d(1, 0, 0), std::nullopt, std::nullopt}));
  doc.execute(std::make_unique<EditDecompositionCommand>(Side::kTarget, RenameEdit{"right", "arm"}));
  EXPECT_EQ(current_bone(doc, Side::kTarget, "arm"), bone);
  EXPECT_EQ(keyframe_spec(doc.project()).bones[0].bone, (BoneRef{{"right"}, {"arm"}}));
  doc.undo();
  EXPECT_EQ(current_bone(doc, Side::kTarget, "right"), bone);
  EXPECT_EQ(keyframe_spec(doc.project()).bones[0].bone, (BoneRef{{"right"}, {"right"}}));
}

TEST(KeyframeCommands, SetReplaceRemove) {
  auto doc = tu();
  const auto global = compute_global(doc);
  const auto morph = skeleton_morph(doc, global);
  const int anchor = morph.skeleton().traversal.anchor;
  const BoneKeyframe key = morph.rotate_key(anchor, 0.5, Eigen::Quaterniond(Eigen::AngleAxisd(2.0, Vector3d::UnitY())));
  doc.execute(std::make_unique<SetBoneKeyframeCommand>(key));
  doc.execute(std::make_unique<SetBoneKeyframeCommand>(morph.move_key(anchor, 0.5, Vector3d(0, 1, 0))));  // replaces
  auto spec = keyframe_spec(doc.project());
  ASSERT_EQ(spec.bones.size(), 1u);
  EXPECT_TRUE(spec.bones[0].translation.has_value());
  EXPECT_FALSE(spec.bones[0].rotation.has_value());
  doc.undo();
  spec = keyframe_spec(doc.project());
  ASSERT_EQ(spec.bones.size(), 1u);
  EXPECT_TRUE(spec.bones[0].rotation.has_value());
  // The document's morph meets it: the anchor's first frame at f = 0.5 is the keyed (world) rotation.
  SkeletonPose pose;
  skeleton_morph(doc, global).pose(0.5, pose);
  EXPECT_LT((pose.bones[anchor].frames[0] - key.rotation->toRotationMatrix()).norm(), 1e-12);
  doc.execute(std::make_unique<RemoveBoneKeyframeCommand>(key.bone, 0.5));
  EXPECT_TRUE(doc.project().keyframes.is_null());
  EXPECT_THROW(doc.execute(std::make_unique<RemoveBoneKeyframeCommand>(key.bone, 0.5)), Error);
  EXPECT_THAT([&] { doc.execute(std::make_unique<SetBoneKeyframeCommand>(BoneKeyframe{1.0, key.bone, Vector3d::Zero(), {}, {}})); },
              testing::ThrowsMessage<Error>(HasSubstr("strictly between")));
  // Vertex keyframes.
  doc.execute(std::make_unique<SetVertexKeyframeCommand>(VertexKeyframe{0.3, Side::kSource, 4, Vector3d(1, 2, 3)}));
  EXPECT_EQ(keyframe_spec(doc.project()).vertices.size(), 1u);
  EXPECT_THAT([&] { doc.execute(std::make_unique<SetVertexKeyframeCommand>(VertexKeyframe{0.3, Side::kSource, 999, Vector3d::Zero()})); },
              testing::ThrowsMessage<Error>(HasSubstr("999")));
  doc.execute(std::make_unique<RemoveVertexKeyframeCommand>(Side::kSource, 4, 0.3));
  EXPECT_TRUE(doc.project().keyframes.is_null());
}

TEST(SettingsCommand, ReplacesAndValidates) {
  auto doc = tu();
  InterpolationSettings s;
  s.binding = BindingKind::kSingle;
  s.time_warp = {1, 1, {}};
  s.component_time_warps.push_back({BoneRef{{"left"}, {"left"}}, TimeWarp{0.5, 0, {}}});
  doc.execute(std::make_unique<SetInterpolationSettingsCommand>(s));
  EXPECT_EQ(interpolation_settings(doc.project()), s);
  doc.undo();
  EXPECT_TRUE(doc.project().interpolation.is_null());
  s.component_time_warps.push_back({BoneRef{{"left"}, {"left"}}, TimeWarp{}});
  EXPECT_THAT([&] { doc.execute(std::make_unique<SetInterpolationSettingsCommand>(s)); },
              testing::ThrowsMessage<Error>(HasSubstr("two time warps")));
  s.component_time_warps.clear();
  s.time_warp = {2, 0, {}};
  EXPECT_THROW(doc.execute(std::make_unique<SetInterpolationSettingsCommand>(s)), Error);
  EXPECT_EQ(doc.history_size(), 0u);
}

}  // namespace
}  // namespace mm

namespace mm {

// The meta-mesh settings command (issues 15 and 16): applied and reverted, and refused with the
// project's own message when a value breaks its rules, leaving the project as it was.
TEST(MetaMeshSettingsCommand, AppliesRevertsAndRefusesBadValues) {
  auto doc = Document::open(test::asset("T-U.mmproj"));
  const Project before = doc.project();
  doc.execute(std::make_unique<SetMetaMeshSettingsCommand>("low-distortion", Project::MetaMeshSpec{"remeshed", 500, 0.001}));
  EXPECT_EQ(doc.project().maps, "low-distortion");
  EXPECT_EQ(doc.project().meta_mesh, (Project::MetaMeshSpec{"remeshed", 500, 0.001}));
  doc.undo();
  EXPECT_EQ(doc.project(), before);
  EXPECT_THAT([&] { doc.execute(std::make_unique<SetMetaMeshSettingsCommand>("conformal", Project::MetaMeshSpec{})); },
              testing::ThrowsMessage<Error>(testing::HasSubstr("unknown patch maps \"conformal\"")));
  EXPECT_THAT([&] { doc.execute(std::make_unique<SetMetaMeshSettingsCommand>("harmonic", Project::MetaMeshSpec{"exact", 0, 0.5})); },
              testing::ThrowsMessage<Error>(testing::HasSubstr("the tolerance is a fraction")));
  EXPECT_EQ(doc.project(), before);
}

}  // namespace mm
