// The frames of a morph for writers (`metamorph-cli morph`, exporters): positions at a time by the
// project's interpolation method, each frame measured for report.json (issue 7: volume, area, mean
// and max relative edge-length deviation from the linear blend of edge lengths, triangles whose
// normal flips relative to the previous frame).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/interp/evaluator.h"
#include "core/interp/quality.h"
#include "core/project/document.h"
#include "core/project/pipeline.h"

namespace mm {

class MorphFrames {
 public:
  MorphFrames(const MetaMesh& meta, const SkeletonMorph& morph, const InterpolationSettings& settings,
              const KeyframeSpec& keyframes = {}, int threads = 2);
  // From a document and its global stage: the project's bones, keyframes and settings.
  static MorphFrames of(const Document& doc, const GlobalStage& global, const MetaMesh& meta,
                        const InterpolationSettings& settings);

  // Positions at time t in [0, 1], by meta-mesh vertex (a view of a buffer reused by the next call).
  // Each call is measured, flips against the previous call's positions.
  std::span<const Eigen::Vector3d> positions(double t);
  // The meta-mesh with the positions at time t (also measured).
  TriMesh mesh(double t);

  const FrameEvaluator& evaluator() const { return evaluator_; }
  // {"method", "binding", "blend", "fit_twist", "warnings": [...], "frames": [{"t", "f", "volume",
  // "area", "mean_edge_deviation", "max_edge_deviation", "normal_flips"}, ...]} in call order.
  nlohmann::ordered_json report() const;

 private:
  const MetaMesh* meta_;
  FrameEvaluator evaluator_;
  QualityMeter meter_;
  std::vector<Eigen::Vector3d> current_, previous_;
  bool has_previous_ = false;
  std::vector<std::pair<double, FrameQuality>> measured_;
};

// The project's interpolation settings with command-line overrides ("" keeps the project's):
// method skeleton|linear, binding single|double, blend topology|distance|none. Throws mm::Error
// naming the option and its values.
InterpolationSettings settings_with_overrides(InterpolationSettings settings, const std::string& method,
                                              const std::string& binding, const std::string& blend);

}  // namespace mm
