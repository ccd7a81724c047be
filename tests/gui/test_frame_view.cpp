// The frame view (thesis 6.1, Fig 6.3; issue 10) on the T-U demo, driven as a user would: enter the
// view, wait for the meta-mesh, scrub, play, switch the method (a command, undone), export.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/interp/frames.h"
#include "core/interp/stage.h"
#include "core/project/frame_image.h"
#include "core/project/gltf_export.h"
#include "core/project/morph.h"
#include "gui/frame_view.h"
#include "gui/worker.h"
#include "tests/gui/gui_driver.h"

namespace mm::gui::test {
namespace {

// Steps until the frame view shows the frame at its current time, evaluated with `method` if given
// (the meta-mesh, the evaluator and each frame are computed on the worker).
void wait_for_frame(Driver& d, std::optional<InterpolationMethod> method = std::nullopt) {
  FrameView& v = d.app().frame_view();
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(240)) {
    d.frames(1);
    ASSERT_TRUE(v.error().empty()) << v.error();
    const bool settled = v.shown_time() && *v.shown_time() == v.playback().t &&
                         (!method || (v.evaluated_settings() && v.evaluated_settings()->method == *method));
    if (settled && !d.app().busy()) {
      d.frames(2);
      return;
    }
  }
  FAIL() << "the frame view did not show a frame: " << d.app().status();
}

// Clicks a widget without waiting for the editor to be idle (Driver::click waits), after scrolling
// it into view.
void click_now(Driver& d, const std::string& name) {
  d.scroll_into_view(name);
  d.press_widget(name);
}

// Pixels of the frame view's viewport that differ between two screenshots.
int changed_pixels(const Image& a, const Image& b, const Rect& r, float scale) {
  int changed = 0;
  for (int y = static_cast<int>(r.min.y * scale); y < static_cast<int>(r.max.y * scale) && y < a.height; y += 2)
    for (int x = static_cast<int>(r.min.x * scale); x < static_cast<int>(r.max.x * scale) && x < a.width; x += 2) {
      const size_t i = (static_cast<size_t>(y) * a.width + x) * 4;
      int diff = 0;
      for (int c = 0; c < 3; ++c) diff += std::abs(int(a.rgba[i + c]) - int(b.rgba[i + c]));
      if (diff > 30) ++changed;
    }
  return changed;
}

double max_distance(const std::vector<Eigen::Vector3d>& a, std::span<const Eigen::Vector3d> b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, (a[i] - b[i]).norm());
  return m;
}

TEST(FrameView, TUShowsTheMorphAtTheScrubbedTime) {
  Driver d("frame-view-tu");
  d.open(asset("T-U.mmproj"));
  d.app().set_view(ViewKind::kFrame);
  wait_for_frame(d);
  FrameView& v = d.app().frame_view();
  ASSERT_TRUE(v.meta_ready());
  const MetaMesh& meta = *v.meta();
  ASSERT_EQ(v.shown_positions().size(), meta.n_vertices());
  // t = 0 is the source surface exactly.
  EXPECT_EQ(max_distance(v.shown_positions(), meta.source_position), 0.0);
  EXPECT_TRUE(d.has_widget("frame/timeline"));
  EXPECT_TRUE(d.frame_has_content());
  const Image at0 = d.app().screenshot();

  v.set_time(0.5);
  wait_for_frame(d);
  ASSERT_EQ(*v.shown_time(), 0.5);
  // The same positions as the CLI's frames at 0.5 (the project's method: skeleton-guided).
  Document doc = Document::open(asset("T-U.mmproj"));
  const MorphStage stage = compute_morph(doc);
  ASSERT_EQ(stage.result.meta.n_vertices(), meta.n_vertices());
  MorphFrames frames = MorphFrames::of(doc, stage.global, stage.result.meta, interpolation_settings(doc.project()));
  EXPECT_LT(max_distance(v.shown_positions(), frames.positions(0.5)), 1e-9);
  EXPECT_GT(max_distance(v.shown_positions(), meta.source_position), 0.1);
  // And the frame drawn is another one.
  const Image at05 = d.app().screenshot();
  EXPECT_GT(changed_pixels(at0, at05, v.viewport_rect(), d.app().pixel_scale()), 500);

  // Quality samples over t for the current method.
  const QualityCurves& q = v.quality();
  ASSERT_EQ(q.t.size(), 32u);
  EXPECT_GT(q.area.front(), 0);
  EXPECT_GT(q.volume.front(), 0);
  EXPECT_TRUE(d.has_widget("frame/plot/volume"));

  // "Go to frame": 61 frames by default, frame 15 is t = 0.25.
  d.click_widget("frame/goto");
  d.key('A', Modifiers{.ctrl = true});
  d.type("15");
  d.key(key::kEnter);
  d.frames(2);
  EXPECT_DOUBLE_EQ(v.playback().t, 0.25);
  EXPECT_EQ(v.frame(), 15);
}

