// Keyframe editing in the frame view (thesis 5.5; issue 10 items 2 and 3), driven through the panel's
// fields and buttons: bone keyframes at an intermediate frame, vertex keyframes, the keyframe list
// (retime, delete), time warps, and the walking effect of Fig 6.16 on cow-triceratops.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "core/base/error.h"
#include "core/interp/settings.h"
#include "core/skeleton/spec.h"
#include "gui/frame_view.h"
#include "tests/gui/gui_driver.h"

namespace mm::gui::test {
namespace {

void wait_for_frame(Driver& d) {
  FrameView& v = d.app().frame_view();
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(240)) {
    d.frames(1);
    ASSERT_TRUE(v.error().empty()) << v.error();
    if (v.shown_time() && *v.shown_time() == v.playback().t && v.morph() && !d.app().busy()) {
      d.frames(2);
      return;
    }
  }
  FAIL() << "the frame view did not show a frame: " << d.app().status();
}

// Types a value into a numeric field the panel names.
void enter_value(Driver& d, const std::string& widget, const std::string& value, Modifiers mods = {}) {
  d.click_widget(widget, mods);
  d.key('A', Modifiers{.ctrl = true});
  d.type(value);
  d.key(key::kEnter);
  d.frames(2);
}

int bone_named(const SkeletonMorph& m, const std::string& source) {
  for (size_t b = 0; b < m.bone_count(); ++b)
    if (m.skeleton().bones[b].ref.source == std::vector<std::string>{source}) return static_cast<int>(b);
  return -1;
}

// A meta-bone other than the anchor (its keyframe is relative to its reference bone).
int free_bone(const SkeletonMorph& m) {
  for (size_t b = 0; b < m.bone_count(); ++b)
    if (static_cast<int>(b) != m.skeleton().traversal.anchor && !m.skeleton().bones[b].ref.source.empty())
      return static_cast<int>(b);
  return -1;
}

double max_distance(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, (a[i] - b[i]).norm());
  return m;
}

// Opens T-U in the frame view at t = 0.5 on the keyframe tab.
FrameView& open_keyframes(Driver& d, const char* project = "T-U.mmproj") {
  d.open(asset(project));
  d.app().set_view(ViewKind::kFrame);
  FrameView& v = d.app().frame_view();
  v.set_time(0.5);
  wait_for_frame(d);
  d.click_widget("frame/tab/keyframes");
  EXPECT_EQ(v.panel(), FramePanel::kKeyframes);
  return v;
}

// Turns the selected bone by `degrees` about z at the current frame through the panel.
void turn_selected(Driver& d, double degrees) {
  enter_value(d, "frame/key/axis/x", "0");
  enter_value(d, "frame/key/axis/y", "0");
  enter_value(d, "frame/key/axis/z", "1");
  enter_value(d, "frame/key/angle", cat(degrees));
  d.click_widget("frame/key/apply");
}

TEST(Keyframes, ABoneKeyframeAtHalfwayShapesTheFrameAndIsUndone) {
  Driver d("keyframes-bone");
  FrameView& v = open_keyframes(d);
  const std::string before = d.doc().text();
  const std::vector<Eigen::Vector3d> unkeyed = v.shown_positions();
  const int bone = free_bone(*v.morph());
  ASSERT_GE(bone, 0);
  v.select_bone(bone);
  d.frames(2);
  ASSERT_EQ(v.bone_frame(bone), 0.5);
  const BoneKeyframe expected = v.morph()->pose_key(bone, 0.5);
  turn_selected(d, 40);
  const KeyframeSpec keys = keyframe_spec(d.doc().project());
  ASSERT_EQ(keys.bones.size(), 1u);
  const BoneKeyframe& key = keys.bones[0];
  EXPECT_EQ(key.frame, 0.5);
  EXPECT_EQ(key.bone, v.morph()->skeleton().bones[bone].ref);
  // The rotation changed by the turn; the translation and segments are those of the pose there.
  ASSERT_TRUE(key.rotation && key.translation && key.segments);
  EXPECT_NEAR(key.rotation->angularDistance(*expected.rotation), 40 * M_PI / 180, 1e-6);
  EXPECT_LT((*key.translation - *expected.translation).norm(), 1e-9);

  // The frame at 0.5 is evaluated with the keyframe, which the morph reproduces exactly there.
  wait_for_frame(d);
  const BoneKeyframe now = v.morph()->pose_key(bone, 0.5);
  EXPECT_LT(now.rotation->angularDistance(*key.rotation), 1e-9);
  EXPECT_LT((*now.translation - *key.translation).norm(), 1e-9);
  ASSERT_EQ(now.segments->size(), key.segments->size());
  for (size_t j = 0; j < key.segments->size(); ++j) {
    EXPECT_LT((*now.segments)[j].rotation.angularDistance((*key.segments)[j].rotation), 1e-9);
    EXPECT_NEAR((*now.segments)[j].length, (*key.segments)[j].length, 1e-12);
  }
  EXPECT_GT(max_distance(v.shown_positions(), unkeyed), 0.1);
  EXPECT_EQ(v.keyframe_marks(), std::vector<double>{0.5});
  d.screenshot("bone-key.png");

  d.key('Z', Modifiers{.ctrl = true});
  d.frames(2);
  EXPECT_EQ(d.doc().text(), before);
  wait_for_frame(d);
  EXPECT_LT(max_distance(v.shown_positions(), unkeyed), 1e-9);
}

