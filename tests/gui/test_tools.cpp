// The object view's tools, driven through the UI: the pairing validity warning (4.1.5), cut by plane
// (Algorithm A.1), assign a component (A.2), pass triangles, merge, rename, and refused edits.
#include <gtest/gtest.h>

#include <limits>
#include <set>

#include "core/base/error.h"
#include "core/mesh/mesh.h"
#include "tests/gui/gui_driver.h"

namespace mm::gui::test {
namespace {

using Rows = std::vector<std::vector<std::string>>;

std::set<std::string> names(const Document& doc, Side side) {
  std::set<std::string> out;
  for (const auto& c : doc.model(side).decomposition.components()) out.insert(c.name);
  return out;
}

TEST(Tools, APairingThatFailsTheConnectivityCheckWarnsFirst) {
  Driver d("tools-warning");
  d.open(asset("T-U.mmproj"));
  // right-T lies in the leaf of <right, right>, left-U in that of <left, left>: not similar.
  d.click(d.where(0, "right"));
  d.click(d.where(1, "left"), Modifiers{.shift = true});
  d.key(key::kEnter);
  ASSERT_TRUE(d.view().pending_pairing());
  EXPECT_NE(d.view().pending_pairing()->warning.find("left"), std::string::npos) << d.view().pending_pairing()->warning;
  EXPECT_EQ(d.constraints().size(), 2u);  // nothing applied yet
  d.screenshot("pairing-warning.png");
  d.click_widget("pairing/cancel");
  EXPECT_FALSE(d.view().pending_pairing());
  EXPECT_EQ(d.constraints().size(), 2u);
  // The user may insist.
  d.key(key::kEnter);
  ASSERT_TRUE(d.view().pending_pairing());
  d.click_widget("pairing/anyway");
  ASSERT_EQ(d.constraints(), (Rows{{"left", "|", "left"}, {"right", "|", "right"}, {"right", "|", "left"}}));

  // A similar pairing goes through without a question.
  d.click_widget("history/undo/2");
  d.click_widget("history/undo/0");
  d.click(d.where(0, "left"));
  d.click(d.where(1, "left"), Modifiers{.shift = true});
  d.key(key::kEnter);
  EXPECT_FALSE(d.view().pending_pairing());
  EXPECT_EQ(d.constraints(), (Rows{{"right", "|", "right"}, {"left", "|", "left"}}));
}

TEST(Tools, CutByDrawingALineWithAPreview) {
  Driver d("tools-cut");
  d.open(asset("T-U.mmproj"));
  d.click_widget("tool/cut");
  ASSERT_EQ(d.view().tool(), Tool::kCut);
  // A horizontal line across U's left arm, starting outside the mesh.
  const glm::dvec2 p = d.where(1, "left");
  const Rect view = *d.app().widget_rect("viewport/target");
  d.drag({view.min.x + 4, p.y}, {p.x + 15, p.y});
  const CutState& cut = d.view().cut();
  ASSERT_TRUE(cut.active()) << d.app().status();
  EXPECT_EQ(cut.component, d.id(1, "left"));
  ASSERT_TRUE(cut.error.empty()) << cut.error;
  ASSERT_FALSE(cut.computing);
  EXPECT_GT(cut.above_faces, 0);
  EXPECT_GT(cut.below_faces, 0);
  EXPECT_EQ(cut.above_faces + cut.below_faces, 162);
  // The seed is the centroid of a triangle the plane crosses (Algorithm A.1 floods the crossed
  // triangles from the one nearest the seed).
  {
    const Decomposition& dec = d.doc().model(Side::kTarget).decomposition;
    bool on_a_crossing = false;
    for (const auto& strip : dec.plane_crossings(cut.component, Plane{cut.point, cut.normal}))
      for (FaceHandle f : strip) on_a_crossing |= (face_centroid(dec.mesh(), f) - cut.seed).norm() < 1e-12;
    EXPECT_TRUE(on_a_crossing);
  }
  // The preview shows the two parts in the part colours; the project is unchanged.
  EXPECT_EQ(d.doc().model(Side::kTarget).decomposition.components().size(), 2u);
  d.screenshot("cut-preview.png");

  // Flip swaps which part holds the crossed triangles.
  const int above = cut.above_faces;
  d.click_widget("cut/flip");
  EXPECT_NE(d.view().cut().above_faces, above);
  d.click_widget("cut/flip");
  EXPECT_EQ(d.view().cut().above_faces, above);

  d.key(key::kEnter);
  EXPECT_FALSE(d.view().cut().active());
  EXPECT_EQ(names(d.doc(), Side::kTarget), (std::set<std::string>{"left-1", "left-2", "right"}));
  // The constraint on `left` now names both parts (4.1.4.2).
  const auto rows = d.constraints();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(std::set<std::string>(rows[0].begin() + 2, rows[0].end()), (std::set<std::string>{"left-1", "left-2"}));
  d.key('Z', Modifiers{.ctrl = true});
  EXPECT_EQ(names(d.doc(), Side::kTarget), (std::set<std::string>{"left", "right"}));
}

TEST(Tools, ALineThatMissesTheComponentIsRefusedInTheStatusBar) {
  Driver d("tools-cut-miss");
  d.open(asset("T-U.mmproj"));
  d.click_widget("tool/cut");
  const Rect view = *d.app().widget_rect("viewport/target");
  const std::string before = d.doc().text();
  d.drag({view.min.x + 5, view.min.y + 40}, {view.min.x + 60, view.min.y + 45});  // the empty corner
  EXPECT_FALSE(d.view().cut().active());
  EXPECT_TRUE(d.app().status_is_error());
  EXPECT_NE(d.app().status().find("does not cross"), std::string::npos) << d.app().status();
  EXPECT_EQ(d.doc().text(), before);
}

// How far (pixels, the mean over its triangles) a crossing's triangles project beyond the ends of
// the segment a-b: 0 for a crossing under the line.
double beyond_the_line(const Decomposition& dec, const std::vector<FaceHandle>& strip, const ArcballCamera& camera,
                       const glm::dvec2& viewport, const glm::dvec2& a, const glm::dvec2& b) {
  double sum = 0;
  const double length = glm::length(b - a);
  for (FaceHandle f : strip) {
    const Eigen::Vector3d c = face_centroid(dec.mesh(), f);
    const auto q = camera.project(glm::dvec3(c.x(), c.y(), c.z()), viewport);
    const double u = q ? glm::dot(*q - a, b - a) / (length * length) : 1e3;
    sum += std::max({0.0, -u, u - 1}) * length;
  }
  return sum / static_cast<double>(strip.size());
}

// The plain triceratops (one component) in a side view, for neck cuts.
void side_view_of_the_plain_triceratops(Driver& d) {
  d.app().new_from_meshes(asset("cow.obj"), asset("triceratops.obj"));
  d.idle();
  ASSERT_NE(d.app().document(), nullptr) << d.app().status();
  d.idle();
  d.click_widget("tool/cut");
  d.view().side(1).camera.set_rotation(glm::dquat(1, 0, 0, 0));  // from +z: the triceratops faces +x
  d.view().frame_all();
  d.frames(2);
}

glm::dvec2 at(const Rect& view, double fx, double fy) {
  return glm::dvec2(view.min) + glm::dvec2(fx, fy) * glm::dvec2(view.size());
}

// A neck cut in a side view, drawn upwards from between the front legs: the plane crosses the neck
// and, apart from it, both front legs lengthwise down past the line's start to the feet. The cut takes
// the crossing under the line, the neck, wherever the visible point the line starts from lies (the
// editor took the crossing nearest that point, a leg where the line started over one: issue 21,
// item 3).
TEST(Tools, CutByPlaneCutsTheCrossingUnderTheLine) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("tools-cut-neck");
  side_view_of_the_plain_triceratops(d);
  const Rect view = *d.app().widget_rect("viewport/target");
  const glm::dvec2 origin(view.min), from = at(view, 0.66, 0.56), to = at(view, 0.67, 0.36);
  d.drag(from, to);
  d.frames(2);
  d.screenshot("cut-neck.png");
  const CutState& cut = d.view().cut();
  ASSERT_TRUE(cut.active()) << d.app().status();
  ASSERT_TRUE(cut.error.empty()) << cut.error;
  ASSERT_FALSE(cut.computing);
  EXPECT_TRUE(cut.warning.empty()) << cut.warning;
  const Decomposition& dec = d.doc().model(Side::kTarget).decomposition;
  const Plane plane{cut.point, cut.normal};
  const auto strips = dec.plane_crossings(cut.component, plane);
  ASSERT_GE(strips.size(), 3u) << "the plane does not cross the neck and both legs: the test does not test the choice";
  const glm::dvec2 a = from - origin, b = to - origin;
  auto strip_of = [&](const Eigen::Vector3d& seed) {
    for (size_t i = 0; i < strips.size(); ++i)
      for (FaceHandle f : strips[i])
        if ((face_centroid(dec.mesh(), f) - seed).norm() < 1e-12) return i;
    return strips.size();
  };
  const size_t chosen = strip_of(cut.seed);
  ASSERT_LT(chosen, strips.size()) << "the seed is on no crossing";
  EXPECT_LT(beyond_the_line(dec, strips[chosen], cut.camera, cut.viewport, a, b), 1.0);
  // The neck against the rest: both parts are large (a leg's strip would be a few hundred triangles).
  EXPECT_GT(std::min(cut.above_faces, cut.below_faces), 1000);
  // The choice does not depend on the visible point the line starts from: from any leg's crossing
  // (those run on past the line's start), the seed is still on the neck's.
  int legs = 0;
  for (size_t i = 0; i < strips.size(); ++i) {
    if (i == chosen) continue;
    EXPECT_GT(beyond_the_line(dec, strips[i], cut.camera, cut.viewport, a, b), 5.0) << "strip " << i;
    const Eigen::Vector3d hit = face_centroid(dec.mesh(), strips[i].front());
    EXPECT_EQ(strip_of(cut_seed(dec, cut.component, plane, cut.camera, cut.viewport, a, b, hit).seed), chosen);
    ++legs;
  }
  EXPECT_GE(legs, 2);
}

// Where the plane's crossing itself runs on past the line (slanted from the leg's top across the
// neck, the plane runs down the leg to the foot, one crossing with the neck's), the preview says so.
TEST(Tools, CutByPlaneWarnsWhenTheCrossingRunsPastTheLine) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("tools-cut-leg");
  side_view_of_the_plain_triceratops(d);
  const Rect view = *d.app().widget_rect("viewport/target");
  d.drag(at(view, 0.63, 0.57), at(view, 0.66, 0.38));
  d.frames(2);
  d.screenshot("cut-warning.png");
  const CutState& cut = d.view().cut();
  ASSERT_TRUE(cut.active()) << d.app().status();
  const Decomposition& dec = d.doc().model(Side::kTarget).decomposition;
  ASSERT_EQ(dec.plane_crossings(cut.component, Plane{cut.point, cut.normal}).size(), 1u);
  EXPECT_NE(cut.warning.find("past the end of the line"), std::string::npos) << cut.warning;
}