TEST(FrameView, PlayAdvancesTimeLoopsAndPingPongs) {
  Driver d("frame-view-play");
  d.open(asset("T-U.mmproj"));
  d.app().set_view(ViewKind::kFrame);
  wait_for_frame(d);
  FrameView& v = d.app().frame_view();
  click_now(d, "frame/play");
  EXPECT_TRUE(v.playback().playing);
  d.frames(30);  // half a second of the fixed clock: 15 frames at 30 fps over 60 frames = t 0.25
  EXPECT_GT(v.playback().t, 0.2);
  EXPECT_LT(v.playback().t, 0.3);
  click_now(d, "frame/play");  // pause
  EXPECT_FALSE(v.playback().playing);
  const double paused = v.playback().t;
  d.frames(10);
  EXPECT_EQ(v.playback().t, paused);
  wait_for_frame(d);
  EXPECT_EQ(*v.shown_time(), paused);

  // Loop: past the end it starts again; ping-pong: it turns round.
  v.set_time(0.98);
  v.set_playing(true);
  d.frames(10);
  EXPECT_LT(v.playback().t, 0.5);
  v.playback().ping_pong = true;
  v.set_time(0.98);
  d.frames(10);
  EXPECT_EQ(v.playback().direction, -1);
  EXPECT_LT(v.playback().t, 0.98);
  EXPECT_GT(v.playback().t, 0.9);
  // Without loop it stops at the end.
  v.playback().loop = false;
  v.playback().ping_pong = false;
  v.set_time(0.98);
  d.frames(10);
  EXPECT_FALSE(v.playback().playing);
  EXPECT_EQ(v.playback().t, 1.0);
}

TEST(FrameView, MethodSwitchIsAnUndoableCommand) {
  Driver d("frame-view-method");
  d.open(asset("T-U.mmproj"));
  d.app().set_view(ViewKind::kFrame);
  FrameView& v = d.app().frame_view();
  v.set_time(0.5);
  wait_for_frame(d, InterpolationMethod::kGradient);  // the default method
  const std::vector<Eigen::Vector3d> initial = v.shown_positions();
  const InterpolationSettings before = interpolation_settings(d.doc().project());
  ASSERT_EQ(before.binding, BindingKind::kSmooth);
  ASSERT_NE(before.blend, BlendMode::kNone);
  const size_t commands = d.app().command_log().size();

  d.click_widget("frame/method/linear");
  ASSERT_EQ(d.app().command_log().size(), commands + 1);
  EXPECT_EQ(d.app().command_log().back().name, "Change the interpolation settings");
  EXPECT_EQ(interpolation_settings(d.doc().project()).method, InterpolationMethod::kLinear);
  wait_for_frame(d, InterpolationMethod::kLinear);
  // Linear: halfway between the source and target positions of every meta-vertex.
  const MetaMesh& meta = *v.meta();
  double worst = 0;
  for (size_t i = 0; i < meta.n_vertices(); ++i)
    worst = std::max(worst, (v.shown_positions()[i] - 0.5 * (meta.source_position[i] + meta.target_position[i])).norm());
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(max_distance(v.shown_positions(), initial), 1e-3);

  // Single binding (the skeleton-guided method), then blending off, each a command.
  d.click_widget("frame/method/single");
  EXPECT_EQ(interpolation_settings(d.doc().project()).binding, BindingKind::kSingle);
  EXPECT_EQ(interpolation_settings(d.doc().project()).method, InterpolationMethod::kSkeleton);
  d.click_widget("frame/blend");
  EXPECT_EQ(interpolation_settings(d.doc().project()).blend, BlendMode::kNone);
  wait_for_frame(d, InterpolationMethod::kSkeleton);
  EXPECT_EQ(v.evaluated_settings()->blend, BlendMode::kNone);

  // Double binding (the thesis's): the frame is evaluated with it.
  d.click_widget("frame/method/double");
  EXPECT_EQ(interpolation_settings(d.doc().project()).binding, BindingKind::kDouble);
  wait_for_frame(d, InterpolationMethod::kSkeleton);
  EXPECT_EQ(v.evaluated_settings()->binding, BindingKind::kDouble);

  // Undo four times: the project's settings as they were, and the frame with them.
  for (int i = 0; i < 4; ++i) d.key('Z', Modifiers{.ctrl = true});
  d.frames(2);
  const InterpolationSettings s = interpolation_settings(d.doc().project());
  EXPECT_EQ(s, before);
  wait_for_frame(d, InterpolationMethod::kGradient);
  EXPECT_EQ(*v.evaluated_settings(), s);
  EXPECT_LT(max_distance(v.shown_positions(), initial), 1e-9);
}

