// Map distortion (issue 15). The convex-combination map of 4.2.5 is bijective, but a long protrusion
// inside one patch (a leg, an ear, a tail with no feature vertex on it) is squeezed exponentially:
// on SHREC'07 fourleg 383 the smallest triangles of a mean-value map hold 1e-30 of the disk, below
// the exact overlay's grid (2^-40), so snapping folded them. map_patch spreads such a map by stretch
// reweighting, with vertex_stretch below. This module also holds:
//   - the symmetric Dirichlet energy |J|^2 + |J^-1|^2 of a planar map against its surface;
//   - minimise_distortion, the optimiser of the low-distortion maps: the scalable locally injective
//     mapping of Rabinovich, Poranne, Panozzo and Sorkine-Hornung 2017 (SLIM): per triangle the
//     Jacobian's closest rotation and a weight matrix from its singular values (the reweighting
//     that makes the quadratic proxy's gradient equal the energy's), one sparse positive-definite
//     solve per iteration over the free vertices, and a line search that never leaves the maps with
//     every triangle counter-clockwise (Smith and Schaefer 2015: the largest step before any
//     triangle's signed area, a quadratic in the step, reaches zero). With a ReferenceMap it lowers
//     the energy of the composed map between the two surfaces, which is what the morph uses;
//     optimising each map against the disk alone made the composed map worse;
//   - map_distortion, the peer benchmark's figure for a whole meta-mesh.
// The boundary never moves, so both maps of a patch keep sharing it.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

namespace mm {

struct MetaMesh;

struct DistortionOptions {
  int max_iterations = 60;
  // Stops when an iteration lowers the energy by less than this fraction.
  double relative_tolerance = 1e-3;
};

struct DistortionResult {
  // Symmetric Dirichlet energy per unit area (4 for an isometry up to the global scale).
  double initial_energy = 0, final_energy = 0;
  int iterations = 0;
  bool injective = false;  // every triangle counter-clockwise at the start (else nothing moved)
};

// The mean over the triangles, weighted by surface area, of the symmetric Dirichlet energy
// |J|^2 + |J^-1|^2 of the map from the surface (scaled to the map's area) to the plane; infinite if
// a triangle is not counter-clockwise. `uv` holds every vertex's map position.
double symmetric_dirichlet(const std::vector<std::array<int, 3>>& triangles, const std::vector<Eigen::Vector3d>& surface,
                           const Eigen::MatrixX2d& uv);

// Per vertex, the L2 stretch of the inverse map (plane to surface, surface scaled to the map's area;
// Sander et al. 2001) over its triangles, area-weighted; divided by its mean over all vertices. Large
// where the map crowds the surface; a triangle that is not counter-clockwise counts as 1e15 (the
// limit of double precision).
std::vector<double> vertex_stretch(const std::vector<std::array<int, 3>>& triangles,
                                   const std::vector<Eigen::Vector3d>& surface, const Eigen::MatrixX2d& uv);

// The map of the other mesh's patch onto the same disk, to follow: with it, minimise_distortion
// lowers the distortion of the composed map (this surface -> disk -> the reference's surface), the
// map the morph uses, instead of this map's own distortion to the disk. Per point of the disk it
// gives the inverse Jacobian of the reference map (disk -> its surface scaled to the disk's area)
// of the triangle holding it.
class ReferenceMap {
 public:
  ReferenceMap(const std::vector<std::array<int, 3>>& triangles, const std::vector<Eigen::Vector3d>& surface,
               const Eigen::MatrixX2d& uv);
  // False when no triangle of non-zero surface area holds `point` (then `inverse` is unchanged).
  bool inverse_jacobian(const Eigen::Vector2d& point, Eigen::Matrix2d& inverse) const;

 private:
  std::vector<std::array<int, 3>> triangles_;
  Eigen::MatrixX2d uv_;
  std::vector<Eigen::Matrix2d> inverse_;
  std::vector<char> valid_;
  int cells_ = 1;
  std::vector<std::vector<int>> grid_;  // per cell of [-1, 1]^2, the triangles whose box meets it
};

// Minimises the symmetric Dirichlet energy of the planar map `uv` (one row per vertex) of the
// triangulated disk `triangles` with the surface positions `surface`, moving only vertices
// `fixed_count` and above. The map must be injective on entry (every triangle counter-clockwise);
// it stays injective. With a `reference`, the energy is that of the composed map (see ReferenceMap).
DistortionResult minimise_distortion(const std::vector<std::array<int, 3>>& triangles,
                                     const std::vector<Eigen::Vector3d>& surface, int fixed_count, Eigen::MatrixX2d& uv,
                                     const DistortionOptions& options = {}, const ReferenceMap* reference = nullptr);

// The map-distortion figure of the peer benchmark (../shared/peer/peer_metric.py; Schmidt, Pieper
// and Kobbelt 2023) for the map between the meta-mesh on the source (frame 0) and on the target
// (frame 1): both embeddings scaled to unit area over the faces judged; per face, in the triangles'
// own frames, J from source to target and d = max(sigma_max, 1 / sigma_min) (1 for an isometry up
// to scale). Faces of normalised area under kNearDegenerateShare on either side are counted and left
// out, as the peer's script does. `judged` per G_st node (MetaMesh::face_component): false for null
// components, whose faces have no map. `left_out` (empty, or per meta-mesh face): faces of judged
// nodes not judged either (the small null components merged into a neighbour's pair).
inline constexpr double kNearDegenerateShare = 1e-12;
struct MapDistortion {
  double mean = 0, p95 = 0, max = 0;
  int faces = 0;           // judged and not near-degenerate
  int near_degenerate = 0;  // judged faces left out
};
MapDistortion map_distortion(const MetaMesh& meta, const std::vector<char>& judged,
                             const std::vector<char>& left_out = {});

}  // namespace mm
