#include "core/interp/frames.h"

#include <cmath>

#include "core/base/error.h"
#include "core/interp/stage.h"

namespace mm {

MorphFrames::MorphFrames(const MetaMesh& meta, const SkeletonMorph& morph, const InterpolationSettings& settings,
                         const KeyframeSpec& keyframes, int threads)
    : evaluator_(meta, morph, settings, keyframes, threads),
      meter_(meta.mesh, meta.source_position, meta.target_position, meta.face_component),
      current_(meta.n_vertices()),
      previous_(meta.n_vertices()) {}

MorphFrames MorphFrames::of(const Document& doc, const GlobalStage& global, const MetaMesh& meta,
                            const InterpolationSettings& settings) {
  const auto spec = interpolation_spec(doc);
  MetaSkeleton skeleton = meta_skeleton(doc, global, spec.skeleton);
  fit_skeleton_to_meta_mesh(skeleton, meta, doc, global);
  const SkeletonMorph morph(std::move(skeleton), spec.keyframes, {settings.translation, settings.rotation});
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

nlohmann::ordered_json MorphFrames::report() const {
  const auto& s = evaluator_.settings();
  nlohmann::ordered_json j;
  j["method"] = method_name(s.method);
  // Binding and blending belong to the skeleton-guided method only.
  const bool skeleton = s.method == InterpolationMethod::kSkeleton;
  j["binding"] = skeleton ? nlohmann::ordered_json(binding_name(s.binding)) : nlohmann::ordered_json();
  j["blend"] = skeleton ? nlohmann::ordered_json(blend_name(s.blend)) : nlohmann::ordered_json();
  j["fit_twist"] = skeleton ? nlohmann::ordered_json(s.fit_twist) : nlohmann::ordered_json();
  j["warnings"] = frame_warnings();
  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  for (const auto& [t, q] : measured_)
    frames.push_back({{"t", t},
                      {"f", evaluator_.frame(t)},
                      {"volume", q.volume},
                      {"volume_blend", q.volume_blend},
                      {"volume_kept", q.volume_blend != 0 ? q.volume / q.volume_blend : 1.0},
                      {"area", q.area},
                      {"mean_edge_deviation", q.mean_edge_deviation},
                      {"max_edge_deviation", q.max_edge_deviation},
                      {"flipped_faces", q.flipped},
                      {"folds", q.folds},
                      {"step_flips", q.normal_flips}});
  j["frames"] = frames;
  return j;
}

std::vector<std::string> MorphFrames::frame_warnings(std::span<const std::string> component_names) const {
  std::vector<std::string> out = evaluator_.warnings();
  for (size_t i = 0; i < measured_.size(); ++i) {
    const auto& [t, q] = measured_[i];
    std::vector<std::string> what;
    if (q.volume_blend > 0 && q.volume < kMinVolumeKept * q.volume_blend)
      what.push_back(cat("keeps ", static_cast<int>(std::lround(100 * q.volume / q.volume_blend)),
                         " % of the blend of the end volumes (the body collapses)"));
    if (q.folds > 0) what.push_back(cat(q.folds, " fold", q.folds == 1 ? "" : "s", " that neither input has"));
    if (q.flipped > 0)
      what.push_back(cat(q.flipped, " triangle", q.flipped == 1 ? "" : "s", " facing away from both ends"));
    if (what.empty()) continue;
    std::string text = cat("frame at t = ", t);
    if (q.worst_component >= 0 && static_cast<size_t>(q.worst_component) < component_names.size())
      text += cat(" (worst in ", component_names[q.worst_component], ")");
    text += ": ";
    for (size_t k = 0; k < what.size(); ++k) text += (k ? "; " : "") + what[k];
    out.push_back(text + "; try another method or binding, or add keyframes or feature pairs there");
  }
  return out;
}

InterpolationSettings settings_with_overrides(InterpolationSettings s, const std::string& method, const std::string& binding,
                                              const std::string& blend) {
  if (method == "skeleton") {
    s.method = InterpolationMethod::kSkeleton;
  } else if (method == "linear") {
    s.method = InterpolationMethod::kLinear;
  } else if (method == "gradient") {
    s.method = InterpolationMethod::kGradient;
  } else if (!method.empty()) {
    throw Error(cat("unknown --method `", method,
                    "`; use skeleton (skeleton-guided, thesis 5.4), gradient (every triangle turned and stretched, one solve per frame) or linear"));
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
  // Binding and blending are the skeleton-guided method's: asking for one picks that method, and
  // asking for one with another method is a mistake, not something to ignore.
  if (!binding.empty() || !blend.empty()) {
    if (method.empty())
      s.method = InterpolationMethod::kSkeleton;
    else if (s.method != InterpolationMethod::kSkeleton)
      throw Error(cat(binding.empty() ? "--blend" : "--binding", " applies to the skeleton-guided method only, not to --method ",
                      method, "; leave it out, or use --method skeleton"));
  }
  return s;
}

}  // namespace mm
