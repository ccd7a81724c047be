// The object view's skeletons (issue 8, thesis 5.2-5.3): bones drawn over both meshes, a skeletal
// vertex dragged in the view becomes an undoable bone edit, and the skeleton-morph preview over f.
#include <gtest/gtest.h>

#include "core/project/project.h"
#include "core/skeleton/spec.h"
#include "tests/gui/gui_driver.h"

using namespace mm;
using namespace mm::gui;
using namespace mm::gui::test;

namespace {

// Turns the bones on and waits (a bounded number of frames) until those of the current revision
// are shown.
const SkeletonResult& skeletons_of(Driver& d) {
  d.view().skeletons().show = true;
  for (int i = 0; i < 200; ++i) {
    const auto* r = d.view().skeletons().result();
    if (r && r->revision == d.doc().revision()) return *r;
    d.frames(1);
  }
  ADD_FAILURE() << "the skeletons never arrived";
  static const SkeletonResult none;
  return none;
}

int bone_index(const SkeletonResult& r, int side, const std::string& name) {
  for (size_t i = 0; i < r.names[side].size(); ++i)
    if (r.names[side][i] == name) return static_cast<int>(i);
  return -1;
}

}  // namespace

TEST(Skeletons, BonesOfEveryComponentAreDrawn) {
  Driver d("skeletons-drawn");
  d.open(asset("T-U.mmproj"));
  const SkeletonResult& r = skeletons_of(d);
  EXPECT_EQ(r.skeletons[0].bones.size(), 3u);  // the T: left, central, right
  EXPECT_EQ(r.skeletons[1].bones.size(), 2u);  // the U: left, right
  ASSERT_TRUE(r.morph) << r.morph_error;
  d.frames(2);
  // The tip of the T's left bone is drawn in the bone colour (yellow: red and green well above blue).
  const int b = bone_index(r, 0, "left");
  ASSERT_GE(b, 0);
  const auto local = d.view().project(0, r.skeletons[0].bones[b].points.back());
  ASSERT_TRUE(local);
  const glm::dvec2 at = glm::dvec2(d.view().side(0).rect.min) + *local;
  const Rgb c = d.pixel(at);
  EXPECT_GT(c[0], 150) << c[0] << " " << c[1] << " " << c[2];
  EXPECT_GT(c[1], 120);
  EXPECT_LT(c[2], c[1] - 40);
  d.screenshot("bones.png");
}

TEST(Skeletons, DraggingASkeletalVertexIsAnUndoableBoneEdit) {
  Driver d("skeletons-drag");
  d.open(asset("T-U.mmproj"));
  const std::string before = project_text(d.doc().project());
  const SkeletonResult& r = skeletons_of(d);
  const int b = bone_index(r, 0, "left");
  ASSERT_GE(b, 0);
  const Eigen::Vector3d tip = r.skeletons[0].bones[b].points.back();
  const size_t tip_index = r.skeletons[0].bones[b].points.size() - 1;
  const auto local = d.view().project(0, tip);
  ASSERT_TRUE(local);
  const glm::dvec2 from = glm::dvec2(d.view().side(0).rect.min) + *local;
  const auto camera_before = d.view().side(0).camera;
  d.drag(from, from + glm::dvec2(0, -40));
  // The camera did not turn: the drag moved the vertex.
  EXPECT_TRUE(d.view().side(0).camera.same_view(camera_before));
  const SkeletonSpec spec = skeleton_spec(d.doc().project());
  ASSERT_TRUE(spec.bones[0].count("left")) << d.app().status();
  const Bone& edited = spec.bones[0].at("left");
  ASSERT_EQ(edited.points.size(), tip_index + 1);
  EXPECT_GT(edited.points.back().y(), tip.y() + 0.05);  // dragged up on the screen: up in the world
  // The skeletons follow the edit, and undo restores the automatic bone.
  const SkeletonResult& after = skeletons_of(d);
  EXPECT_FALSE(after.skeletons[0].automatic[b]);
  d.key('Z', Modifiers{.ctrl = true});
  d.frames(2);
  EXPECT_EQ(project_text(d.doc().project()), before);
}

