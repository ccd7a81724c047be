// Auto-prepare in the editor (issue 18, item 4): the New-project dialog finds the parts, pairs and tip
// features of two plain meshes by default, as steps of the history after the alignment; Edit >
// Auto-prepare does it on an open project as one undoable step, computed on the worker, and is not
// applied when the project changed meanwhile.
#include <gtest/gtest.h>

#include "core/project/commands.h"
#include "tests/gui/gui_driver.h"

namespace mm::gui::test {
namespace {

std::string kind_of(const std::string& name) { return name.substr(0, name.find('-')); }

// The parts Auto-prepare makes on the demo animals: a body and at least four more on each side, paired
// only with their own kind, the body with the body, and enough tip features that the morph is not a
// guess.
void expect_prepared(const Document& doc) {
  for (Side side : {Side::kSource, Side::kTarget})
    EXPECT_GE(doc.model(side).decomposition.components().size(), 5u) << side_name(side);
  const Project& p = doc.project();
  ASSERT_GE(p.constraints.size(), 5u);
  EXPECT_EQ(p.constraints.front().source, std::vector<std::string>{"body"});
  EXPECT_EQ(p.constraints.front().target, std::vector<std::string>{"body"});
  for (const auto& c : p.constraints) EXPECT_EQ(kind_of(c.source.front()), kind_of(c.target.front())) << describe(c);
  EXPECT_GE(p.features.size(), 3u);
}

TEST(AutoPrepareGui, TheNewDialogPreparesTwoPlainMeshesByDefault) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("auto-prepare-new");
  d.key('N', Modifiers{.ctrl = true});
  d.frames(3);
  ASSERT_TRUE(d.has_widget("new/prepare"));
  d.click_widget("new/source");
  d.type(asset("cow.obj").string());
  d.click_widget("new/target");
  d.type(asset("triceratops.obj").string());
  d.frames(2);
  d.screenshot("new-dialog.png");
  d.click_widget("new/create");
  d.idle();
  ASSERT_NE(d.app().document(), nullptr) << d.app().status();
  EXPECT_FALSE(d.app().status_is_error()) << d.app().status();
  EXPECT_NE(d.app().status().find("Auto-prepared: "), std::string::npos) << d.app().status();
  EXPECT_EQ(d.doc().undo_name(), "Auto-prepare");
  expect_prepared(d.doc());
  d.frames(2);
  d.screenshot("new-prepared.png");
  // Undo takes the parts back and leaves the alignment (if the target was moved) in the history.
  const size_t steps = d.doc().history_size();
  d.key('Z', Modifiers{.ctrl = true});
  d.idle();
  EXPECT_EQ(d.doc().history_size(), steps - 1);
  for (Side side : {Side::kSource, Side::kTarget})
    EXPECT_EQ(d.doc().model(side).decomposition.components().size(), 1u);
  EXPECT_TRUE(d.doc().project().constraints.empty());
}

TEST(AutoPrepareGui, TheEditMenuPreparesAnOpenProjectInOneUndoableStep) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("auto-prepare-menu");
  d.app().new_from_meshes(asset("cow.obj"), asset("triceratops.obj"));  // plain: one component each
  d.idle();
  ASSERT_NE(d.app().document(), nullptr) << d.app().status();
  const std::string before = d.doc().text();
  d.click_widget("menu/edit-menu");
  d.frames(2);
  ASSERT_TRUE(d.has_widget("menu/auto-prepare"));
  d.screenshot("edit-menu.png");
  d.click_widget("menu/auto-prepare");
  d.idle();
  EXPECT_FALSE(d.app().status_is_error()) << d.app().status();
  EXPECT_EQ(d.doc().undo_name(), "Auto-prepare");
  expect_prepared(d.doc());
  d.key('Z', Modifiers{.ctrl = true});
  d.idle();
  EXPECT_EQ(d.doc().text(), before);
  d.key('Y', Modifiers{.ctrl = true});
  d.idle();
  expect_prepared(d.doc());
}

// The project changes while Auto-prepare waits on the worker (here: the alignment is undone): nothing
// is applied, and the status says so and how to get it.
TEST(AutoPrepareGui, AnEditMeanwhileStopsAutoPrepareWithAMessage) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("auto-prepare-stale");
  d.app().new_from_meshes(asset("cow.obj"), asset("triceratops.obj"), true);
  d.idle();
  ASSERT_NE(d.app().document(), nullptr) << d.app().status();
  ASSERT_EQ(d.doc().undo_name(), "Align the target mesh") << d.app().status();
  {
    WorkerHold hold(d.app().worker());
    d.app().auto_prepare();
    d.frames(2);
    // Ctrl+Z as Driver::key gives it, without waiting for the held worker.
    d.app().inject(InputEvent::key_event('Z', true, Modifiers{.ctrl = true}));
    d.app().inject(InputEvent::key_event('Z', false));
    d.frames(4);
    ASSERT_FALSE(d.doc().can_undo());
    hold.release();
    d.idle();
  }
  EXPECT_TRUE(d.app().status_is_error());
  EXPECT_NE(d.app().status().find("Auto-prepare was not applied: the project changed while it ran"), std::string::npos)
      << d.app().status();
  EXPECT_FALSE(d.doc().can_undo());
  EXPECT_EQ(d.doc().model(Side::kSource).decomposition.components().size(), 1u);
  EXPECT_TRUE(d.doc().project().constraints.empty());
}

}  // namespace
}  // namespace mm::gui::test