// The meta-mesh settings (issues 15 and 16) are commands: the remesh replaces the overlay in the view,
// the maps can be switched back to harmonic, and undo brings the overlay and the maps back.
TEST(FrameView, RemeshAndMapsAreUndoableMetaMeshSettings) {
  Driver d("frame-view-remesh");
  d.open(asset("T-U.mmproj"));
  d.app().set_view(ViewKind::kFrame);
  FrameView& v = d.app().frame_view();
  v.set_time(0.5);
  wait_for_frame(d);
  // The remesh is the default (issue 16).
  EXPECT_EQ(d.doc().project().meta_mesh.mesh, "remeshed");
  const size_t remeshed = v.meta()->n_vertices();
  EXPECT_LE(remeshed, 164u * 3 / 2);
  const size_t commands = d.app().command_log().size();

  d.click_widget("frame/mesh/exact");
  ASSERT_EQ(d.app().command_log().size(), commands + 1);
  EXPECT_EQ(d.app().command_log().back().name, "Change the meta-mesh settings");
  EXPECT_EQ(d.doc().project().meta_mesh.mesh, "exact");
  wait_for_frame(d);
  ASSERT_TRUE(v.meta_ready());
  const size_t exact = v.meta()->n_vertices();
  EXPECT_LT(remeshed, exact / 4);
  EXPECT_EQ(v.shown_positions().size(), exact);

  // Low-distortion maps are the default; the check box turns them off.
  EXPECT_EQ(d.doc().project().maps, "low-distortion");
  d.click_widget("frame/maps/low-distortion");
  EXPECT_EQ(d.doc().project().maps, "harmonic");
  wait_for_frame(d);
  ASSERT_TRUE(v.meta_ready());

  for (int i = 0; i < 2; ++i) d.key('Z', Modifiers{.ctrl = true});
  d.frames(2);
  EXPECT_EQ(d.doc().project().maps, "low-distortion");
  EXPECT_EQ(d.doc().project().meta_mesh.mesh, "remeshed");
  wait_for_frame(d);
  ASSERT_TRUE(v.meta_ready());
  EXPECT_EQ(v.meta()->n_vertices(), remeshed);
}

TEST(FrameView, ShowsTheSkeletonAloneAndExports) {
  Driver d("frame-view-export");
  d.open(asset("T-U.mmproj"));
  d.app().set_view(ViewKind::kFrame);
  FrameView& v = d.app().frame_view();
  v.set_time(0.5);
  wait_for_frame(d);
  const Image both = d.app().screenshot();
  d.click_widget("frame/show/skeleton");
  EXPECT_EQ(v.show(), FrameShow::kSkeleton);
  d.frames(2);
  EXPECT_GT(changed_pixels(both, d.app().screenshot(), v.viewport_rect(), d.app().pixel_scale()), 500);
  d.click_widget("frame/show/both");

  v.playback().frames = 5;
  for (ExportFormat format : {ExportFormat::kObj, ExportFormat::kGlb}) {
    const auto out = d.dir() / (format == ExportFormat::kObj ? "obj" : "glb");
    v.export_format() = format;
    v.export_folder() = out.string();
    d.scroll_into_view("frame/export");
    d.click_widget("frame/export");
    d.idle();
    EXPECT_FALSE(v.exporting());
    EXPECT_FALSE(d.app().status_is_error()) << d.app().status();
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(out)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    if (format == ExportFormat::kObj) {
      EXPECT_EQ(names, (std::vector<std::string>{"frame_0000.obj", "frame_0001.obj", "frame_0002.obj",
                                                 "frame_0003.obj", "frame_0004.obj"}));
    } else {
      ASSERT_EQ(names, std::vector<std::string>{"morph.glb"});
      const GlbContents glb = read_glb(out / "morph.glb");
      EXPECT_EQ(glb.morph_targets, 4);
      ASSERT_EQ(glb.animation.frames.size(), 5u);
      ASSERT_EQ(glb.animation.n_vertices(), v.meta()->n_vertices());
      // Frame 2 of 5 is t = 0.5, the frame shown (float precision).
      EXPECT_LT(max_distance(v.shown_positions(), glb.animation.frames[2]), 1e-4);
    }
  }
}

