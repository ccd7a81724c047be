// The component view (thesis 6.1, Fig 6.2; issue 9) driven as a user would: enter the view, read the
// pair list, select a pair, pick a vertex on each side and pair them through the UI (a command,
// undone with Ctrl+Z), see a refused pair leave the project unchanged, remove a pair with its button; and the
// screenshot of a cow-triceratops pair with its patch layout (docs/images/component-view.png with $MM_DOCS_IMAGES).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>

#include "core/base/error.h"
#include "gui/component_view.h"
#include "tests/gui/gui_driver.h"

namespace mm::gui::test {
namespace {

// Steps until the component view shows the stage of the current document revision.
void wait_ready(Driver& d) {
  ComponentView& v = d.app().component_view();
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(120)) {
    d.frames(1);
    ASSERT_TRUE(v.error().empty()) << v.error();
    if (v.ready() && !d.app().busy()) {
      d.frames(2);
      return;
    }
  }
  FAIL() << "the component view did not compute its stage: " << d.app().status();
}

int find_pair(const ComponentView& v, const std::string& name) {
  for (size_t i = 0; i < v.pairs().size(); ++i)
    if (v.pairs()[i].name == name) return static_cast<int>(i);
  return -1;
}

// Clicks a vertex of the selected pair where the view shows it.
void click_vertex(Driver& d, int side, VertexHandle v) {
  auto at = d.app().component_view().vertex_position(side, v);
  ASSERT_TRUE(at) << "vertex " << v.idx() << " is not shown";
  d.click(*at);
}

TEST(ComponentView, TUPairsAreCompatibleAndAVertexPairIsAddedAndUndone) {
  Driver d("component-view-tu");
  d.open(asset("T-U.mmproj"));
  d.app().set_view(ViewKind::kComponent);
  wait_ready(d);
  ComponentView& v = d.app().component_view();
  ASSERT_FALSE(v.pairs().empty());
  for (size_t i = 0; i < v.pairs().size(); ++i) {
    EXPECT_TRUE(v.pairs()[i].compatible) << v.pairs()[i].name << ": " << v.pairs()[i].refused;
    EXPECT_GT(v.pairs()[i].patches, 0) << v.pairs()[i].name;
    EXPECT_TRUE(d.has_widget(cat("component/pair/", i)));
  }
  EXPECT_TRUE(d.has_widget("component/viewport/source"));
  EXPECT_TRUE(d.frame_has_content());

  // Select the last pair in the list.
  const int pair = static_cast<int>(v.pairs().size()) - 1;
  d.click_widget(cat("component/pair/", pair));
  EXPECT_EQ(v.selected(), pair);
  const ComponentPairStatus before = v.pairs()[pair];

  // A vertex on each side, paired through the UI.
  const VertexHandle a = v.free_vertex_near_centre(kSourceSide), b = v.free_vertex_near_centre(kTargetSide);
  ASSERT_TRUE(a.is_valid() && b.is_valid());
  click_vertex(d, kSourceSide, a);
  click_vertex(d, kTargetSide, b);
  ASSERT_EQ(v.picks(kSourceSide).size(), 1u);
  ASSERT_EQ(v.picks(kTargetSide).size(), 1u);
  EXPECT_EQ(v.picks(kSourceSide)[0], a);
  EXPECT_EQ(v.picks(kTargetSide)[0], b);
  const std::string text = d.doc().text();
  const size_t features = d.doc().project().features.size();
  d.click_widget("component/pair-button");
  ASSERT_FALSE(d.app().status_is_error()) << d.app().status();
  ASSERT_EQ(d.doc().project().features.size(), features + 1);
  const FeaturePairSpec& added = d.doc().project().features.back();
  EXPECT_EQ(added.source.type, FeatureType::kVertex);
  EXPECT_EQ(added.source.vertices, std::vector<int>{file_index(d.doc().model(Side::kSource).decomposition.mesh(), a)});
  EXPECT_EQ(added.target.vertices, std::vector<int>{file_index(d.doc().model(Side::kTarget).decomposition.mesh(), b)});
  EXPECT_TRUE(v.picks(kSourceSide).empty());
  wait_ready(d);
  EXPECT_EQ(v.selected(), pair);  // kept across the recomputation
  EXPECT_EQ(v.pairs()[pair].user, before.user + 1);
  EXPECT_TRUE(v.pairs()[pair].compatible) << v.pairs()[pair].refused;
  EXPECT_TRUE(d.has_widget("component/remove/0"));

  // The same source vertex with another target vertex: refused (a vertex is paired only once), the
  // project unchanged, the command's message in the status bar.
  const VertexHandle c = v.free_vertex_near_centre(kTargetSide);
  ASSERT_TRUE(c.is_valid() && c != b);
  click_vertex(d, kSourceSide, a);
  click_vertex(d, kTargetSide, c);
  const std::string with = d.doc().text();
  d.key(key::kEnter);
  EXPECT_TRUE(d.app().status_is_error());
  EXPECT_NE(d.app().status().find("already paired"), std::string::npos) << d.app().status();
  EXPECT_EQ(d.doc().text(), with);
  d.key(key::kEscape);

  // Undo removes the pair.
  d.key('Z', Modifiers{.ctrl = true});
  EXPECT_EQ(d.doc().text(), text);
  wait_ready(d);
  EXPECT_EQ(v.pairs()[pair].user, before.user);

  // Redo, then remove it with its button in the history list (undoable too).
  d.key('Y', Modifiers{.ctrl = true});
  wait_ready(d);
  ASSERT_TRUE(d.has_widget("component/remove/0"));
  d.click_widget("component/remove/0");
  EXPECT_EQ(d.doc().project().features.size(), features);
  d.key('Z', Modifiers{.ctrl = true});
  EXPECT_EQ(d.doc().project().features.size(), features + 1);
}

TEST(ComponentView, CowTriceratopsHeadLayoutScreenshot) {
  Driver d("component-view-ct");
  d.open(asset("cow-triceratops.mmproj"));
  d.app().set_view(ViewKind::kComponent);
  wait_ready(d);
  ComponentView& v = d.app().component_view();
  const int head = find_pair(v, "head ↔ head");
  ASSERT_GE(head, 0);
  for (const auto& p : v.pairs()) EXPECT_TRUE(p.compatible) << p.name << ": " << p.refused;
  d.click_widget(cat("component/pair/", head));
  EXPECT_EQ(v.selected(), head);
  // Patch colours on both sides: patch 0's colour appears in each viewport.
  const Rect view = v.viewport_rect(kSourceSide);
  d.move({view.min.x + 8, view.max.y - 8});
  d.frames(3);
  EXPECT_TRUE(d.frame_has_content());
  d.screenshot("component-view.png");
  if (const char* out = std::getenv("MM_DOCS_IMAGES"); out && *out) {
    std::filesystem::create_directories(out);
    std::filesystem::copy_file(d.dir() / "component-view.png", std::filesystem::path(out) / "component-view.png",
                               std::filesystem::copy_options::overwrite_existing);
  }
}

}  // namespace
}  // namespace mm::gui::test
