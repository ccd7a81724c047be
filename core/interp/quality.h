// Per-frame quality figures of a morph (issue 7, `report.json` of `metamorph-cli morph`): enclosed
// volume, area, how far edge lengths stray from the linear blend of their source and target lengths,
// and how many triangles turn over from one frame to the next.
#pragma once

#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

#include "core/mesh/mesh.h"

namespace mm {

struct FrameQuality {
  double volume = 0;  // signed volume enclosed (positive for a closed outward surface)
  double area = 0;
  // Over edges: |l(f) - L(f)| / L(f) with L(f) = (1 - f) l_s + f l_t, the linear blend of the edge's
  // source and target lengths (edges with L(f) = 0 are skipped).
  double mean_edge_deviation = 0;
  double max_edge_deviation = 0;
  // Triangles whose normal points against their normal at the previous frame (0 without one);
  // triangles of zero area at either frame are not counted.
  int normal_flips = 0;
};

// Precomputes the edges and their end lengths of a meta-mesh; measures frames.
class QualityMeter {
 public:
  // `topology` gives faces and edges; positions are by vertex index.
  QualityMeter(const TriMesh& topology, std::span<const Eigen::Vector3d> source, std::span<const Eigen::Vector3d> target);
  // Figures for `positions` at frame f; `previous` (same size, or empty) is the previous frame.
  FrameQuality measure(std::span<const Eigen::Vector3d> positions, double f,
                       std::span<const Eigen::Vector3d> previous = {}) const;

  size_t n_vertices() const { return n_vertices_; }

 private:
  size_t n_vertices_ = 0;
  std::vector<std::array<int, 3>> faces_;
  std::vector<std::array<int, 2>> edges_;
  std::vector<double> source_length_, target_length_;
};

// Signed volume and area of a triangle list over positions.
double signed_volume(std::span<const std::array<int, 3>> faces, std::span<const Eigen::Vector3d> positions);
// Triangles whose normal at `b` points against their normal at `a`.
int count_flipped(const TriMesh& topology, std::span<const Eigen::Vector3d> a, std::span<const Eigen::Vector3d> b);

}  // namespace mm
