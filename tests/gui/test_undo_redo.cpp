// Every command the UI issues can be undone and redone back to the same project text
// (Document::text()), through the Edit shortcuts.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "tests/gui/gui_driver.h"

namespace mm::gui::test {
namespace {

// Undoes every recorded command with Ctrl+Z, checking the text before each, then redoes them all
// with Ctrl+Y (and Ctrl+Shift+Z), checking the text after each.
void check_round_trip(Driver& d) {
  const auto log = d.app().command_log();
  ASSERT_FALSE(log.empty());
  for (size_t i = log.size(); i-- > 0;) {
    ASSERT_EQ(d.doc().text(), log[i].after) << "before undoing " << log[i].name;
    d.key('Z', Modifiers{.ctrl = true});
    ASSERT_EQ(d.doc().text(), log[i].before) << "after undoing " << log[i].name;
  }
  EXPECT_FALSE(d.doc().can_undo());
  for (size_t i = 0; i < log.size(); ++i) {
    if (i % 2)
      d.key('Z', Modifiers{.shift = true, .ctrl = true});
    else
      d.key('Y', Modifiers{.ctrl = true});
    ASSERT_EQ(d.doc().text(), log[i].after) << "after redoing " << log[i].name;
  }
  EXPECT_FALSE(d.doc().can_redo());
}

std::set<std::string> kinds(const std::vector<CommandRecord>& log) {
  std::set<std::string> out;
  for (const auto& r : log) out.insert(r.name.substr(0, r.name.find(' ')));
  return out;
}

TEST(UndoRedo, EveryCommandOfTheObjectViewRoundTrips) {
  Driver d("undo-redo");
  d.open(asset("T-U.mmproj"));
  // Flexible undo of a constraint, and a new pairing.
  d.click_widget("history/undo/1");
  d.click(d.where(0, "right"));
  d.click(d.where(1, "right"), Modifiers{.shift = true});
  d.key(key::kEnter);
  // A cut of U's left arm.
  d.click_widget("tool/cut");
  const glm::dvec2 p = d.where(1, "left");
  const Rect view = *d.app().widget_rect("viewport/target");
  d.drag({view.min.x + 4, p.y}, {p.x + 15, p.y});
  d.key(key::kEnter);
  ASSERT_TRUE(d.doc().model(Side::kTarget).decomposition.find("left-1")) << d.app().status();
  // Rename, recolour, reset the colour, merge (in the panels).
  d.click_widget("tool/select");
  d.click_widget("components/target/left-1");
  d.click_widget("component/target/name");
  d.key('A', Modifiers{.ctrl = true});
  d.type("arm");
  d.key(key::kEnter);
  d.click_widget("component/target/palette/2");
  d.click_widget("component/target/reset-colour");
  d.click_widget("components/target/left-2", Modifiers{.shift = true});
  ASSERT_EQ(d.view().side(1).selection.size(), 2u);
  d.click_widget("merge/target");
  // Assign a component on U's right arm.
  d.click_widget("tool/assign");
  const glm::dvec2 c = d.where(1, "right");
  for (int i = 0; i < 5; ++i) {
    d.click(c + 32.0 * glm::dvec2(std::cos(2 * M_PI * i / 5), -std::sin(2 * M_PI * i / 5)));
    ASSERT_EQ(d.view().path().picks.size(), size_t(i + 1)) << d.app().status();
  }
  d.key(key::kEnter);
  ASSERT_TRUE(d.doc().model(Side::kTarget).decomposition.find("right-part")) << d.app().status();

  const auto log = d.app().command_log();
  EXPECT_EQ(kinds(log), (std::set<std::string>{"Undo", "Pair", "Cut", "Rename", "Colour", "Merge", "Assign"}))
      << "commands issued: " << log.size();
  check_round_trip(d);
}

// A cube whose top and bottom form one group: a component in two pieces, for the split tool.
std::filesystem::path write_cube(const std::filesystem::path& dir) {
  const auto path = dir / "cube.obj";
  std::ofstream out(path);
  out << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
         "g caps\nf 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\n"
         "g sides\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
  return path;
}

TEST(UndoRedo, SplitRoundTrips) {
  Driver d("undo-redo-split");
  const auto cube = write_cube(d.dir());
  d.app().new_from_meshes(cube, cube);
  d.idle();
  ASSERT_NE(d.app().document(), nullptr) << d.app().status();
  d.idle();
  EXPECT_TRUE(d.app().unsaved());  // a new project is unsaved work
  d.click_widget("components/source/caps");
  d.click_widget("component/source/split");
  const auto& dec = d.doc().model(Side::kSource).decomposition;
  EXPECT_EQ(dec.components().size(), 3u) << d.app().status();
  EXPECT_TRUE(dec.find("caps-2"));

  EXPECT_EQ(kinds(d.app().command_log()), (std::set<std::string>{"Split"}));
  check_round_trip(d);
}

TEST(UndoRedo, PassRoundTrips) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("undo-redo-pass");
  d.open(asset("cow-triceratops.mmproj"));
  d.click_widget("tool/pass");
  pass_triangles(d, 0, "body", "head");
  ASSERT_FALSE(d.app().status_is_error()) << d.app().status();
  // A refused attempt (if the first order was the wrong one) is not in the log.
  EXPECT_EQ(kinds(d.app().command_log()), (std::set<std::string>{"Pass"}));
  check_round_trip(d);
}

}  // namespace
}  // namespace mm::gui::test
