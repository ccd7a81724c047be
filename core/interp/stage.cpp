#include "core/interp/stage.h"

#include <algorithm>

#include "core/base/error.h"

namespace mm {

InterpolationSpec interpolation_spec(const Document& doc) {
  const std::string file = doc.name();
  return {skeleton_spec(doc.project(), file), keyframe_spec(doc.project(), file), interpolation_settings(doc.project(), file)};
}

MetaSkeleton meta_skeleton(const Document& doc, const GlobalStage& global, const SkeletonSpec& spec) {
  return build_meta_skeleton(doc.model(Side::kSource).decomposition, doc.model(Side::kTarget).decomposition, global.common, spec);
}

void place_null_bones(MetaSkeleton& skeleton, const MetaMesh& meta, const Document& doc, const GlobalStage& global) {
  for (auto& mb : skeleton.bones) {
    if (mb.node < 0 || static_cast<size_t>(mb.node) >= global.common.nodes.size()) continue;
    for (int s = 0; s < 2; ++s) {
      if (!mb.null[s]) continue;
      // The component exists on the other side, o: the original vertices of its faces there.
      const int o = 1 - s;
      const auto& node = global.common.nodes[mb.node];
      const auto& components = o == 0 ? node.source : node.target;
      const Decomposition& d = doc.model(o == 0 ? Side::kSource : Side::kTarget).decomposition;
      const auto& labels = d.face_labels();
      std::vector<char> inside(d.mesh().n_vertices(), 0);
      for (auto f : d.mesh().faces())
        if (std::find(components.begin(), components.end(), labels[f.idx()]) != components.end())
          for (auto v : d.mesh().fv_range(f)) inside[v.idx()] = 1;
      // Where the meta-mesh carries them on side s: their mean.
      const auto& original = o == 0 ? meta.source_vertex : meta.target_vertex;
      const auto& position = s == 0 ? meta.source_position : meta.target_position;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      size_t count = 0;
      for (size_t v = 0; v < original.size(); ++v)
        if (original[v] >= 0 && static_cast<size_t>(original[v]) < inside.size() && inside[original[v]]) {
          sum += position[v];
          ++count;
        }
      if (count == 0) continue;
      for (auto& p : mb.bones[s].points) p = sum / static_cast<double>(count);
    }
  }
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
  return compute_skeleton(doc.model(side).decomposition, side, skeleton_spec(doc.project(), doc.name()));
}

Bone current_bone(const Document& doc, Side side, const std::string& component) {
  const auto& d = doc.model(side).decomposition;
  const auto& c = d.require(component);
  const auto spec = skeleton_spec(doc.project(), doc.name());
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
