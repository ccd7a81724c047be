// The skeleton and interpolation stages of a document (DESIGN.md's pipeline): the project's
// `skeleton`, `keyframes` and `interpolation` sections read as typed data, the meta-skeleton and the
// skeleton morph from the global stage (so the skeleton preview needs no vertex correspondence), and
// the frame evaluator once a meta-mesh exists.
#pragma once

#include <string>

#include "core/interp/evaluator.h"
#include "core/interp/settings.h"
#include "core/project/pipeline.h"
#include "core/skeleton/meta_skeleton.h"
#include "core/skeleton/morph.h"
#include "core/skeleton/spec.h"

namespace mm {

struct InterpolationSpec {
  SkeletonSpec skeleton;
  KeyframeSpec keyframes;
  InterpolationSettings settings;
};
// Reads the three sections; errors name the project file and the JSON path.
InterpolationSpec interpolation_spec(const Document& doc);

// The meta-skeleton K_st of the document's G_st.
MetaSkeleton meta_skeleton(const Document& doc, const GlobalStage& global, const SkeletonSpec& spec);
// Once a meta-mesh exists (issue 21, item 5): each null-bone moved to where the meta-mesh carries its
// component to on the null side (the mean, on that side, of the meta-vertices that are the
// component's own vertices), instead of where the neighbour's bone carries the attachment
// (build_meta_skeleton), which a bone pointing another way at the other end can put outside the
// mesh (the cow's horns below the triceratops's beak). A small null component that the local stage
// merged into its neighbour's pair is carried by that pair's map, so its bone follows it there. The
// frame view and `metamorph-cli morph` use it; the skeleton preview, before any meta-mesh, cannot.
void place_null_bones(MetaSkeleton& skeleton, const MetaMesh& meta, const Document& doc, const GlobalStage& global);
// Once a meta-mesh exists (issue 17, item 1): per meta-bone with both sides real, the best
// similarity (Kabsch rotation, uniform scale, translation; source-area weights) of the component
// pair's meta-vertices from source to target. An automatic bone that points more than
// kAgainstMapDegrees away from where that similarity carries the other side's bone (an anchor
// whose principal axis came out reversed: on SHREC'07 fourleg 381 -> 383 the body bone turned by
// 180 degrees and the body flattened to 1 % of its volume at t = 0.5) is replaced by the carried
// bone, so the morph turns the component the way the correspondence does. A bone the user drew
// is left as it is. Each replacement and each disagreement left standing is added to
// skeleton.warnings, which the skeleton morph reports.
inline constexpr double kAgainstMapDegrees = 90;
void orient_bones_by_map(MetaSkeleton& skeleton, const MetaMesh& meta);
// place_null_bones, then orient_bones_by_map: what the frame view and `metamorph-cli morph` run.
void fit_skeleton_to_meta_mesh(MetaSkeleton& skeleton, const MetaMesh& meta, const Document& doc,
                               const GlobalStage& global);
// The skeleton morph with the project's bones, keyframes and settings.
SkeletonMorph skeleton_morph(const Document& doc, const GlobalStage& global);

// Each meta-bone's frame at time t: the whole-morph time warp, then the bone's own warp (as
// FrameEvaluator::bone_frames). Warps naming no meta-bone are reported in `warnings` if given.
void bone_frames(const SkeletonMorph& morph, const InterpolationSettings& settings, double t, std::vector<double>& out,
                 std::vector<std::string>* warnings = nullptr);

// The per-mesh skeleton of one side (the object view's bones).
Skeleton mesh_skeleton(const Document& doc, Side side);

// The bone of `component` on `side` as the project says it is now: the user's bone if drawn, else the
// automatic one (throws mm::Error for an unknown component).
Bone current_bone(const Document& doc, Side side, const std::string& component);

}  // namespace mm