TEST(Skeletons, PreviewShowsTheSkeletonMorphAtF) {
  Driver d("skeletons-preview");
  d.open(asset("T-U.mmproj"));
  const SkeletonResult& r = skeletons_of(d);
  ASSERT_TRUE(r.morph) << r.morph_error;
  SkeletonEditor& sk = d.view().skeletons();
  sk.preview = true;
  sk.f = 0.0;
  d.frames(2);
  const auto at0 = sk.pose().bones;
  sk.f = 0.5;
  d.frames(2);
  const auto at_half = sk.pose().bones;
  ASSERT_EQ(at_half.size(), r.morph->bone_count());
  ASSERT_EQ(at0.size(), at_half.size());
  // At f = 0 the pose is the source skeleton; at f = 0.5 some bone has moved.
  double moved = 0;
  for (size_t b = 0; b < at0.size(); ++b)
    for (size_t i = 0; i < std::min(at0[b].points.size(), at_half[b].points.size()); ++i)
      moved = std::max(moved, (at0[b].points[i] - at_half[b].points[i]).norm());
  EXPECT_GT(moved, 0.1);
  EXPECT_TRUE(d.frame_has_content());
  d.screenshot("preview.png");
  // Playing advances f.
  sk.play = true;
  const double f = sk.f;
  d.frames(10);
  EXPECT_NE(sk.f, f);
}

// Ticking "Show bones" leaves "Preview morph" where it was, also with the panel scrolled to its end
// where the Skeletons section is (issue 21, item 6).
TEST(Skeletons, TickingShowBonesDoesNotMovePreviewMorph) {
  Driver d("skeletons-stable");
  d.open(asset("T-U.mmproj"));
  // Scroll the Correspondence panel to its end.
  ASSERT_TRUE(d.has_widget("skeletons/preview"));
  const Rect box = *d.app().widget_rect("skeletons/preview");
  d.move({box.centre().x, box.min.y - 30});
  for (int i = 0; i < 10; ++i) {
    d.app().inject(InputEvent::scroll(0, -5));
    d.frames(2);
  }
  const Rect before = *d.app().widget_rect("skeletons/preview");
  d.click_widget("skeletons/show");
  ASSERT_TRUE(d.view().skeletons().show);
  // Every frame until the bones arrived, and after.
  for (int i = 0; i < 200 && !(d.view().skeletons().result() && !d.app().busy()); ++i) {
    d.frames(1);
    EXPECT_EQ(d.app().widget_rect("skeletons/preview")->min, before.min) << "frame " << i;
  }
  d.frames(3);
  EXPECT_EQ(d.app().widget_rect("skeletons/preview")->min, before.min);
}

// The skeleton-morph preview is framed in the source view when it starts, and again by F and by
// Frame all after the camera moved: every skeletal vertex of the preview over the whole morph is
// inside the viewport (issue 21, item 5).
TEST(Skeletons, ThePreviewIsFramedAndFReframesIt) {
  Driver d("skeletons-frame");
  d.open(asset("T-U.mmproj"));
  const SkeletonResult& r = skeletons_of(d);
  ASSERT_TRUE(r.morph) << r.morph_error;
  SkeletonEditor& sk = d.view().skeletons();
  auto all_inside = [&] {
    const Rect view = *d.app().widget_rect("viewport/source");
    const glm::dvec2 size(view.size());
    const ArcballCamera& camera = d.view().side(kSourceSide).camera;
    int outside = 0;
    for (const auto& p : sk.preview_extent()) {
      const auto q = camera.project(glm::dvec3(p.x(), p.y(), p.z()), size);
      if (!q || q->x < 0 || q->y < 0 || q->x > size.x || q->y > size.y) ++outside;
    }
    return outside;
  };
  ASSERT_FALSE(sk.preview_extent().empty());
  d.click_widget("skeletons/preview");
  ASSERT_TRUE(sk.preview);
  d.frames(2);
  EXPECT_EQ(all_inside(), 0) << "the preview starts outside the source view";
  // Zoom far in: most of the preview leaves the view; F brings it back.
  const Rect view = *d.app().widget_rect("viewport/source");
  d.move(glm::dvec2(view.centre()));
  for (int i = 0; i < 6; ++i) {
    d.app().inject(InputEvent::scroll(0, 4));
    d.frames(1);
  }
  d.frames(2);
  ASSERT_GT(all_inside(), 0) << "zooming in did not move the preview out of view";
  d.key('F');
  d.frames(2);
  EXPECT_EQ(all_inside(), 0) << "F did not frame the preview";
  for (int i = 0; i < 6; ++i) {
    d.app().inject(InputEvent::scroll(0, 4));
    d.frames(1);
  }
  d.frames(2);
  ASSERT_GT(all_inside(), 0);
  d.click_widget("display/frame");
  d.frames(2);
  EXPECT_EQ(all_inside(), 0) << "Frame all did not frame the preview";
  d.screenshot("preview-framed.png");
}
