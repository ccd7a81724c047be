// Interpolation settings (thesis 5.4, 5.5): the typed view of the project file's `interpolation`
// section, and time warps.
//
//   "interpolation": {
//     "method": "skeleton",            // or "linear" (the baseline) or "gradient" (gradient.h)
//     "binding": "double",             // or "single" (5.4.2, 5.4.3)
//     "blend": "distance",             // or "topology" or "none" (5.4.4)
//     "blend_hops": 3,                 // topology: edges from the boundary to full weight
//     "blend_distance": 0.25,          // distance: fraction of sqrt(component area) to full weight
//     "translation": "linear",         // or "spline": translations and lengths through keyframes
//     "rotation": "slerp",             // or "spline": rotations through keyframes
//     "fit_twist": true,               // roll each meta-bone's frames at frame 1 to fit the vertex
//                                      // correspondence (docs/interpolation.md)
//     "time_warp": {"ease_in": 0.5, "ease_out": 0.5},     // or {"curve": [[t, f], ...]}
//     "component_time_warps": [{"bone": {"source": ["left"], "target": ["left"]},
//                               "warp": {"ease_in": 1, "ease_out": 0}}]}
// Every key is optional; the defaults are those shown.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/interp/binding.h"
#include "core/skeleton/curves.h"
#include "core/skeleton/spec.h"

namespace mm {

struct Project;

enum class InterpolationMethod { kSkeleton, kLinear, kGradient };
enum class BlendMode { kNone, kTopology, kDistance };

// A time warp f(t) (thesis 5.5: q(t) = p(f(t))) from [0, 1] onto [0, 1] with f(0) = 0, f(1) = 1.
// Ease: the cubic Hermite curve with slopes 1 - ease_in at t = 0 and 1 - ease_out at t = 1 (0: no
// easing, the identity when both are 0; 1: starts / stops at rest); monotone for amounts in [0, 1].
// Curve: the monotone cubic (Fritsch-Carlson) through user points (t_i, f_i), t strictly increasing
// from 0 to 1, f in [0, 1], first (0, 0) and last (1, 1); a non-monotone curve runs the morph back.
struct TimeWarp {
  double ease_in = 0, ease_out = 0;
  std::vector<Eigen::Vector2d> curve;  // empty: ease
  bool identity() const { return curve.empty() && ease_in == 0 && ease_out == 0; }
  double operator()(double t) const;
  bool operator==(const TimeWarp&) const = default;
};
// Throws mm::Error naming the problem ("ease_in must be in [0, 1]", ...).
void check_time_warp(const TimeWarp& warp);

struct ComponentTimeWarp {
  BoneRef bone;
  TimeWarp warp;
  bool operator==(const ComponentTimeWarp&) const = default;
};

struct InterpolationSettings {
  // The gradient method by default (issue 17): on T-U, cow-triceratops and the peer pairs it keeps
  // more of the volume and folds less than the skeleton-guided method (docs/performance.md).
  InterpolationMethod method = InterpolationMethod::kGradient;
  // Smooth binding by default (ours; binding.h): on T-U it folds and stretches less than the
  // thesis's double binding, and on single-segment bones it is the same as single binding.
  BindingKind binding = BindingKind::kSmooth;
  BlendMode blend = BlendMode::kDistance;
  int blend_hops = 3;
  double blend_distance = 0.25;
  CurveKind translation = CurveKind::kLinear;
  CurveKind rotation = CurveKind::kLinear;
  bool fit_twist = true;
  TimeWarp time_warp;
  std::vector<ComponentTimeWarp> component_time_warps;
  bool operator==(const InterpolationSettings&) const = default;
};

// Reading (mm::Error "<file>: interpolation.blend: ..."; null means all defaults) and writing
// (null for all defaults).
InterpolationSettings interpolation_settings_from_json(const nlohmann::json& section, const std::string& file);
nlohmann::json interpolation_settings_to_json(const InterpolationSettings& settings);
InterpolationSettings interpolation_settings(const Project& project, const std::string& file = "project");

const char* method_name(InterpolationMethod m);
const char* binding_name(BindingKind b);
const char* blend_name(BlendMode b);

}  // namespace mm