TEST(Keyframes, TheGizmoRingTurnsTheBone) {
  Driver d("keyframes-gizmo");
  FrameView& v = open_keyframes(d);
  const int bone = free_bone(*v.morph());
  v.select_bone(bone);
  d.frames(2);
  const BoneKeyframe unturned = v.morph()->pose_key(bone, 0.5);
  // The ring around the bone's first skeletal vertex: drag a quarter of the way round it.
  const BonePose pose = [&] {
    SkeletonPose p;
    v.morph()->pose(0.5, p);
    return p.bones[bone];
  }();
  const Rect r = v.viewport_rect();
  const auto c = v.camera().project({pose.points[0].x(), pose.points[0].y(), pose.points[0].z()}, glm::dvec2(r.size()));
  ASSERT_TRUE(c);
  const glm::dvec2 centre = glm::dvec2(r.min) + *c;
  // Press on the ring and move a quarter of the way round without releasing: the meta-skeleton is
  // previewed as the keyframe would pose it (the bone's far end has moved), the project unchanged.
  const glm::dvec2 from = centre + glm::dvec2(0, -60), to = centre + glm::dvec2(60, 0);
  const std::vector<Eigen::Vector3d> unkeyed = v.shown_positions();
  d.move(from);
  d.app().inject(InputEvent::mouse_button(MouseButton::kLeft, true));
  d.frames(1);
  for (int i = 1; i <= 16; ++i) d.move(from + (to - from) * (i / 16.0));
  d.frames(2);
  ASSERT_EQ(v.gizmo_preview().size(), v.morph()->bone_count());
  EXPECT_GT((v.gizmo_preview()[bone].back() - pose.points.back()).norm(), 0.1 * pose.length());
  EXPECT_LT((v.gizmo_preview()[bone].front() - pose.points.front()).norm(), 1e-9) << "it turns about its first skeletal vertex";
  EXPECT_TRUE(keyframe_spec(d.doc().project()).bones.empty());
  // The mesh follows on the worker while the button is held.
  // (The worker may first finish what it was doing, e.g. the quality samples: wait as long as
  // wait_for_frame does.)
  const auto start = std::chrono::steady_clock::now();
  // Until the preview of the last drag position is shown.
  while ((v.frame_pending() || max_distance(v.shown_positions(), unkeyed) < 1e-6) &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(240)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    d.frames(1);
  }
  EXPECT_GT(max_distance(v.shown_positions(), unkeyed), 1e-3) << "the mesh did not follow the drag";
  const std::vector<Eigen::Vector3d> previewed_mesh = v.shown_positions();
  d.screenshot("gizmo-preview.png");
  const std::vector<Eigen::Vector3d> previewed = v.gizmo_preview()[bone];
  d.app().inject(InputEvent::mouse_button(MouseButton::kLeft, false));
  d.idle();
  d.frames(2);
  EXPECT_TRUE(v.gizmo_preview().empty());
  const KeyframeSpec keys = keyframe_spec(d.doc().project());
  ASSERT_EQ(keys.bones.size(), 1u);
  EXPECT_NEAR(keys.bones[0].rotation->angularDistance(*unturned.rotation), M_PI / 2, 0.05);
  // The keyed pose is the previewed one.
  wait_for_frame(d);
  SkeletonPose keyed;
  v.morph()->pose(0.5, keyed);
  ASSERT_EQ(keyed.bones[bone].points.size(), previewed.size());
  for (size_t i = 0; i < previewed.size(); ++i) EXPECT_LT((keyed.bones[bone].points[i] - previewed[i]).norm(), 1e-9) << i;
  EXPECT_LT(max_distance(v.shown_positions(), previewed_mesh), 1e-9) << "the keyed frame is not the previewed one";
  d.screenshot("gizmo.png");
}

