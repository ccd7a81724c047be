// The demo projects in the editor, driven as a user would: open, look, pair by clicking (click,
// shift-click, Enter), undo a constraint from the history panel, save and reopen.
#include <gtest/gtest.h>

#include <algorithm>

#include "core/base/error.h"
#include "core/project/document.h"
#include "core/project/pipeline.h"
#include "core/project/project.h"
#include "gui/colours.h"
#include "tests/demo_projects.h"
#include "tests/gui/gui_driver.h"

namespace mm::gui::test {
namespace {

using Rows = std::vector<std::vector<std::string>>;

// Brightness spread in a square around a point: stripes (null components) give a large one.
int spread_around(const Driver& d, const glm::dvec2& p, int half = 6) {
  int lo = 1000, hi = -1;
  for (int dy = -half; dy <= half; dy += 2)
    for (int dx = -half; dx <= half; dx += 2) {
      const Rgb c = d.pixel(p + glm::dvec2(dx, dy));
      const int v = c[0] + c[1] + c[2];
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  return hi - lo;
}

// The brightest pixel in a small square around a point: on a striped (null) component, a light
// stripe.
Rgb brightest_around(const Driver& d, const glm::dvec2& p, int half = 4) {
  Rgb best{0, 0, 0};
  for (int dy = -half; dy <= half; ++dy)
    for (int dx = -half; dx <= half; ++dx) {
      const Rgb c = d.pixel(p + glm::dvec2(dx, dy));
      if (c[0] + c[1] + c[2] > best[0] + best[1] + best[2]) best = c;
    }
  return best;
}

const DeducedPair* pair_with_source(const Correspondence& c, ComponentId id) {
  for (const auto& p : c.pairs())
    if (p.source.size() == 1 && p.source[0] == id) return &p;
  return nullptr;
}

const Rgb kHighlight{int(kSelectionColour.r * 255), int(kSelectionColour.g * 255), int(kSelectionColour.b * 255)};

TEST(Demos, TUOpensAsFig68PairsByClickingAndUndoesFromTheHistory) {
  Driver d("demo-tu");
  d.open(asset("T-U.mmproj"));
  EXPECT_TRUE(d.frame_has_content());
  ASSERT_EQ(d.constraints(), (Rows{{"left", "|", "left"}, {"right", "|", "right"}}));

  // Fig 6.8: corresponding components share a colour; central-T has no counterpart (null, striped).
  auto corr = d.view().correspondence();
  ASSERT_TRUE(corr);
  const auto* central = pair_with_source(*corr, d.id(0, "central"));
  ASSERT_NE(central, nullptr);
  EXPECT_TRUE(central->target.empty());
  const auto& colours = d.view().colours();
  EXPECT_EQ(colours.colour[0].at(d.id(0, "left")), colours.colour[1].at(d.id(1, "left")));
  EXPECT_EQ(colours.colour[0].at(d.id(0, "right")), colours.colour[1].at(d.id(1, "right")));
  EXPECT_TRUE(colours.null[0].count(d.id(0, "central")));
  const glm::dvec2 t_left = d.where(0, "left"), u_left = d.where(1, "left"), t_right = d.where(0, "right");
  EXPECT_LT(chroma_distance(d.pixel(t_left), d.pixel(u_left)), 0.04);
  EXPECT_GT(chroma_distance(d.pixel(t_left), d.pixel(t_right)), 0.08);
  EXPECT_GT(spread_around(d, d.where(0, "central")), 90) << "the null component is not striped";
  EXPECT_LT(spread_around(d, t_left, 3), 60);
  d.screenshot("tu-open.png");

  // Flexible undo of the first constraint from the history panel (4.1.4.1).
  d.click_widget("history/undo/0");
  ASSERT_EQ(d.constraints(), (Rows{{"right", "|", "right"}}));

  // Click left-T (now paired with nothing, so striped): it is selected and drawn highlighted; its
  // candidate on the target blinks.
  const Rgb before = brightest_around(d, t_left);
  d.click(t_left);
  ASSERT_EQ(d.view().side(0).selection, std::vector<ComponentId>{d.id(0, "left")});
  const Rgb selected = brightest_around(d, t_left);
  EXPECT_GT(distance(before, selected), 40);
  EXPECT_LT(chroma_distance(selected, kHighlight), chroma_distance(before, kHighlight));
  EXPECT_EQ(d.view().side(1).candidates, std::vector<ComponentId>{d.id(1, "left")});
  d.screenshot("tu-selected.png");

  // Shift-click left-U, Enter: the pair is a constraint, appended.
  d.click(u_left, Modifiers{.shift = true});
  ASSERT_EQ(d.view().side(1).selection, std::vector<ComponentId>{d.id(1, "left")});
  d.key(key::kEnter);
  ASSERT_EQ(d.constraints(), (Rows{{"right", "|", "right"}, {"left", "|", "left"}}));
  EXPECT_TRUE(d.view().side(0).selection.empty());
  EXPECT_LT(chroma_distance(d.pixel(t_left), d.pixel(u_left)), 0.04);
  EXPECT_TRUE(d.app().unsaved());

  // Save, reopen: the same project.
  ASSERT_TRUE(d.app().save_as(d.dir() / "tu.mmproj")) << d.app().status();
  EXPECT_FALSE(d.app().unsaved());
  Driver e("demo-tu-reopen");
  e.open(d.dir() / "tu.mmproj");
  EXPECT_EQ(e.doc().text(), d.doc().text());
  EXPECT_EQ(e.constraints(), d.constraints());
}

TEST(Demos, CowTriceratopsOpensTheSameWay) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("demo-cow");
  d.open(asset("cow-triceratops.mmproj"));
  EXPECT_TRUE(d.frame_has_content());
  ASSERT_EQ(d.constraints(), (Rows{{"body", "|", "body"}, {"head", "|", "head"}}));
  EXPECT_EQ(d.doc().model(Side::kSource).decomposition.components().size(), 15u);
  EXPECT_EQ(d.doc().model(Side::kTarget).decomposition.components().size(), 9u);
  const auto& colours = d.view().colours();
  EXPECT_EQ(colours.colour[0].at(d.id(0, "head")), colours.colour[1].at(d.id(1, "head")));
  EXPECT_EQ(colours.colour[0].at(d.id(0, "body")), colours.colour[1].at(d.id(1, "body")));
  EXPECT_LT(chroma_distance(d.pixel(d.where(0, "body")), d.pixel(d.where(1, "body"))), 0.04);
  d.screenshot("cow-open.png");

  // Pair the tails by clicking.
  const glm::dvec2 cow_tail = d.where(0, "tail");
  const Rgb before = brightest_around(d, cow_tail, 2);
  d.click(cow_tail);
  ASSERT_EQ(d.view().side(0).selection, std::vector<ComponentId>{d.id(0, "tail")});
  EXPECT_GT(distance(before, brightest_around(d, cow_tail, 2)), 40);
  d.click(d.where(1, "tail"), Modifiers{.shift = true});
  d.key(key::kEnter);
  ASSERT_EQ(d.constraints(), (Rows{{"body", "|", "body"}, {"head", "|", "head"}, {"tail", "|", "tail"}}));
  EXPECT_EQ(d.view().colours().colour[0].at(d.id(0, "tail")), d.view().colours().colour[1].at(d.id(1, "tail")));
  EXPECT_LT(chroma_distance(d.pixel(d.where(0, "tail")), d.pixel(d.where(1, "tail"))), 0.05);

  // Undo the first constraint (bodies) from the history panel; the others stay, in order.
  d.click_widget("history/undo/0");
  ASSERT_EQ(d.constraints(), (Rows{{"head", "|", "head"}, {"tail", "|", "tail"}}));
  // The deduced correspondence follows live, and is the one the CLI computes (mm::compute_global).
  ASSERT_TRUE(d.view().correspondence());
  EXPECT_EQ(d.view().correspondence()->revision(), d.doc().revision());
  const auto stage = compute_global(d.doc());
  const auto& shown = d.view().correspondence()->pairs();
  ASSERT_EQ(shown.size(), stage.common.nodes.size());
  for (size_t i = 0; i < shown.size(); ++i) {
    EXPECT_EQ(shown[i].source, stage.common.nodes[i].source) << "node " << i;
    EXPECT_EQ(shown[i].target, stage.common.nodes[i].target) << "node " << i;
  }
}

TEST(Demos, ScreenshotCommandWritesTheObjectView) {
  const auto dir = scratch("screenshot-command");
  const auto png = dir / "tu.png";
  const std::string command = std::string("\"") + MM_EDITOR + "\" --screenshot \"" + png.string() +
                              "\" --size 960x600 \"" + asset("T-U.mmproj").string() + "\"";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  ASSERT_TRUE(std::filesystem::exists(png));
  EXPECT_GT(std::filesystem::file_size(png), 10000u);
  // A missing project fails with a message, not a blank picture.
  const std::string bad = std::string("\"") + MM_EDITOR + "\" --screenshot \"" + (dir / "bad.png").string() + "\" \"" +
                          (dir / "missing.mmproj").string() + "\" 2>/dev/null";
  EXPECT_NE(std::system(bad.c_str()), 0);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.png"));
}

// The "how" column names the user's pairs as theirs, and hovering a cell explains it (issue 21, item
// 4: on cow-triceratops the pairs the user set read "assumed (H3)/(H5)").
void expect_user_pairs_are_yours(Driver& d) {
  ASSERT_TRUE(d.view().correspondence());
  const auto& constraints = d.doc().project().constraints;
  const auto& pairs = d.view().correspondence()->pairs();
  for (size_t i = 0; i < constraints.size(); ++i) {
    std::vector<int> source, target;
    for (const auto& n : constraints[i].source) source.push_back(d.id(0, n));
    for (const auto& n : constraints[i].target) target.push_back(d.id(1, n));
    std::sort(source.begin(), source.end());
    std::sort(target.begin(), target.end());
    bool found = false;
    for (const auto& p : pairs) {
      std::vector<int> s = p.source, t = p.target;
      std::sort(s.begin(), s.end());
      std::sort(t.begin(), t.end());
      if (s != source || t != target) continue;
      found = true;
      EXPECT_EQ(p.constraint, static_cast<int>(i));
      EXPECT_EQ(p.rule, cat("yours (", i + 1, ")"));
      EXPECT_FALSE(p.assumed);
    }
    EXPECT_TRUE(found) << "constraint " << i + 1 << " is not a pair of G_st";
  }
  for (const auto& p : pairs) {
    EXPECT_FALSE(p.explanation.empty()) << p.rule;
    if (p.constraint < 0) EXPECT_EQ(p.rule.find("yours"), std::string::npos);
  }
}

TEST(Demos, TheHowColumnNamesTheUsersPairsAndExplainsItself) {
  Driver d("demo-how");
  d.open(asset("T-U.mmproj"));
  expect_user_pairs_are_yours(d);
  // Hovering a cell shows its explanation in a tooltip.
  ASSERT_TRUE(d.has_widget("gst/how/0"));
  d.move(glm::dvec2(d.app().widget_rect("gst/how/0")->centre()));
  d.frames(30);  // past the tooltip delay
  EXPECT_TRUE(d.app().tooltip_shown()) << "no tooltip over the how cell";
  d.screenshot("how-tooltip.png");
}

TEST(Demos, TheHowColumnOnCowTriceratops) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("demo-how-cow");
  d.open(asset("cow-triceratops.mmproj"));
  expect_user_pairs_are_yours(d);
  d.screenshot("how-cow.png");
}

// Issue 21, item 1: a pair that the local stage refuses is marked on its row of the complete
// correspondence and said in the status bar, before any morph is asked for. cow-triceratops with the
// triceratops tail cut in two and the tip paired with a teat by the user (the pairing Step 8 used
// to deduce): the tail <-> tail-1 pair has a boundary without counterpart.
TEST(Demos, ARefusedPairIsMarkedOnItsRowAndInTheStatusBar) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("demo-refused");
  Project p = test_demo::tail_cut_project();
  p.constraints.push_back({{"teat-back-right"}, {"tail-2"}});
  const auto file = d.dir() / "tail-forced.mmproj";
  Document::from_project(p, asset(""), "tail-forced.mmproj").save_as(file);
  d.open(file);
  d.idle();
  ASSERT_TRUE(d.view().refusals_current()) << "the first check runs when the project opens";
  const auto warnings = d.view().refusal_warnings();
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("the pair tail \u2194 tail-1 was refused ("), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("pair that boundary with a feature in the component view"), std::string::npos);
  EXPECT_NE(d.app().status().find("Correspondence: the pair tail \u2194 tail-1 was refused"), std::string::npos)
      << d.app().status();
  // The row of that pair reads "refused" (its probe) and only that row.
  int row = -1, marked = 0;
  const auto& pairs = d.view().correspondence()->pairs();
  for (size_t i = 0; i < pairs.size(); ++i) {
    if (d.has_widget(cat("gst/refused/", i))) ++marked;
    if (pairs[i].source == std::vector<int>{d.id(0, "tail")} && pairs[i].target == std::vector<int>{d.id(1, "tail-1")})
      row = static_cast<int>(i);
  }
  ASSERT_GE(row, 0) << "no row tail <-> tail-1";
  EXPECT_TRUE(d.has_widget(cat("gst/refused/", row)));
  EXPECT_EQ(marked, 1);
  d.screenshot("refused-row.png");
  // Flexible undo of the teat constraint alone clears the mark.
  d.click_widget(cat("history/undo/", p.constraints.size() - 1));
  d.idle();
  // The check after an edit waits for half a second without edits.
  for (int i = 0; i < 120 && !d.view().refusals_current(); ++i) d.frames(1);
  d.idle();
  ASSERT_TRUE(d.view().refusals_current());
  EXPECT_TRUE(d.view().refusal_warnings().empty());
  for (size_t i = 0; i < d.view().correspondence()->pairs().size(); ++i)
    EXPECT_FALSE(d.has_widget(cat("gst/refused/", i))) << i;
}

}  // namespace
}  // namespace mm::gui::test
