#include "core/interp/stage.h"

#include <algorithm>

#include "core/base/error.h"

namespace mm {

namespace {
std::string file_name(const Document& doc) { return doc.file().empty() ? std::string("project") : doc.file().filename().string(); }
}  // namespace

InterpolationSpec interpolation_spec(const Document& doc) {
  const std::string file = file_name(doc);
  return {skeleton_spec(doc.project(), file), keyframe_spec(doc.project(), file), interpolation_settings(doc.project(), file)};
}

MetaSkeleton meta_skeleton(const Document& doc, const GlobalStage& global, const SkeletonSpec& spec) {
  return build_meta_skeleton(doc.model(Side::kSource).decomposition, doc.model(Side::kTarget).decomposition, global.common, spec);
}

SkeletonMorph skeleton_morph(const Document& doc, const GlobalStage& global) {
  const auto spec = interpolation_spec(doc);
  return SkeletonMorph(meta_skeleton(doc, global, spec.skeleton), spec.keyframes,
                       {spec.settings.translation, spec.settings.rotation});
}

void bone_frames(const SkeletonMorph& morph, const InterpolationSettings& settings, double t, std::vector<double>& out,
                 std::vector<std::string>* warnings) {
  const double f = settings.time_warp(std::clamp(t, 0.0, 1.0));
  out.assign(morph.bone_count(), f);
  for (const auto& cw : settings.component_time_warps) {
    if (auto b = morph.skeleton().find(cw.bone)) {
      out[*b] = cw.warp(f);
    } else if (warnings) {
      warnings->push_back(cat("the time warp of meta-bone ", describe(cw.bone), " is ignored: the correspondence has no such meta-bone"));
    }
  }
}

Skeleton mesh_skeleton(const Document& doc, Side side) {
  return compute_skeleton(doc.model(side).decomposition, side, skeleton_spec(doc.project(), file_name(doc)));
}

Bone current_bone(const Document& doc, Side side, const std::string& component) {
  const auto& d = doc.model(side).decomposition;
  const auto& c = d.require(component);
  const auto spec = skeleton_spec(doc.project(), file_name(doc));
  const auto& user = spec.bones[side_index(side)];
  if (auto it = user.find(component); it != user.end()) return it->second;
  // The automatic bone oriented as the mesh's skeleton orients it.
  const auto skeleton = compute_skeleton(d, side, spec);
  for (size_t i = 0; i < skeleton.components.size(); ++i)
    if (skeleton.components[i] == c.id) return skeleton.bones[i];
  MM_ASSERT(false, "component ", component, " missing from its skeleton");
  return {};
}

}  // namespace mm