TEST(Keyframes, AVertexKeyframeMovesItsVertexAtItsFrame) {
  Driver d("keyframes-vertex");
  FrameView& v = open_keyframes(d);
  const MetaMesh& meta = *v.meta();
  int vertex = -1;
  for (size_t i = 0; i < meta.n_vertices() && vertex < 0; ++i)
    if (meta.source_vertex[i] >= 0) vertex = static_cast<int>(i);
  ASSERT_GE(vertex, 0);
  v.select_vertex(vertex);
  d.frames(2);
  const Eigen::Vector3d was = v.shown_positions()[vertex];
  enter_value(d, "frame/vkey/move/y", "1.5");
  d.click_widget("frame/vkey/apply");
  const KeyframeSpec keys = keyframe_spec(d.doc().project());
  ASSERT_EQ(keys.vertices.size(), 1u);
  EXPECT_EQ(keys.vertices[0].side, Side::kSource);
  EXPECT_EQ(keys.vertices[0].vertex, meta.source_vertex[vertex]);
  EXPECT_EQ(keys.vertices[0].frame, 0.5);
  wait_for_frame(d);
  EXPECT_LT((v.shown_positions()[vertex] - (was + Eigen::Vector3d(0, 1.5, 0))).norm(), 1e-6);
}

TEST(Keyframes, DraggingTheVertexHandleKeysTheVertexWhereItIsDropped) {
  Driver d("keyframes-vertex-drag");
  FrameView& v = open_keyframes(d);
  const MetaMesh& meta = *v.meta();
  const Rect r = v.viewport_rect();
  const glm::dvec2 vp(r.size());
  // A vertex of an original vertex whose handle lies well inside the viewport.
  int vertex = -1;
  glm::dvec2 at;
  for (size_t i = 0; i < meta.n_vertices() && vertex < 0; ++i) {
    if (meta.source_vertex[i] < 0) continue;
    const Eigen::Vector3d& p = v.shown_positions()[i];
    const auto s = v.camera().project({p.x(), p.y(), p.z()}, vp);
    if (s && s->x > 100 && s->y > 100 && s->x < vp.x - 100 && s->y < vp.y - 100) {
      vertex = static_cast<int>(i);
      at = *s;
    }
  }
  ASSERT_GE(vertex, 0);
  v.select_vertex(vertex);
  d.frames(2);
  const Eigen::Vector3d was = v.shown_positions()[vertex];
  const glm::dvec2 from = glm::dvec2(r.min) + at, to = from + glm::dvec2(40, -30);
  d.drag(from, to, MouseButton::kLeft, 12);
  d.frames(2);
  const KeyframeSpec keys = keyframe_spec(d.doc().project());
  ASSERT_EQ(keys.vertices.size(), 1u) << "the drag made no vertex keyframe";
  EXPECT_EQ(keys.vertices[0].vertex, meta.source_vertex[vertex]);
  EXPECT_EQ(keys.vertices[0].frame, 0.5);
  EXPECT_TRUE(keys.bones.empty()) << "the drag turned the view or a bone instead";
  // Dropped under the mouse: the keyed position projects where the drag ended, at the vertex's depth.
  const Eigen::Vector3d& key = keys.vertices[0].position;
  const auto s = v.camera().project({key.x(), key.y(), key.z()}, vp);
  ASSERT_TRUE(s);
  EXPECT_LT(glm::distance(glm::dvec2(r.min) + *s, to), 1.0);
  EXPECT_GT((key - was).norm(), 1e-3);
  wait_for_frame(d);
  EXPECT_LT((v.shown_positions()[vertex] - key).norm(), 1e-6);
  d.screenshot("vertex-drag.png");
  // Undo takes the keyframe back.
  d.key('Z', Modifiers{.ctrl = true});
  d.frames(2);
  EXPECT_TRUE(keyframe_spec(d.doc().project()).vertices.empty());
}