TEST(FrameView, ACancelledExportLeavesNoFiles) {
  Driver d("frame-view-cancel");
  d.open(asset("T-U.mmproj"));
  d.app().set_view(ViewKind::kFrame);
  FrameView& v = d.app().frame_view();
  wait_for_frame(d);
  v.playback().frames = 400;
  v.export_format() = ExportFormat::kPng;
  const auto out = d.dir() / "png";
  v.export_folder() = out.string();
  click_now(d, "frame/export");
  ASSERT_TRUE(v.exporting());
  click_now(d, "frame/export/cancel");
  d.idle();
  EXPECT_FALSE(v.exporting());
  EXPECT_NE(v.export_result().find("cancelled"), std::string::npos) << v.export_result();
  EXPECT_TRUE(std::filesystem::is_empty(out)) << "files left after a cancelled export";
}

// PNG frames at the size the user chose (for video), one per frame.
TEST(FrameView, PngExportAtAChosenSize) {
  Driver d("frame-view-png");
  d.open(asset("T-U.mmproj"));
  d.app().set_view(ViewKind::kFrame);
  FrameView& v = d.app().frame_view();
  wait_for_frame(d);
  v.playback().frames = 3;
  v.export_format() = ExportFormat::kPng;
  d.frames(2);
  // The Export section is at the end of the panel: scroll down to it.
  ASSERT_TRUE(d.has_widget("frame/export/png-height"));
  d.scroll_into_view("frame/export/png-height");
  // The size is typed into the labelled width and height fields (issue 21, item 9).
  for (const auto& [field, value] : {std::pair{"frame/export/png-width", "320"}, {"frame/export/png-height", "200"}}) {
    ASSERT_TRUE(d.has_widget(field)) << field;
    d.click_widget(field);
    d.key('A', Modifiers{.ctrl = true});
    d.type(value);
    d.key(key::kEnter);
  }
  EXPECT_EQ(v.export_size(), (std::array<int, 2>{320, 200}));
  d.screenshot("png-size.png");
  const auto out = d.dir() / "png";
  v.export_folder() = out.string();
  click_now(d, "frame/export");
  d.idle();
  EXPECT_FALSE(v.exporting());
  for (const char* f : {"frame_0000.png", "frame_0001.png", "frame_0002.png"}) {
    const std::string png = read_text(out / f);
    ASSERT_GT(png.size(), 24u) << f;
    auto be32 = [&](size_t at) {
      return (unsigned(uint8_t(png[at])) << 24) | (unsigned(uint8_t(png[at + 1])) << 16) |
             (unsigned(uint8_t(png[at + 2])) << 8) | unsigned(uint8_t(png[at + 3]));
    };
    EXPECT_EQ(be32(16), 320u) << f;  // IHDR width
    EXPECT_EQ(be32(20), 200u) << f;  // IHDR height
  }
}

