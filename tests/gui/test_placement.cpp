// The target's placement in the object view (issue 18, item 1; gui/placement_panel.h): "Align to the
// source" places the target by the automatic alignment as one undoable edit, shows the result, and
// draws the source over the target on request; the turn fields convert exactly enough.
#include <gtest/gtest.h>

#include "core/mesh/load.h"
#include "core/project/project.h"
#include "core/project/report.h"
#include "gui/placement_panel.h"
#include "tests/gui/gui_driver.h"

namespace mm::gui::test {
namespace {

TEST(Placement, TurnFieldsGiveBackTheRotation) {
  for (const glm::dvec3 turns : {glm::dvec3(0, 0, 0), glm::dvec3(12, -40, 75), glm::dvec3(-170, 30, 5), glm::dvec3(90, 0, -90)}) {
    const Eigen::Quaterniond q = rotation_of_turns(turns);
    const Eigen::Quaterniond back = rotation_of_turns(turns_of(q));
    EXPECT_LT(q.angularDistance(back), 1e-9) << turns.x << " " << turns.y << " " << turns.z;
  }
  // x first, then y, then z.
  const Eigen::Quaterniond q = rotation_of_turns({90, 90, 0});
  EXPECT_LT((q * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitX()).norm(), 1e-12);  // y -> z -> x
}

// T-U with the U turned on its side, larger and moved (the alignment puts it back as its file has it).
std::filesystem::path turned_tu(const std::filesystem::path& dir) {
  Project project = Document::open(asset("T-U.mmproj")).project();
  project.source.mesh = asset("T.obj").string();
  project.target.mesh = asset("U.obj").string();
  project.target.placement.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
  project.target.placement.scale = 3;
  project.target.placement.translation = {4, 0, -2};
  const auto path = dir / "turned.mmproj";
  write_file_atomically(path, project_text(project));
  return path;
}

TEST(Placement, AligningTheTargetIsOneUndoableEditAndTheViewFollows) {
  Driver d("placement-align");
  d.open(turned_tu(d.dir()));
  const auto held = d.doc().model(Side::kTarget).loaded.mesh;
  const Placement turned = d.doc().project().target.placement;
  ASSERT_FALSE(turned.is_identity());
  // The user turned the target's view: a new placement keeps that view (and frames the mesh again).
  const glm::dquat view = glm::normalize(glm::dquat(0.8, 0.1, 0.5, 0.2));
  d.view().side(1).camera.set_rotation(view);
  d.scroll_into_view("placement/align");
  d.click_widget("placement/align");
  d.idle();
  d.frames(2);
  ASSERT_TRUE(d.doc().project().target.placement.is_identity()) << d.app().status();
  EXPECT_EQ(d.doc().undo_name(), "Align the target mesh");
  EXPECT_NE(d.app().status().find("Aligned the target onto the source"), std::string::npos) << d.app().status();
  EXPECT_NE(d.view().placement().result().find("apart on average"), std::string::npos);
  EXPECT_NE(d.doc().model(Side::kTarget).loaded.mesh, held);
  EXPECT_LT(glm::length(glm::dvec4(d.view().side(1).camera.rotation().w - view.w, d.view().side(1).camera.rotation().x - view.x,
                                   d.view().side(1).camera.rotation().y - view.y, d.view().side(1).camera.rotation().z - view.z)),
            1e-12);
  EXPECT_TRUE(d.frame_has_content());
  EXPECT_TRUE(d.doc().model(Side::kTarget).decomposition.find("left"));  // the components it had

  // Aligned already: said, and nothing is done.
  d.scroll_into_view("placement/align");
  d.click_widget("placement/align");
  d.idle();
  EXPECT_NE(d.app().status().find("aligned onto the source already"), std::string::npos) << d.app().status();
  EXPECT_EQ(d.doc().history_size(), 1u);

  d.key('Z', Modifiers{.ctrl = true});
  d.idle();
  EXPECT_EQ(d.doc().project().target.placement, turned);
  EXPECT_EQ(d.doc().model(Side::kTarget).loaded.mesh, held);
  d.key('Z', Modifiers{.shift = true, .ctrl = true});
  d.idle();
  EXPECT_TRUE(d.doc().project().target.placement.is_identity());
  d.key('Z', Modifiers{.ctrl = true});
  d.idle();
  d.scroll_into_view("placement/reset");
  d.click_widget("placement/reset");
  d.idle();
  EXPECT_TRUE(d.doc().project().target.placement.is_identity());
  EXPECT_EQ(d.doc().undo_name(), "Reset the placement of the target mesh");

  // A scale typed into its field (Ctrl+click to type) is one edit; a zero scale is not taken.
  auto type_scale = [&](const std::string& text) {
    d.scroll_into_view("placement/scale");
    d.click_widget("placement/scale", Modifiers{.ctrl = true});
    d.key('A', Modifiers{.ctrl = true});
    d.type(text);
    d.key(key::kEnter);
    d.idle();
  };
  type_scale("2.5");
  EXPECT_NEAR(d.doc().project().target.placement.scale, 2.5, 1e-6) << d.app().status();
  EXPECT_EQ(d.doc().undo_name(), "Place the target mesh");
  const size_t history = d.doc().history_size();
  type_scale("0");
  EXPECT_NEAR(d.doc().project().target.placement.scale, 2.5, 1e-6);
  EXPECT_EQ(d.doc().history_size(), history);
}

TEST(Placement, TheSourceCanBeShownOverTheAlignedTarget) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("placement-demo");
  d.open(asset("cow-triceratops.mmproj"));
  d.scroll_into_view("placement/align");
  d.click_widget("placement/align");
  d.idle();
  ASSERT_FALSE(d.doc().project().target.placement.is_identity()) << d.app().status();
  d.scroll_into_view("placement/show-source");
  d.click_widget("placement/show-source");
  d.frames(2);
  ASSERT_TRUE(d.view().placement().show_source());
  // The source's edges are drawn over the target's viewport: more light pixels there than without.
  const Rect r = *d.app().widget_rect("viewport/target");
  auto light = [&] {
    int n = 0;
    for (double y = r.min.y + 40; y < r.max.y - 10; y += 4)
      for (double x = r.min.x + 10; x < r.max.x - 10; x += 4) {
        const Rgb c = d.pixel({x, y});
        n += c[0] > 200 && c[1] > 200 && c[2] > 200;
      }
    return n;
  };
  const int with = light();
  d.screenshot("cow-triceratops-aligned.png");
  d.scroll_into_view("placement/show-source");
  d.click_widget("placement/show-source");
  d.frames(2);
  EXPECT_GT(with, light() + 50);
}

TEST(Placement, ANewProjectCanStartWithTheTargetAligned) {
  Driver d("placement-new");
  // The T and the U lie on each other already: nothing moves, and the status says so.
  d.app().new_from_meshes(asset("T.obj"), asset("U.obj"), true);
  d.idle();
  ASSERT_NE(d.app().document(), nullptr) << d.app().status();
  EXPECT_TRUE(d.doc().project().target.placement.is_identity());
  EXPECT_EQ(d.doc().history_size(), 0u);
  EXPECT_NE(d.app().status().find("the target was not moved"), std::string::npos) << d.app().status();

  // A target turned on its side in its own file (written here), aligned as the first, undoable step.
  TriMesh u = *load_mesh(asset("U.obj")).mesh;
  for (auto v : u.vertices()) {
    const auto p = u.point(v);
    u.set_point(v, {3 * p[0] + 4, -3 * p[2], 3 * p[1] - 2});
  }
  const auto turned = d.dir() / "U-turned.obj";
  write_file_atomically(turned, obj_text(u, {"u"}, std::vector<int>(u.n_faces(), 0), "U turned on its side"));
  Driver e("placement-new-turned");
  e.app().new_from_meshes(asset("T.obj"), turned, true);
  e.idle();
  ASSERT_FALSE(e.doc().project().target.placement.is_identity()) << e.app().status();
  EXPECT_EQ(e.doc().history_size(), 1u);
  EXPECT_EQ(e.doc().undo_name(), "Align the target mesh");
  EXPECT_NE(e.app().status().find("The target was aligned onto the source"), std::string::npos) << e.app().status();
  // The same area as the T: the U's own scale against the T, a third of it for the file's threefold size.
  const double same_area = std::sqrt(total_area(*load_mesh(asset("T.obj")).mesh) / total_area(*load_mesh(asset("U.obj")).mesh));
  EXPECT_NEAR(e.doc().project().target.placement.scale, same_area / 3, 1e-9);
  e.key('Z', Modifiers{.ctrl = true});
  e.idle();
  EXPECT_TRUE(e.doc().project().target.placement.is_identity());
}

}  // namespace
}  // namespace mm::gui::test
