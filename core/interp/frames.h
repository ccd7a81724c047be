// The frames of a morph for writers (`metamorph-cli morph`, exporters): positions at a time by the
// project's interpolation method, each frame measured for report.json (issues 7, 17, 21: volume
// against the blend of the end volumes, area, edge-length deviation from the blend of the end
// lengths, triangles facing away from both ends, folds) with a warning for each frame that fails.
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

  const FrameEvaluator& evaluator() const { return evaluator_; }
  // {"method", "binding", "blend", "fit_twist" (null for the linear method), "warnings": [...],
  // "frames": [{"t", "f", "volume", "volume_blend", "volume_kept", "area", "mean_edge_deviation",
  // "max_edge_deviation", "flipped_faces", "folds", "step_flips"}, ...]} in call order (FrameQuality
  // defines each figure; docs/interpolation.md).
  nlohmann::ordered_json report() const;
  // The evaluator's warnings, then one per measured frame that keeps less than kMinVolumeKept of
  // the blend of the end volumes, folds, or has triangles facing away from both ends, naming the
  // meta-component where it goes most wrong (FrameQuality::worst_component) by `component_names`
  // (MorphStage::node_names) when they are given.
  std::vector<std::string> frame_warnings(std::span<const std::string> component_names = {}) const;
  static constexpr double kMinVolumeKept = 0.7;

 private:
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
