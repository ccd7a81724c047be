#include "core/interp/stage.h"

#include <algorithm>
#include <cmath>

#include "core/base/error.h"
#include "core/interp/fit.h"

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

void orient_bones_by_map(MetaSkeleton& skeleton, const MetaMesh& meta) {
  // Per node: weighted sums over the meta-vertices of its faces (each face gives a third of its
  // source area to each corner).
  const size_t n = skeleton.bones.size();
  std::vector<std::vector<std::pair<int, double>>> members(n);
  {
    int max_node = -1;
    for (const auto& mb : skeleton.bones) max_node = std::max(max_node, mb.node);
    std::vector<int> bone_of(static_cast<size_t>(max_node + 1), -1);
    for (size_t b = 0; b < n; ++b)
      if (skeleton.bones[b].node >= 0) bone_of[skeleton.bones[b].node] = static_cast<int>(b);
    std::vector<double> w(meta.n_vertices(), 0.0);
    std::vector<int> owner(meta.n_vertices(), -1);
    for (auto f : meta.mesh.faces()) {
      const int node = meta.face_component[f.idx()];
      if (node < 0 || node > max_node || bone_of[node] < 0) continue;
      std::array<int, 3> t;
      int k = 0;
      for (auto v : meta.mesh.fv_range(f)) t[k++] = v.idx();
      const double area = 0.5 * (meta.source_position[t[1]] - meta.source_position[t[0]])
                                     .cross(meta.source_position[t[2]] - meta.source_position[t[0]])
                                     .norm();
      for (const int v : t) {
        if (owner[v] != bone_of[node]) {
          if (owner[v] >= 0) continue;  // a vertex on a component boundary counts for its first component
          owner[v] = bone_of[node];
        }
        w[v] += area / 3;
      }
    }
    for (size_t v = 0; v < w.size(); ++v)
      if (owner[v] >= 0 && w[v] > 0) members[owner[v]].emplace_back(static_cast<int>(v), w[v]);
  }
  for (size_t b = 0; b < n; ++b) {
    auto& mb = skeleton.bones[b];
    if (mb.null[0] || mb.null[1] || members[b].size() < 3) continue;
    const auto& p0 = mb.bones[0].points;
    const auto& p1 = mb.bones[1].points;
    if (p0.size() < 2 || p1.size() != p0.size()) continue;
    const Eigen::Vector3d d0 = p0.back() - p0.front(), d1 = p1.back() - p1.front();
    if (!(d0.norm() > 0) || !(d1.norm() > 0)) continue;
    // The best similarity of the pair's meta-vertices (Kabsch, weighted).
    std::vector<Eigen::Vector3d> from, to;
    std::vector<double> weights;
    for (const auto& [v, w] : members[b]) {
      from.push_back(meta.source_position[v]);
      to.push_back(meta.target_position[v]);
      weights.push_back(w);
    }
    const Similarity fit = best_similarity(from, to, weights);
    if (!fit.spans_plane) continue;
    const Eigen::Matrix3d& r = fit.rotation;
    const double scale = fit.scale;
    const Eigen::Vector3d &cs = fit.source_centroid, &ct = fit.target_centroid;
    const double degrees =
        std::acos(std::clamp((r * d0).normalized().dot(d1.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
    if (degrees <= kAgainstMapDegrees) continue;
    const std::string name = describe(mb.ref);
    if (mb.automatic[1]) {
      for (size_t k = 0; k < p0.size(); ++k) mb.bones[1].points[k] = ct + scale * r * (p0[k] - cs);
      skeleton.warnings.push_back(cat("the target's automatic bone of meta-bone ", name, " pointed ", std::lround(degrees),
                                      " degrees away from where the correspondence carries the source bone; the morph "
                                      "uses the carried bone (draw the target bone to choose another)"));
    } else if (mb.automatic[0]) {
      for (size_t k = 0; k < p1.size(); ++k) mb.bones[0].points[k] = cs + r.transpose() * (p1[k] - ct) / scale;
      skeleton.warnings.push_back(cat("the source's automatic bone of meta-bone ", name, " pointed ", std::lround(degrees),
                                      " degrees away from where the correspondence carries the target bone; the morph "
                                      "uses the carried bone (draw the source bone to choose another)"));
    } else {
      skeleton.warnings.push_back(cat("the bones you drew for meta-bone ", name, " point ", std::lround(degrees),
                                      " degrees apart once the correspondence carries one onto the other: the morph "
                                      "turns that component over; draw one of them the other way round"));
    }
  }
}

void fit_skeleton_to_meta_mesh(MetaSkeleton& skeleton, const MetaMesh& meta, const Document& doc,
                               const GlobalStage& global) {
  place_null_bones(skeleton, meta, doc, global);
  orient_bones_by_map(skeleton, meta);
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
