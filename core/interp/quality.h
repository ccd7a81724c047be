// Per-frame quality figures of a morph (issue 7, `report.json` of `metamorph-cli morph`): enclosed
// volume against the blend of the end volumes, area, how far edge lengths stray from the linear blend
// of their source and target lengths, triangles facing away from both ends, folds that neither end
// has, and (for tests comparing methods) triangles turned over since the previous frame.
#pragma once

#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

#include "core/mesh/mesh.h"

namespace mm {

struct FrameQuality {
  double volume = 0;  // signed volume enclosed (positive for a closed outward surface)
  // (1 - f) V_s + f V_t: the linear blend of the end volumes, which a good frame keeps (issue 17).
  double volume_blend = 0;
  double area = 0;
  // Over edges: |l(f) - L(f)| / L(f) with L(f) = (1 - f) l_s + f l_t, the linear blend of the edge's
  // source and target lengths (edges with L(f) = 0 are skipped).
  double mean_edge_deviation = 0;
  double max_edge_deviation = 0;
  // Triangles facing away from both ends: their normal makes more than 90 degrees with their normal
  // at t = 0 and with their normal at t = 1. A triangle turning from one end's normal to the other's
  // along the shorter arc never counts, so the figure does not depend on how the frames are sampled
  // (issue 21). Triangles of zero area in the frame or at an end are not counted.
  int flipped = 0;
  // Interior edges whose two triangles are more than 150 degrees apart (normals) while at both ends
  // they are at most 90 degrees apart: a fold that neither input has (issue 17).
  int folds = 0;
  // Triangles whose normal points against their normal at the previous frame (0 without one);
  // triangles of zero area at either frame are not counted. Depends on the sampling: for comparing
  // methods at a fixed sampling (tests), not for report.json.
  int normal_flips = 0;
  // The meta-component where the frame goes most wrong (needs face labels, else -1): the one with the
  // most folds and facing-away triangles, or, when there are none, the largest mean edge-length
  // deviation. Warnings name it (issue 17: "which frame and component").
  int worst_component = -1;
};

// Precomputes the edges and their end lengths of a meta-mesh; measures frames.
class QualityMeter {
 public:
  // `topology` gives faces and edges; positions are by vertex index. `face_labels` (empty, or one
  // non-negative label per face: MetaMesh::face_component) lets each frame name its worst component.
  QualityMeter(const TriMesh& topology, std::span<const Eigen::Vector3d> source, std::span<const Eigen::Vector3d> target,
               std::span<const int> face_labels = {});
  // Figures for `positions` at frame f; `previous` (same size, or empty) is the previous frame.
  FrameQuality measure(std::span<const Eigen::Vector3d> positions, double f,
                       std::span<const Eigen::Vector3d> previous = {}) const;

  size_t n_vertices() const { return n_vertices_; }

 private:
  size_t n_vertices_ = 0;
  std::vector<std::array<int, 3>> faces_;
  std::vector<std::array<int, 2>> edges_;
  std::vector<double> source_length_, target_length_;
  double source_volume_ = 0, target_volume_ = 0;
  std::vector<Eigen::Vector3d> source_normal_, target_normal_;  // per face, unit (zero for a degenerate face)
  std::vector<std::array<int, 2>> calm_edges_;                  // face pairs of the interior edges calm at both ends
  std::vector<int> face_label_, edge_label_;                    // empty without labels
  int labels_ = 0;
};

// Signed volume and area of a triangle list over positions.
double signed_volume(std::span<const std::array<int, 3>> faces, std::span<const Eigen::Vector3d> positions);
// Triangles whose normal at `b` points against their normal at `a`.
int count_flipped(const TriMesh& topology, std::span<const Eigen::Vector3d> a, std::span<const Eigen::Vector3d> b);

}  // namespace mm
