// Independent checks of a meta-mesh against the original surfaces (issue 6, "Checked by"): how far
// frame 0 is from the source surface and frame 1 from the target surface, and its topology.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/param/meta_mesh.h"

namespace mm {

// The distance from p to the triangle (a, b, c) (to its nearest edge when it is degenerate).
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c);
// point_triangle_distance(p, a, b, c) <= tolerance, most often decided without it: a point farther
// than the tolerance from the triangle's bounding box or from its plane is not within it.
bool point_triangle_within(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c, double tolerance);

// Largest distance from `points` to the triangles of `mesh` (the same units as the positions): for
// every point the smallest point-triangle distance (double precision) over all triangles, found
// through a bounding-volume hierarchy of the triangles, so the cost grows as (points + triangles)
// times log(triangles). 0 when either is empty.
double max_distance_to_surface(const std::vector<Eigen::Vector3d>& points, const TriMesh& mesh);
// The same, with a hint per point: `near_vertex[i]` is a vertex of `mesh` that points[i] is expected
// to lie next to (or -1; missing entries count as -1). The triangles around it are tried first, and
// the hierarchy is built only for points they do not settle. The result does not depend on the hints.
double max_distance_to_surface(const std::vector<Eigen::Vector3d>& points, const TriMesh& mesh,
                               const std::vector<int>& near_vertex);

struct MetaMeshCheck {
  int vertices = 0, triangles = 0, genus = 0;
  bool closed = false, manifold = false;
  double source_max_distance = 0, target_max_distance = 0;  // relative to each mesh's bounding-box diagonal
  // The other way round: how far the original meshes' vertices are from frames 0 and 1 (0 for the
  // overlay, which contains them; the approximation error of the resample mode).
  double source_coverage_error = 0, target_coverage_error = 0;
  double source_area = 0, target_area = 0;                  // of frames 0 and 1
  int degenerate_source = 0, degenerate_target = 0;         // zero-area triangles at frames 0 and 1
};
MetaMeshCheck check_meta_mesh(const MetaMesh& meta, const TriMesh& source, const TriMesh& target);

// The meta-mesh's connectivity with the positions of frame f in [0, 1], linearly interpolated.
TriMesh linear_frame(const MetaMesh& meta, double f);

}  // namespace mm