// Screen points on a circle around a point, counter-clockwise as the viewer sees them (y is down).
std::vector<glm::dvec2> around(const glm::dvec2& c, double r, int n) {
  std::vector<glm::dvec2> out;
  for (int i = 0; i < n; ++i)
    out.push_back(c + r * glm::dvec2(std::cos(2 * M_PI * i / n), -std::sin(2 * M_PI * i / n)));
  return out;
}

TEST(Tools, AssignAComponentByPickingVerticesWithALivePath) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("tools-assign");
  d.open(asset("cow-triceratops.mmproj"));
  d.click_widget("tool/assign");
  const glm::dvec2 c = d.where(0, "body");
  const auto points = around(c, 40, 6);
  const int body_faces = d.doc().model(Side::kSource).decomposition.stats(d.id(0, "body")).triangles;
  for (size_t i = 0; i < points.size(); ++i) {
    d.click(points[i]);
    ASSERT_EQ(d.view().path().picks.size(), i + 1) << "pick " << i << ": " << d.app().status();
  }
  // The live preview: legs between the picks and on to the mouse, back to the first pick.
  d.move(c + glm::dvec2(20, 20));
  EXPECT_GE(d.view().path().legs.size(), 6u);
  EXPECT_TRUE(d.view().path().error.empty()) << d.view().path().error;
  d.screenshot("assign-preview.png");
  // Clicking the first vertex again closes the loop and makes the component.
  d.click(points[0]);
  EXPECT_FALSE(d.view().path().active());
  ASSERT_TRUE(names(d.doc(), Side::kSource).count("body-part")) << d.app().status();
  const auto& dec = d.doc().model(Side::kSource).decomposition;
  const int part = dec.stats(dec.find("body-part")->id).triangles;
  EXPECT_GT(part, 0);
  EXPECT_LT(part, body_faces / 2);  // the small region inside the loop
  EXPECT_EQ(dec.stats(dec.find("body")->id).triangles + part, body_faces);
  EXPECT_EQ(d.view().side(0).selection, std::vector<ComponentId>{dec.find("body-part")->id});
}