// PNG frames are shaded as the editor's mesh shader shades (shaders/mesh.frag.glsl: colour x (0.3 +
// 0.7 diffuse) + a highlight, the light from (-0.3, 0.45, 1) in view space) and null components keep
// the editor's stripes: 6 pixels wide, the dark ones at 0.3 of the colour (issue 21, item 9).
TEST(FrameView, PngFramesShadeAndStripeAsTheEditor) {
  // Two squares facing the camera (the view looks down -z): the left one plain, the right one null.
  const std::vector<Eigen::Vector3d> p = {{-2, -1, 0}, {0, -1, 0}, {0, 1, 0}, {-2, 1, 0},
                                          {0, -1, 0},  {2, -1, 0}, {2, 1, 0}, {0, 1, 0}};
  const std::vector<std::array<int, 3>> tris = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  const Colour c{0.8f, 0.5f, 0.2f};
  const std::vector<Colour> colours(4, c);
  const std::vector<std::uint8_t> striped = {0, 0, 1, 1};
  RasterView view;
  view.radius = 2.2;
  const RgbaImage image = rasterize(tris, p, colours, 400, 200, view, striped);
  auto at = [&](int x, int y) {
    const size_t i = (static_cast<size_t>(y) * image.width + x) * 4;
    return std::array<int, 3>{image.rgba[i], image.rgba[i + 1], image.rgba[i + 2]};
  };
  // The editor's shade of a face that faces the eye.
  const Eigen::Vector3d light = Eigen::Vector3d(-0.3, 0.45, 1).normalized();
  const double spec = std::pow((light + Eigen::Vector3d::UnitZ()).normalized().z(), 48.0) * 0.15;
  for (int k = 0; k < 3; ++k) {
    const double expected = std::clamp(c[k] * (0.3 + 0.7 * light.z()) + spec, 0.0, 1.0) * 255;
    EXPECT_NEAR(at(150, 100)[k], expected, 1.0) << "channel " << k;
  }
  // Along a row of the right square the colour alternates between the plain shade and 0.3 of it,
  // every 6 pixels; the left square is plain throughout.
  std::set<int> left, right;
  int changes = 0;
  // (The squares cover x from 118 to 282: 40.9 pixels a unit.)
  for (int x = 203; x < 279; ++x) {
    right.insert(at(x, 100)[0]);
    changes += at(x, 100)[0] != at(x - 1, 100)[0];
  }
  for (int x = 122; x < 197; ++x) left.insert(at(x, 100)[0]);
  EXPECT_EQ(left.size(), 1u);
  ASSERT_EQ(right.size(), 2u);
  EXPECT_NEAR(*right.begin(), *right.rbegin() * 0.3, 1.5);
  EXPECT_NEAR(changes, 76 / 6, 2);
}

// Every quality plot has a unit and an explanation, and hovering one shows it (issue 21, item 7).
TEST(FrameView, QualityPlotsHaveUnitsAndExplanations) {
  for (const QualityPlot& p : quality_plots()) {
    EXPECT_GT(std::string(p.unit).size(), 0u) << p.label;
    EXPECT_GT(std::string(p.explanation).size(), 40u) << p.label;
  }
  Driver d("frame-view-quality");
  d.open(asset("T-U.mmproj"));
  d.app().set_view(ViewKind::kFrame);
  FrameView& v = d.app().frame_view();
  wait_for_frame(d);
  while (v.quality().empty()) d.frames(1);
  d.frames(2);
  ASSERT_TRUE(d.has_widget("frame/plot/flips"));
  d.scroll_into_view("frame/plot/flips");  // the panel is taller than the window
  d.move(glm::dvec2(d.app().widget_rect("frame/plot/flips")->centre()));
  d.frames(30);
  EXPECT_TRUE(d.app().tooltip_shown()) << "no tooltip over the plot";
  d.screenshot("quality-tooltip.png");
}

// Degraded results are never silent (issues 17, 18, 21): the Warnings list at the top of the Morph
// tab names frames that fold (T-U with the skeleton method on the thesis's harmonic maps folds
// inside the arms, docs/interpolation.md; on the default low-distortion maps it does not) with the
// time of the worst sample.
TEST(FrameView, FoldingFramesAreNamedUnderWarnings) {
  Driver d("frame-view-warnings");
  d.open(asset("T-U.mmproj"));
  d.app().set_view(ViewKind::kFrame);
  FrameView& v = d.app().frame_view();
  wait_for_frame(d);
  d.click_widget("frame/maps/low-distortion");  // off: the harmonic maps
  ASSERT_EQ(d.doc().project().maps, "harmonic");
  wait_for_frame(d);
  d.click_widget("frame/method/smooth");  // the skeleton-guided method folds T-U's arms there
  wait_for_frame(d, InterpolationMethod::kSkeleton);
  while (v.quality().empty()) d.frames(1);
  d.frames(2);
  const auto warnings = v.warnings();
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings.back().find("that neither input has at t = 0."), std::string::npos) << warnings.back();
  EXPECT_NE(warnings.back().find(", most in "), std::string::npos) << "names the component: " << warnings.back();
  EXPECT_TRUE(d.has_widget("frame/warnings"));
  for (const auto& w : warnings) EXPECT_EQ(w.find("guess"), std::string::npos) << w;  // the demo is paired
  d.screenshot("warnings.png");
}