TEST(Keyframes, TheListRetimesAndDeletes) {
  Driver d("keyframes-list");
  FrameView& v = open_keyframes(d);
  d.frames(2);
  // Choosing a meta-bone keeps the fields where they were (the line under the choice is reserved),
  // so the next click lands where the user aimed.
  ASSERT_TRUE(d.has_widget("frame/key/axis/x"));
  const Rect axis_before = *d.app().widget_rect("frame/key/axis/x");
  v.select_bone(bone_named(*v.morph(), "left"));
  d.frames(2);
  const Rect axis_after = *d.app().widget_rect("frame/key/axis/x");
  EXPECT_EQ(axis_before.min, axis_after.min);
  turn_selected(d, 30);
  ASSERT_EQ(keyframe_spec(d.doc().project()).bones.size(), 1u);
  d.frames(2);
  ASSERT_TRUE(d.has_widget("frame/keys/retime/0"));
  const size_t commands = d.app().command_log().size();
  // The list speaks in frame numbers, as the timeline does: frame 15 of 0..60 is a quarter of the morph.
  ASSERT_EQ(v.playback().frames, 61);
  EXPECT_EQ(v.frame_text(0.5), "30");
  EXPECT_EQ(v.frame_text(0.125), "7.50");
  enter_value(d, "frame/keys/retime/0", "15");
  ASSERT_EQ(d.app().command_log().size(), commands + 1);  // one undo step
  KeyframeSpec keys = keyframe_spec(d.doc().project());
  ASSERT_EQ(keys.bones.size(), 1u);
  EXPECT_EQ(keys.bones[0].frame, 0.25);
  d.frames(2);
  EXPECT_EQ(v.keyframe_marks(), std::vector<double>{0.25});
  // Selecting the row goes to its frame.
  d.click_widget("frame/keys/row/0");
  EXPECT_DOUBLE_EQ(v.playback().t, 0.25);
  d.key('Z', Modifiers{.ctrl = true});
  d.frames(2);
  EXPECT_EQ(keyframe_spec(d.doc().project()).bones.at(0).frame, 0.5);
  d.click_widget("frame/keys/delete/0");
  EXPECT_TRUE(keyframe_spec(d.doc().project()).empty());
}

TEST(Keyframes, EaseInOutChangesTheFrameAtAQuarter) {
  Driver d("keyframes-warp");
  FrameView& v = open_keyframes(d);
  v.set_time(0.25);
  wait_for_frame(d);
  const std::vector<Eigen::Vector3d> linear = v.shown_positions();
  d.click_widget("frame/tab/warp");
  d.click_widget("frame/warp/ease");
  d.frames(2);
  TimeWarp w = interpolation_settings(d.doc().project()).time_warp;
  EXPECT_EQ(w.ease_in, 0.5);
  EXPECT_EQ(w.ease_out, 0.5);
  enter_value(d, "frame/warp/ease_in", "1", Modifiers{.ctrl = true});
  w = interpolation_settings(d.doc().project()).time_warp;
  EXPECT_NEAR(w.ease_in, 1, 1e-6);
  EXPECT_LT(w(0.25), 0.2);
  wait_for_frame(d);
  EXPECT_GT(max_distance(v.shown_positions(), linear), 0.05);
  d.screenshot("warp.png");

  // A per-component warp: a curve for one meta-bone.
  v.set_warp_target(bone_named(*v.morph(), "left"));
  d.frames(2);
  d.click_widget("frame/warp/curve");
  d.frames(2);
  const auto& cw = interpolation_settings(d.doc().project()).component_time_warps;
  ASSERT_EQ(cw.size(), 1u);
  EXPECT_EQ(cw[0].warp.curve.size(), 5u);
}

// Fig 6.16: two leg keyframes at the middle of cow-triceratops make the front legs swing, one
// forwards and one backwards, at the frames around it.
TEST(Keyframes, TwoLegKeyframesMakeTheCowWalk) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("keyframes-walk");
  FrameView& v = open_keyframes(d, "cow-triceratops.mmproj");
  const int left = bone_named(*v.morph(), "leg-front-left"), right = bone_named(*v.morph(), "leg-front-right");
  ASSERT_GE(left, 0);
  ASSERT_GE(right, 0);
  auto tips = [&](double t) {
    SkeletonPose p;
    v.morph()->pose(t, p);
    return std::pair{p.bones[left].points.back(), p.bones[right].points.back()};
  };
  const auto plain_half = tips(0.5), plain_quarter = tips(0.3);
  // The cow faces +x with y up: turning a leg about +z swings its foot forwards.
  v.select_bone(left);
  d.frames(2);
  turn_selected(d, 35);
  v.select_bone(right);
  d.frames(2);
  turn_selected(d, -35);
  ASSERT_EQ(keyframe_spec(d.doc().project()).bones.size(), 2u);
  wait_for_frame(d);
  const auto half = tips(0.5), quarter = tips(0.3);
  EXPECT_GT(half.first.x() - plain_half.first.x(), 0.3);
  EXPECT_LT(half.second.x() - plain_half.second.x(), -0.3);
  EXPECT_GT(quarter.first.x() - plain_quarter.first.x(), 0.1);
  EXPECT_LT(quarter.second.x() - plain_quarter.second.x(), -0.1);
  d.move(glm::dvec2(v.viewport_rect().max) - glm::dvec2(8, 8));  // no tooltip in the picture
  d.frames(2);
  d.screenshot("walk.png");
  if (const char* out = std::getenv("MM_DOCS_IMAGES"); out && *out)
    std::filesystem::copy_file(d.dir() / "walk.png", std::filesystem::path(out) / "frame-view-keyframes.png",
                               std::filesystem::copy_options::overwrite_existing);
}

}  // namespace
}  // namespace mm::gui::test
