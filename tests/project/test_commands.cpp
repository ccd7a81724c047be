// Commands and the history: every command undoes and redoes to the same project text; constraints
// follow decomposition edits as thesis 4.1.4.2 says; refused commands change nothing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/base/error.h"
#include "core/project/commands.h"
#include "tests/support.h"

using ::testing::HasSubstr;
using namespace mm;

namespace {

Document tu() { return Document::open(test::asset("T-U.mmproj")); }

// Executes `command`, then checks undo restores the text before and redo the text after.
void expect_undoable(Document& doc, std::unique_ptr<Command> command) {
  const std::string before = doc.text();
  doc.execute(std::move(command));
  const std::string after = doc.text();
  EXPECT_NE(before, after);
  doc.undo();
  EXPECT_EQ(doc.text(), before);
  doc.redo();
  EXPECT_EQ(doc.text(), after);
}

}  // namespace

TEST(Commands, EveryKindUndoesAndRedoes) {
  auto doc = tu();
  expect_undoable(doc, std::make_unique<AddConstraintCommand>(Constraint{{"central"}, {"left", "right"}}));
  expect_undoable(doc, std::make_unique<RemoveConstraintCommand>(0));
  expect_undoable(doc, std::make_unique<SetColourCommand>(Side::kSource, "left", Colour{0.1f, 0.2f, 0.3f}));
  expect_undoable(doc, std::make_unique<AddFeaturePairCommand>(
                           FeaturePairSpec{{FeatureType::kVertex, {3}}, {FeatureType::kVertex, {7}}}));
  expect_undoable(doc, std::make_unique<RemoveFeaturePairCommand>(0));
  expect_undoable(doc, std::make_unique<EditDecompositionCommand>(Side::kTarget, RenameEdit{"left", "arm"}));
  expect_undoable(doc, std::make_unique<EditDecompositionCommand>(
                           Side::kTarget, CutEdit{"right", {0, 2.5, 0}, {0, 1, 0}, Eigen::Vector3d(1, 2.5, 0), "tip", "right"}));
  expect_undoable(doc, std::make_unique<EditDecompositionCommand>(Side::kSource, MergeEdit{"left", "central", "lc"}));
  // Undo everything: back to the file as loaded.
  while (doc.can_undo()) doc.undo();
  EXPECT_EQ(doc.text(), Document::open(test::asset("T-U.mmproj")).text());
  EXPECT_FALSE(doc.modified());
}

TEST(Commands, MergeRemovesExactlyTheSeparatingConstraints) {
  auto doc = tu();  // constraints <{left},{left}>, <{right},{right}>
  doc.execute(std::make_unique<AddConstraintCommand>(Constraint{{"left", "central"}, {"left"}}));
  const auto& notes = doc.execute(std::make_unique<EditDecompositionCommand>(Side::kSource, MergeEdit{"left", "central", "lc"}));
  // <{left},{left}> separated left from central: removed. <{left, central},{left}> did not: renamed.
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_THAT(notes[0], HasSubstr("Removed constraint <{left}, {left}>: it separated `left` and `central`"));
  const auto& cs = doc.project().constraints;
  ASSERT_EQ(cs.size(), 2u);
  EXPECT_EQ(cs[0], (Constraint{{"right"}, {"right"}}));
  EXPECT_EQ(cs[1], (Constraint{{"lc"}, {"left"}}));
  doc.undo();
  EXPECT_EQ(doc.project().constraints.size(), 3u);
}

TEST(Commands, SplitReplacesTheComponentByItsPartsInConstraints) {
  auto doc = tu();
  doc.execute(std::make_unique<EditDecompositionCommand>(
      Side::kTarget, CutEdit{"left", {0, 2.5, 0}, {0, 1, 0}, Eigen::Vector3d(-1, 2.5, 0), "left-tip", "left-arm"}));
  EXPECT_EQ(doc.project().constraints[0], (Constraint{{"left"}, {"left-tip", "left-arm"}}));
  // The project still reproduces: save and reopen.
  const auto dir = test::scratch_dir("split-constraints");
  doc.save_as(dir / "p.mmproj");
  EXPECT_EQ(Document::open(dir / "p.mmproj").text(), doc.text());
}

TEST(Commands, RenameFollowsIntoConstraintsAndColours) {
  auto doc = tu();
  doc.execute(std::make_unique<SetColourCommand>(Side::kSource, "left", Colour{1, 0, 0}));
  doc.execute(std::make_unique<EditDecompositionCommand>(Side::kSource, RenameEdit{"left", "arm"}));
  EXPECT_EQ(doc.project().constraints[0].source, std::vector<std::string>{"arm"});
  EXPECT_EQ(doc.project().source.colours.count("arm"), 1u);
  EXPECT_EQ(doc.project().source.colours.count("left"), 0u);
}

TEST(Commands, RefusedCommandsChangeNothing) {
  auto doc = tu();
  const auto text = doc.text();
  const auto history = doc.history_size();
  auto refused = [&](std::unique_ptr<Command> c, const std::string& message) {
    try {
      doc.execute(std::move(c));
      ADD_FAILURE() << "accepted, expected: " << message;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(message));
    }
    EXPECT_EQ(doc.text(), text);
    EXPECT_EQ(doc.history_size(), history);
  };
  refused(std::make_unique<AddConstraintCommand>(Constraint{{"tail"}, {"left"}}), "no component `tail`");
  refused(std::make_unique<AddConstraintCommand>(Constraint{{}, {"left"}}), "at least one source component");
  refused(std::make_unique<AddConstraintCommand>(Constraint{{"left", "left"}, {"left"}}), "listed twice");
  refused(std::make_unique<RemoveConstraintCommand>(5), "there is no constraint 6");
  refused(std::make_unique<EditDecompositionCommand>(Side::kSource, MergeEdit{"left", "right", "x"}), "not adjacent");
  refused(std::make_unique<SetColourCommand>(Side::kSource, "left", Colour{2, 0, 0}), "between 0 and 1");
  refused(std::make_unique<AddFeaturePairCommand>(FeaturePairSpec{{FeatureType::kVertex, {99}}, {FeatureType::kVertex, {0}}}),
          "vertex index 99 does not exist");
  EXPECT_FALSE(doc.modified());
}

TEST(History, NamesAndModifiedFlag) {
  auto doc = tu();
  EXPECT_FALSE(doc.can_undo());
  EXPECT_THROW(doc.undo(), Error);
  doc.execute(std::make_unique<AddConstraintCommand>(Constraint{{"central"}, {"left"}}));
  EXPECT_TRUE(doc.modified());
  EXPECT_EQ(doc.undo_name(), "Pair <{central}, {left}>");
  doc.undo();
  EXPECT_FALSE(doc.modified()) << "undoing back to the saved state is unmodified";
  EXPECT_EQ(doc.redo_name(), "Pair <{central}, {left}>");
  doc.redo();
  EXPECT_TRUE(doc.modified());
  doc.undo();
  doc.execute(std::make_unique<RemoveConstraintCommand>(1));
  EXPECT_FALSE(doc.can_redo()) << "a new command clears the redo list";
  EXPECT_EQ(doc.undo_name(), "Undo constraint 2");
}