TEST(Tools, PassTrianglesToTheNeighbour) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("tools-pass");
  d.open(asset("cow-triceratops.mmproj"));
  d.click_widget("tool/pass");
  const auto& dec = d.doc().model(Side::kSource).decomposition;
  const int head_before = dec.stats(d.id(0, "head")).triangles;
  const auto neighbours_before = dec.neighbours(d.id(0, "body"));
  pass_triangles(d, 0, "body", "head");
  ASSERT_FALSE(d.app().status_is_error()) << d.app().status();
  EXPECT_GT(dec.stats(dec.find("head")->id).triangles, head_before);
  EXPECT_EQ(dec.components().size(), 15u);
  EXPECT_EQ(dec.neighbours(dec.find("body")->id), neighbours_before);  // the graph does not change
}

TEST(Tools, MergeRenameAndRecolourThroughThePanels) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("tools-panels");
  d.open(asset("cow-triceratops.mmproj"));
  // Merge body and tail (click, shift-click).
  d.click(d.where(0, "body"));
  d.click(d.where(0, "tail"), Modifiers{.shift = true});
  ASSERT_EQ(d.view().side(0).selection.size(), 2u);
  d.click_widget("merge/source");
  const auto src = names(d.doc(), Side::kSource);
  EXPECT_TRUE(src.count("body"));
  EXPECT_FALSE(src.count("tail"));
  EXPECT_EQ(src.size(), 14u);
  // <body, body> separated body from tail: the merge removed it (Algorithm 4.2), with a note.
  EXPECT_EQ(d.constraints(), (Rows{{"head", "|", "head"}}));
  ASSERT_EQ(d.app().notes().size(), 1u);
  d.screenshot("merge-note.png");

  // Rename `head` by typing.
  d.click(d.where(0, "head"));
  d.click_widget("component/source/name");
  d.key('A', Modifiers{.ctrl = true});
  d.type("noggin");
  d.key(key::kEnter);
  EXPECT_TRUE(names(d.doc(), Side::kSource).count("noggin")) << d.app().status();
  // The constraint follows the rename.
  EXPECT_EQ(d.constraints()[0][0], "noggin");

  // A rename to a name in use is refused in the status bar; the project stays as it was.
  const std::string before = d.doc().text();
  d.click_widget("component/source/name");
  d.key('A', Modifiers{.ctrl = true});
  d.type("body");
  d.key(key::kEnter);
  EXPECT_TRUE(d.app().status_is_error());
  EXPECT_EQ(d.doc().text(), before);

  // Recolour with a quick colour: the component and its partner take it.
  d.click_widget("component/source/palette/4");
  const auto& colours = d.doc().project().source.colours;
  ASSERT_TRUE(colours.count("noggin"));
  const glm::vec3 c = palette_colour(4);
  EXPECT_EQ(colours.at("noggin"), (Colour{c.r, c.g, c.b}));
  d.frames(2);
  EXPECT_EQ(d.view().colours().colour[1].at(d.id(1, "head")), c);
}

