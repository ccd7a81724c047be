// The screenshots of docs/user-guide.md, made by driving the editor as the guide describes. They are
// written to the test's scratch folder on every run (so the guide's steps keep working), and into
// the folder named by $MM_DOCS_IMAGES when it is set:
//   MM_DOCS_IMAGES=$PWD/docs/images xvfb-run -a build-gui/tests/gui/test_gui_editor --gtest_filter='Docs.*'
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>

#include "gui/frame_view.h"
#include "tests/gui/gui_driver.h"

namespace mm::gui::test {
namespace {

// Moves the mouse to an empty corner of the source viewport, where it shows no tooltip.
void rest(Driver& d) {
  const Rect view = *d.app().widget_rect("viewport/source");
  d.move({view.min.x + 8, view.max.y - 8});
}

void publish(const Driver& d, const std::string& file) {
  d.screenshot(file);
  ASSERT_TRUE(d.frame_has_content()) << file;
  if (const char* out = std::getenv("MM_DOCS_IMAGES"); out && *out) {
    std::filesystem::create_directories(out);
    std::filesystem::copy_file(d.dir() / file, std::filesystem::path(out) / file,
                               std::filesystem::copy_options::overwrite_existing);
  }
}

TEST(Docs, ObjectViewScreenshots) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("docs");
  d.open(asset("T-U.mmproj"));
  d.view().display().names = true;
  d.frames(2);
  publish(d, "object-view-t-u.png");

  // Pairing: undo <left, left>, select left-T; its candidate on U blinks.
  d.view().display().names = false;
  d.click_widget("history/undo/0");
  d.click(d.where(0, "left"));
  rest(d);
  // Catch the blinking candidate at its brightest: find the brightest frame of one period (0.8 s of
  // the fixed clock), then come back to it a period later.
  const glm::dvec2 u_left = d.where(1, "left");
  int brightest = 0, best = -1;
  for (int i = 0; i < 48; ++i) {
    d.frames(1);
    const Rgb c = d.pixel(u_left);
    if (c[0] + c[1] + c[2] > best) best = c[0] + c[1] + c[2], brightest = i;
  }
  d.frames(brightest + 1);
  publish(d, "pairing-selection.png");
  d.click(d.where(1, "left"), Modifiers{.shift = true});
  d.key(key::kEnter);

  // A pairing that fails the connectivity check.
  d.click(d.where(0, "right"));
  d.click(d.where(1, "left"), Modifiers{.shift = true});
  d.key(key::kEnter);
  rest(d);
  d.frames(2);
  publish(d, "pairing-warning.png");
  d.click_widget("pairing/cancel");
  d.key(key::kEscape);

  // Cutting U's left arm: the preview.
  d.click_widget("tool/cut");
  const glm::dvec2 p = d.where(1, "left");
  const Rect view = *d.app().widget_rect("viewport/target");
  d.drag({view.min.x + 4, p.y - 10}, {p.x + 20, p.y + 10});
  rest(d);
  d.frames(2);
  publish(d, "cut-preview.png");
  d.key(key::kEscape);
  d.click_widget("tool/select");

  // The file dialog.
  d.key('O', Modifiers{.ctrl = true});
  d.frames(2);
  publish(d, "file-dialog.png");
  d.click_widget("file-dialog/cancel");

  Driver e("docs-cow");
  e.open(asset("cow-triceratops.mmproj"));
  e.frames(2);
  publish(e, "object-view-cow-triceratops.png");

  // Assigning a component on the cow's body: picks and the live path.
  e.click_widget("tool/assign");
  const glm::dvec2 c = e.where(0, "body");
  for (int i = 0; i < 6; ++i) e.click(c + 40.0 * glm::dvec2(std::cos(M_PI * i / 3), -std::sin(M_PI * i / 3)));
  e.move(c + glm::dvec2(25, 25));
  e.frames(2);
  publish(e, "assign-path.png");
  e.key(key::kEscape);
  e.click_widget("tool/select");

  // A merge that removes a constraint, with its note in the history.
  e.click(e.where(0, "body"));
  e.click(e.where(0, "tail"), Modifiers{.shift = true});
  e.click_widget("merge/source");
  rest(e);
  e.frames(2);
  publish(e, "merge-note.png");
}

// Automatic parts, pairs and features (docs/user-guide.md): the plain cow and triceratops from File >
// New with its defaults, cut into parts, paired by kind, their names shown.
TEST(Docs, AutoPrepareScreenshot) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("docs-auto-prepare");
  d.app().new_from_meshes(asset("cow.obj"), asset("triceratops.obj"), true, true);
  d.idle();
  ASSERT_NE(d.app().document(), nullptr) << d.app().status();
  ASSERT_EQ(d.doc().undo_name(), "Auto-prepare") << d.app().status();
  d.view().display().names = true;
  rest(d);
  d.frames(3);
  publish(d, "auto-prepare.png");
}

// Placing the target (docs/user-guide.md, "Placing the target onto the source"): the triceratops
// aligned onto the cow, with the cow's edges over it.
TEST(Docs, PlacementScreenshot) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("docs-placement");
  d.open(asset("cow-triceratops.mmproj"));
  d.scroll_into_view("placement/show-source");  // the section is at the end of the Tools panel
  d.click_widget("placement/align");
  d.idle();
  ASSERT_FALSE(d.doc().project().target.placement.is_identity()) << d.app().status();
  d.view().placement().set_show_source(true);
  rest(d);
  d.frames(2);
  publish(d, "placement-cow-triceratops.png");
}

// The frame view (docs/user-guide.md, "The frame view"): the T-U morph halfway, mesh and meta-skeleton.
TEST(Docs, FrameViewScreenshot) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("docs-frame");
  d.open(asset("T-U.mmproj"));
  d.app().set_view(ViewKind::kFrame);
  FrameView& v = d.app().frame_view();
  v.set_time(0.5);
  const auto start = std::chrono::steady_clock::now();
  while (!(v.shown_time() && *v.shown_time() == 0.5 && !d.app().busy())) {
    ASSERT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(240)) << d.app().status();
    ASSERT_TRUE(v.error().empty()) << v.error();
    d.frames(1);
  }
  const Rect view = v.viewport_rect();
  d.move({view.max.x - 8, view.min.y + 40});
  d.frames(2);
  publish(d, "frame-view.png");

  Driver e("docs-frame-cow");
  e.open(asset("cow-triceratops.mmproj"));
  e.app().set_view(ViewKind::kFrame);
  FrameView& w = e.app().frame_view();
  w.set_time(0.5);
  while (!(w.shown_time() && *w.shown_time() == 0.5 && !e.app().busy())) {
    ASSERT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(400)) << e.app().status();
    ASSERT_TRUE(w.error().empty()) << w.error();
    e.frames(1);
  }
  e.move({view.max.x - 8, view.min.y + 40});
  e.frames(2);
  publish(e, "frame-view-cow-triceratops.png");
}

}  // namespace
}  // namespace mm::gui::test
