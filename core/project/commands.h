// The commands that edit a Document. Each validates its input in apply() and throws mm::Error with
// the document unchanged; revert() restores exactly the state before apply().
#pragma once

#include <memory>
#include <optional>

#include "core/interp/settings.h"
#include "core/project/document.h"
#include "core/skeleton/bone.h"
#include "core/skeleton/spec.h"

namespace mm {

// A decomposition edit of the Appendix on one mesh. Constraints follow the edit (thesis 4.1.4.2):
// a split replaces the component by its parts in every constraint that names it; a merge removes
// the constraints that separate the two merged components (reported in notes()) and renames the
// rest; a rename renames. Colours follow renames and merges; user bones, bone keyframes and component
// time warps follow renames, and the user bones of components an edit removes are dropped (noted).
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
  void follow_in_sections(Document& doc, const std::map<ComponentId, std::string>& names_before);

  Side side_;
  DecompositionEdit edit_;
  EditReport report_;
  std::optional<Decomposition> before_;
  std::vector<Constraint> constraints_before_;
  std::map<std::string, Colour> colours_before_;
  std::vector<std::pair<Constraint, std::string>> removed_;
  // Bones, keyframes and time warps follow a rename; the bones of removed components are dropped.
  nlohmann::json skeleton_before_, keyframes_before_, interpolation_before_;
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

// Adds a user adjustment of a component pair's patch layout (thesis 4.2.4, last paragraph): a link
// between two feature vertices, optionally routed through picked vertices (re-routing a link, or
// moving its non-feature vertices). Refused (mm::Error, project unchanged) unless the layouts stay
// compatible with it (local::check_layout_link).
class AddLayoutLinkCommand : public Command {
 public:
  explicit AddLayoutLinkCommand(LayoutLinkSpec link) : link_(std::move(link)) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;

 private:
  LayoutLinkSpec link_;
};

class RemoveLayoutLinkCommand : public Command {
 public:
  explicit RemoveLayoutLinkCommand(size_t index) : index_(index) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;

 private:
  size_t index_;
  LayoutLinkSpec removed_;
};

// Text of a constraint for messages: "<{a, b}, {p}>".
std::string describe(const Constraint& c);

// ---- Skeletons, keyframes and interpolation settings (thesis 5.2, 5.5; issue 7). Each stores the
// section it changes (`skeleton`, `keyframes` or `interpolation`) as it was and restores it on
// revert; the sections are read through the typed views of core/skeleton/spec.h and
// core/interp/settings.h, so a malformed section is refused with its JSON path.

// Edits the bone of a component (move, insert or delete a skeletal vertex, reverse, replace): the
// user's bone if drawn, else the automatic one, which then becomes the user's.
class EditBoneCommand : public Command {
 public:
  EditBoneCommand(Side side, std::string component, BoneEdit edit)
      : side_(side), component_(std::move(component)), edit_(std::move(edit)) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;

 private:
  Side side_;
  std::string component_;
  BoneEdit edit_;
  nlohmann::json before_;
};

// Returns a component's bone to the automatic one.
class ResetBoneCommand : public Command {
 public:
  ResetBoneCommand(Side side, std::string component) : side_(side), component_(std::move(component)) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;

 private:
  Side side_;
  std::string component_;
  nlohmann::json before_;
};

// Sets the anchor meta-bone (nullopt: automatic) and the traversal order of the moving frame.
class SetSkeletonTraversalCommand : public Command {
 public:
  SetSkeletonTraversalCommand(std::optional<BoneRef> anchor, TraversalOrder order) : anchor_(std::move(anchor)), order_(order) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;

 private:
  std::optional<BoneRef> anchor_;
  TraversalOrder order_;
  nlohmann::json before_;
};

// Adds a keyframe of a meta-bone, or replaces the one at the same bone and frame (build it with
// SkeletonMorph::rotate_key / move_key / pose_key). The components it names must exist.
class SetBoneKeyframeCommand : public Command {
 public:
  explicit SetBoneKeyframeCommand(BoneKeyframe key) : key_(std::move(key)) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;

 private:
  BoneKeyframe key_;
  nlohmann::json before_;
};

class RemoveBoneKeyframeCommand : public Command {
 public:
  RemoveBoneKeyframeCommand(BoneRef bone, double frame) : bone_(std::move(bone)), frame_(frame) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;

 private:
  BoneRef bone_;
  double frame_;
  nlohmann::json before_;
};

// Adds a vertex keyframe (an edited position at frame f), or replaces the one of the same vertex and
// frame. The vertex must exist on its side.
class SetVertexKeyframeCommand : public Command {
 public:
  explicit SetVertexKeyframeCommand(VertexKeyframe key) : key_(key) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;

 private:
  VertexKeyframe key_;
  nlohmann::json before_;
};

class RemoveVertexKeyframeCommand : public Command {
 public:
  RemoveVertexKeyframeCommand(Side side, int vertex, double frame) : side_(side), vertex_(vertex), frame_(frame) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;

 private:
  Side side_;
  int vertex_;
  double frame_;
  nlohmann::json before_;
};

// Replaces the patch-map and meta-mesh settings (issues 15 and 16: Project::maps, meta_mesh).
// Refused with the reason (maps_problem, meta_mesh_problem) when they break the project's rules.
class SetMetaMeshSettingsCommand : public Command {
 public:
  SetMetaMeshSettingsCommand(std::string maps, Project::MetaMeshSpec mesh) : maps_(std::move(maps)), mesh_(std::move(mesh)) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;

 private:
  std::string maps_;
  Project::MetaMeshSpec mesh_;
  std::string maps_before_;
  Project::MetaMeshSpec mesh_before_;
};

// Places one side's mesh (issue 18: the target's alignment onto the source; MeshSpec::placement).
// The components stay (set_placement replays the edits on the placed mesh) and the user's bones on
// that side move with the mesh. Refused with placement_problem's reason.
class SetPlacementCommand : public Command {
 public:
  SetPlacementCommand(Side side, Placement placement, std::string what = "Place")
      : side_(side), placement_(placement), what_(std::move(what)) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;

 private:
  Side side_;
  Placement placement_;
  std::string what_;
  std::optional<MeshModel> before_;  // restored as it was, the very mesh and decomposition
  nlohmann::json skeleton_before_;
};

// Replaces the interpolation settings (method, binding, blending, curves, time warps).
class SetInterpolationSettingsCommand : public Command {
 public:
  explicit SetInterpolationSettingsCommand(InterpolationSettings settings) : settings_(std::move(settings)) {}
  std::string name() const override;
  void apply(Document& doc) override;
  void revert(Document& doc) override;

 private:
  InterpolationSettings settings_;
  nlohmann::json before_;
};

}  // namespace mm