TEST(Tools, NavigateRotatePanZoomFrameAndLinkTheCameras) {
  Driver d("tools-navigate");
  d.open(asset("T-U.mmproj"));
  const Rect view = *d.app().widget_rect("viewport/source");
  const glm::dvec2 c(view.centre());
  const ArcballCamera& source = d.view().side(0).camera;
  const ArcballCamera& target = d.view().side(1).camera;
  const ArcballCamera target_before = target;
  const glm::dquat q0 = source.rotation();
  const double distance0 = source.distance();
  const std::string text = d.doc().text();

  // Left-drag rotates (and is not a click: nothing is selected, the project is unchanged).
  d.drag(c, c + glm::dvec2(90, 30));
  EXPECT_LT(std::abs(glm::dot(q0, source.rotation())), 0.995);
  EXPECT_NEAR(source.distance(), distance0, 1e-9);
  EXPECT_TRUE(d.view().side(0).selection.empty());
  EXPECT_EQ(d.doc().text(), text);
  EXPECT_TRUE(target.same_view(target_before));  // not linked yet
  // Middle-drag pans, the wheel zooms.
  const glm::dvec3 t0 = source.target();
  d.drag(c, c + glm::dvec2(40, 0), MouseButton::kMiddle);
  EXPECT_GT(glm::length(source.target() - t0), 1e-3);
  d.move(c);
  d.app().inject(InputEvent::scroll(0, 2));
  d.idle();
  EXPECT_LT(source.distance(), distance0 * 0.9);
  // F frames the meshes again: every vertex of T is inside its viewport.
  d.key('F');
  const auto& mesh = d.doc().model(Side::kSource).decomposition.mesh();
  for (auto v : mesh.vertices()) {
    const auto p = d.view().project(0, mm::to_eigen(mesh.point(v)));
    ASSERT_TRUE(p);
    EXPECT_GE(p->x, 0);
    EXPECT_LE(p->x, view.size().x);
    EXPECT_GE(p->y, 0);
    EXPECT_LE(p->y, view.size().y);
  }
  // Linked cameras turn together.
  d.click_widget("display/link");
  ASSERT_TRUE(d.view().display().link_cameras);
  d.drag(c, c + glm::dvec2(-60, 40));
  EXPECT_NEAR(std::abs(glm::dot(source.rotation(), target.rotation())), 1.0, 1e-9);
}

}  // namespace
}  // namespace mm::gui::test
