// Auto-prepare (issue 18, items 2-4): from two plain meshes to a project that morphs well. Each
// mesh is cut into parts by its skeleton (core/parts/auto_parts.h), the parts are paired by kind and
// place in the morph's space (the target as placed, so align it first), and the tips of the paired
// limbs become feature-vertex pairs. Everything is written as what a user could have made by hand:
// decomposition edits (cuts, one rename), constraints and feature pairs, each visible and undoable.
//
// Pairing: the bodies with each other; heads, necks and tails with their own kind (a neck on one side
// only goes with its head: {neck, head} <-> {head}); legs (and horns, ears, other limbs) of one kind
// by the assignment that lays their attach points nearest each other, measured from each body's
// centroid in units of the body's size, so the front left leg meets the front left leg. A part never
// pairs across kinds: a part left without a counterpart of its kind joins the group of the part it
// was cut from (a tail with the body, an ear with its head), so that the global stage (thesis 4.1)
// grows it out of there as a null component rather than pairing it with a leftover of another kind.
// A side whose mesh has several OBJ groups keeps them (no automatic parts), and then nothing is
// paired automatically.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/parts/auto_parts.h"
#include "core/project/document.h"

namespace mm {

struct AutoPrepared {
  std::array<AutoParts, 2> parts;                           // by side_index
  std::array<std::vector<DecompositionEdit>, 2> edits;      // each side's new decomposition list
  std::vector<Constraint> constraints;                      // one per pair of parts
  std::vector<std::pair<PartKind, std::string>> pair_kinds;  // per constraint: its kind and a summary
  std::vector<FeaturePairSpec> features;                    // the paired limbs' tips
  std::vector<std::string> feature_parts;                   // per feature: the parts it joins
  std::vector<std::string> notes;                           // what was left out and why
};

// Computes the automatic decomposition, pairs and features for `doc` as it is (the target where its
// placement puts it). Changes nothing.
AutoPrepared auto_prepare(const Document& doc);

// Applies an AutoPrepared as one undoable step: both sides' decomposition edits, the constraints and
// feature pairs are replaced by it (a feature pair that the local stage refuses is left out, noted).
// Layout links, the skeleton section and keyframes name the old components, so they are cleared too
// (noted); undo restores everything exactly.
class AutoPrepareCommand : public Command {
 public:
  // Computes auto_prepare(doc) at apply.
  AutoPrepareCommand() = default;
  // Uses a result computed beforehand (on the worker) for the document as it is now.
  explicit AutoPrepareCommand(AutoPrepared prepared) : prepared_(std::move(prepared)) {}
  std::string name() const override { return "Auto-prepare"; }
  void apply(Document& doc) override;
  void revert(Document& doc) override;
  const AutoPrepared& prepared() const { return *prepared_; }

 private:
  std::optional<AutoPrepared> prepared_;
  std::optional<Project> project_before_;
  std::optional<MeshModel> source_before_, target_before_;
};

}  // namespace mm
