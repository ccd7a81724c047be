// The commands that edit a Document. Each validates its input in apply() and throws mm::Error with
// the document unchanged; revert() restores exactly the state before apply().
#pragma once

#include <memory>
#include <optional>

#include "core/project/document.h"

namespace mm {

// A decomposition edit of the Appendix on one mesh. Constraints follow the edit (thesis 4.1.4.2):
// a split replaces the component by its parts in every constraint that names it; a merge removes
// the constraints that separate the two merged components (reported in notes()) and renames the
// rest; a rename renames. Colours follow renames and merges.
class EditDecompositionCommand : public Command {
 public:
  EditDecompositionCommand(Side side, DecompositionEdit edit) : side_(side), edit_(std::move(edit)) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;
  const EditReport& report() const { return report_; }
  // The constraints the edit removed (merges), with the reason.
  const std::vector<std::pair<Constraint, std::string>>& removed_constraints() const { return removed_; }

 private:
  Side side_;
  DecompositionEdit edit_;
  EditReport report_;
  std::optional<Decomposition> before_;
  std::vector<Constraint> constraints_before_;
  std::map<std::string, Colour> colours_before_;
  std::vector<std::pair<Constraint, std::string>> removed_;
};

// Adds a global-level constraint <X, Y> (thesis 4.1.3) at the end of the list.
class AddConstraintCommand : public Command {
 public:
  explicit AddConstraintCommand(Constraint c) : constraint_(std::move(c)) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;

 private:
  Constraint constraint_;
};

// Flexible undo (thesis 4.1.4.1): removes the constraint at `index` (0-based) alone, keeping the
// ones before and after it.
class RemoveConstraintCommand : public Command {
 public:
  explicit RemoveConstraintCommand(size_t index) : index_(index) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;

 private:
  size_t index_;
  Constraint removed_;
};

// Sets (or, with nullopt, clears) the user colour of a component.
class SetColourCommand : public Command {
 public:
  SetColourCommand(Side side, std::string component, std::optional<Colour> colour)
      : side_(side), component_(std::move(component)), colour_(colour) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;

 private:
  Side side_;
  std::string component_;
  std::optional<Colour> colour_, previous_;
};

// Adds a user local feature pair (thesis 4.2.1) at the end of the list. Refused (mm::Error, project
// unchanged) unless the vertices exist and the pair is usable by the local stage
// (local::check_feature_pair): both features within one corresponding component pair, lines and
// loops that can be built inside their components, boundaries paired with boundaries (or the
// boundary of a component without counterpart with a line or vertex, Fig 4.22), no vertex paired
// twice.
class AddFeaturePairCommand : public Command {
 public:
  explicit AddFeaturePairCommand(FeaturePairSpec pair) : pair_(std::move(pair)) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;

 private:
  FeaturePairSpec pair_;
};

class RemoveFeaturePairCommand : public Command {
 public:
  explicit RemoveFeaturePairCommand(size_t index) : index_(index) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;

 private:
  size_t index_;
  FeaturePairSpec removed_;
};

// Text of a constraint for messages: "<{a, b}, {p}>".
std::string describe(const Constraint& c);

}  // namespace mm