// Two plain meshes, nothing paired: the morph says its correspondence is a guess and what fixes it,
// under Warnings and in the status bar (issue 18, item 5).
TEST(FrameView, AGuessedCorrespondenceIsSaid) {
  Driver d("frame-view-guess");
  d.app().new_from_meshes(asset("T.obj"), asset("U.obj"));
  d.idle();
  d.app().set_view(ViewKind::kFrame);
  FrameView& v = d.app().frame_view();
  wait_for_frame(d);
  while (v.quality().empty()) d.frames(1);
  d.frames(2);
  const auto warnings = v.warnings();
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings.front().find("this correspondence is a guess: no components are paired by you"),
            std::string::npos)
      << warnings.front();
  EXPECT_NE(warnings.front().find("pair at least three features"), std::string::npos);
  EXPECT_NE(d.app().status().find("this correspondence is a guess"), std::string::npos) << d.app().status();
}

// Issue 19: the meta-mesh's computation can be cancelled from the panel without leaving anything of
// it (or an older morph) on screen, and computed again. The worker is held busy by a job of the test
// so that the cancel comes while the meta-mesh's job waits (deterministic; a running job stops after
// its current component pair the same way).
TEST(FrameView, TheMetaMeshCanBeCancelledAndComputedAgain) {
  Driver d("frame-view-meta-cancel");
  d.open(asset("T-U.mmproj"));
  WorkerHold hold(d.app().worker());
  d.app().set_view(ViewKind::kFrame);
  FrameView& v = d.app().frame_view();
  d.frames(3);
  ASSERT_TRUE(d.has_widget("frame/meta/cancel")) << "no Cancel while the meta-mesh is computed";
  click_now(d, "frame/meta/cancel");
  hold.release();
  d.idle();
  EXPECT_TRUE(v.meta_cancelled());
  EXPECT_FALSE(v.meta_ready());
  EXPECT_EQ(v.meta(), nullptr);
  EXPECT_TRUE(v.error().empty()) << v.error();
  EXPECT_FALSE(d.app().status_is_error()) << d.app().status();
  EXPECT_FALSE(v.shown_time());
  d.screenshot("cancelled.png");
  // Computed again on request.
  ASSERT_TRUE(d.has_widget("frame/meta/compute"));
  d.click_widget("frame/meta/compute");
  wait_for_frame(d);
  EXPECT_TRUE(v.meta_ready());
  EXPECT_FALSE(v.meta_cancelled());
}

TEST(FrameView, AFailingStageIsReportedInTheStatusBar) {
  Driver d("frame-view-error");
  for (const char* f : {"T-U.mmproj", "T.obj", "U.obj"}) std::filesystem::copy_file(asset(f), d.dir() / f);
  d.open(d.dir() / "T-U.mmproj");
  // The meta-mesh is computed from the files: without the target mesh its stage fails.
  std::filesystem::remove(d.dir() / "U.obj");
  d.app().set_view(ViewKind::kFrame);
  for (int i = 0; i < 5 && d.app().frame_view().error().empty(); ++i) d.idle();
  EXPECT_TRUE(d.app().status_is_error());
  EXPECT_NE(d.app().status().find("U.obj"), std::string::npos) << d.app().status();
  EXPECT_FALSE(d.app().frame_view().meta_ready());
  EXPECT_FALSE(d.app().frame_view().shown_time());
}

// Tried as a new user would (issue 10): the cow-triceratops morph plays, frame after frame.
TEST(FrameView, CowTriceratopsPlays) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("frame-view-cow");
  d.open(asset("cow-triceratops.mmproj"));
  d.app().set_view(ViewKind::kFrame);
  wait_for_frame(d);
  FrameView& v = d.app().frame_view();
  // The remesh (the default) at about the inputs' size: the cow's 2904 vertices.
  EXPECT_GT(v.meta()->n_vertices(), 2000u);
  EXPECT_LE(v.meta()->n_vertices(), 2904u * 3 / 2);
  auto step_ms = [&](int n) {
    const auto t0 = std::chrono::steady_clock::now();
    d.frames(n);
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / n;
  };
  std::printf("cow-triceratops: %.1f ms per step paused\n", step_ms(20));
  v.set_playing(true);
  std::set<double> shown;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 60; ++i) {
    d.frames(1);
    if (v.shown_time()) shown.insert(*v.shown_time());
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() / 60;
  std::printf("cow-triceratops: %zu distinct frames shown in 60 steps, %.1f ms per step\n", shown.size(), ms);
  EXPECT_GT(shown.size(), 10u);
  v.set_playing(false);
  wait_for_frame(d);
  EXPECT_EQ(*v.shown_time(), v.playback().t);
}

