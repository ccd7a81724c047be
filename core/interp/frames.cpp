#include "core/interp/frames.h"

#include "core/base/error.h"
#include "core/interp/stage.h"

namespace mm {

MorphFrames::MorphFrames(const MetaMesh& meta, const SkeletonMorph& morph, const InterpolationSettings& settings,
                         const KeyframeSpec& keyframes, int threads)
    : meta_(&meta),
      evaluator_(meta, morph, settings, keyframes, threads),
      meter_(meta.mesh, meta.source_position, meta.target_position),
      current_(meta.n_vertices()),
      previous_(meta.n_vertices()) {}

MorphFrames MorphFrames::of(const Document& doc, const GlobalStage& global, const MetaMesh& meta,
                            const InterpolationSettings& settings) {
  const auto spec = interpolation_spec(doc);
  const SkeletonMorph morph(meta_skeleton(doc, global, spec.skeleton), spec.keyframes, {settings.translation, settings.rotation});
  return MorphFrames(meta, morph, settings, spec.keyframes);
}

std::span<const Eigen::Vector3d> MorphFrames::positions(double t) {
  std::swap(current_, previous_);
  evaluator_.evaluate(t, current_);
  measured_.emplace_back(t, meter_.measure(current_, evaluator_.frame(t),
                                           has_previous_ ? std::span<const Eigen::Vector3d>(previous_)
                                                         : std::span<const Eigen::Vector3d>()));
  has_previous_ = true;
  return current_;
}

TriMesh MorphFrames::mesh(double t) {
  const auto p = positions(t);
  TriMesh m = meta_->mesh;
  for (auto v : m.vertices()) m.set_point(v, to_om(p[v.idx()]));
  return m;
}

nlohmann::ordered_json MorphFrames::report() const {
  const auto& s = evaluator_.settings();
  nlohmann::ordered_json j;
  j["method"] = method_name(s.method);
  j["binding"] = binding_name(s.binding);
  j["blend"] = blend_name(s.blend);
  j["fit_twist"] = s.fit_twist;
  j["warnings"] = evaluator_.warnings();
  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  for (const auto& [t, q] : measured_)
    frames.push_back({{"t", t},
                      {"f", evaluator_.frame(t)},
                      {"volume", q.volume},
                      {"area", q.area},
                      {"mean_edge_deviation", q.mean_edge_deviation},
                      {"max_edge_deviation", q.max_edge_deviation},
                      {"normal_flips", q.normal_flips}});
  j["frames"] = frames;
  return j;
}

InterpolationSettings settings_with_overrides(InterpolationSettings s, const std::string& method, const std::string& binding,
                                              const std::string& blend) {
  if (method == "skeleton") {
    s.method = InterpolationMethod::kSkeleton;
  } else if (method == "linear") {
    s.method = InterpolationMethod::kLinear;
  } else if (!method.empty()) {
    throw Error(cat("unknown --method `", method, "`; use skeleton (skeleton-guided, thesis 5.4) or linear"));
  }
  if (binding == "single") {
    s.binding = BindingKind::kSingle;
  } else if (binding == "double") {
    s.binding = BindingKind::kDouble;
  } else if (binding == "smooth") {
    s.binding = BindingKind::kSmooth;
  } else if (!binding.empty()) {
    throw Error(cat("unknown --binding `", binding, "`; use single, double (thesis 5.4.2, 5.4.3) or smooth"));
  }
  if (blend == "topology") {
    s.blend = BlendMode::kTopology;
  } else if (blend == "distance") {
    s.blend = BlendMode::kDistance;
  } else if (blend == "none") {
    s.blend = BlendMode::kNone;
  } else if (!blend.empty()) {
    throw Error(cat("unknown --blend `", blend, "`; use topology, distance or none"));
  }
  return s;
}

}  // namespace mm