TEST(FrameView, ComparesTwoMethodsSideBySide) {
  Driver d("frame-view-compare");
  d.open(asset("T-U.mmproj"));
  d.app().set_view(ViewKind::kFrame);
  FrameView& v = d.app().frame_view();
  v.set_time(0.5);
  wait_for_frame(d);
  const std::string before = d.doc().text();
  const Image single = d.app().screenshot();
  d.click_widget("frame/compare");  // linear by default
  ASSERT_TRUE(v.compare());
  const auto start = std::chrono::steady_clock::now();
  while (!(v.compare_shown_time() && *v.compare_shown_time() == 0.5 && !d.app().busy())) {
    ASSERT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(120)) << d.app().status();
    d.frames(1);
  }
  d.frames(2);
  ASSERT_EQ(v.compare_evaluated_settings()->method, InterpolationMethod::kLinear);
  const MetaMesh& meta = *v.meta();
  double worst = 0;
  for (size_t i = 0; i < meta.n_vertices(); ++i)
    worst = std::max(worst, (v.compare_shown_positions()[i] -
                             0.5 * (meta.source_position[i] + meta.target_position[i])).norm());
  EXPECT_LT(worst, 1e-9);
  // The project's side is unchanged, and so is the project: the comparison is view state.
  EXPECT_EQ(v.evaluated_settings()->method, InterpolationMethod::kGradient);
  EXPECT_EQ(d.doc().text(), before);
  EXPECT_GT(changed_pixels(single, d.app().screenshot(), v.viewport_rect(), d.app().pixel_scale()), 500);
  d.screenshot("compare.png");
}

// Keyframes of the project are marked on the timeline, and a vertex keyframe moves its vertex there.
TEST(FrameView, KeyframesAreMarkedAndShapeTheFrame) {
  Driver d("frame-view-keys");
  for (const char* f : {"T.obj", "U.obj"}) std::filesystem::copy_file(asset(f), d.dir() / f);
  auto project = nlohmann::json::parse(read_text(asset("T-U.mmproj")));
  project["keyframes"] = {{"vertices", {{{"frame", 0.5}, {"side", "source"}, {"vertex", 0}, {"position", {0, 9, 0}}}}}};
  project["interpolation"] = {{"time_warp", {{"ease_in", 1}, {"ease_out", 1}}}};
  std::ofstream(d.dir() / "keys.mmproj") << project.dump(2);
  d.open(d.dir() / "keys.mmproj");
  d.app().set_view(ViewKind::kFrame);
  FrameView& v = d.app().frame_view();
  v.set_time(0.5);
  wait_for_frame(d);
  EXPECT_EQ(v.keyframe_marks(), std::vector<double>{0.5});
  d.screenshot("keys.png");  // the warp curve and the keyframe's mark on the timeline
  const MetaMesh& meta = *v.meta();
  int keyed = -1;
  for (size_t i = 0; i < meta.n_vertices(); ++i)
    if (meta.source_vertex[i] == 0) keyed = static_cast<int>(i);
  ASSERT_GE(keyed, 0);
  EXPECT_LT((v.shown_positions()[keyed] - Eigen::Vector3d(0, 9, 0)).norm(), 1e-6);
}

// File > Export morph... leads to the frame view.
TEST(FrameView, TheFileMenuLeadsToTheExport) {
  Driver d("frame-view-menu");
  d.open(asset("T-U.mmproj"));
  EXPECT_EQ(d.app().view(), ViewKind::kObject);
  d.click({20, 10});  // File
  d.frames(2);
  ASSERT_TRUE(d.has_widget("menu/export"));
  d.click_widget("menu/export");
  EXPECT_EQ(d.app().view(), ViewKind::kFrame);
  wait_for_frame(d);
  EXPECT_TRUE(d.has_widget("frame/export"));
}

}  // namespace
}  // namespace mm::gui::test
