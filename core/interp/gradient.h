// Gradient-domain interpolation (ours, issue 17), after Alexa et al. 2000 (as-rigid-as-possible shape
// interpolation) and Xu et al. 2005 (Poisson shape interpolation): every triangle of the meta-mesh
// turns and stretches from its source to its target shape on its own, and one sparse least-squares
// solve per frame stitches the triangles back into a mesh.
//
// Per triangle f, A_f is the linear map that takes the source triangle onto the target triangle
// (its two edges and its normal scaled to the square root of the area, as in deformation
// transfer). Polar decomposition A_f = R_f S_f (R_f a rotation, S_f symmetric). At frame t the
// triangle's edges are asked to be
//     A_f(t) = C_c(t) · exp(t w_f) · ((1 - t) I + t S_f),   exp(w_f) = C_c^T R_f
// applied to its source edges, with C_c the best rotation of the vertices of its meta-component c
// (Kabsch, source onto target) and C_c(t) = slerp(I, C_c, t): each triangle's own rotation is taken
// relative to its component's, so the triangles of a component turn together. The relative rotation
// is kept as a rotation vector w_f and turned by exp(t w_f); where it is over 90 degrees, w_f is the
// shorter or the longer way round, whichever is closer to its neighbours' (cohere_turns), so that
// neighbours on either side of a half turn turn the same way instead of tearing apart (on the peer
// pairs, 2026-12-20: cat-horse's folds at t = .5 went from 24 to 3, fourleg 381-382's from 10 to 0).
// A triangle degenerate at either end asks for the linear blend of its edges.
// The positions minimise Σ_f Σ_edges w_e |(x_j - x_i) - A_f(t) (s_j - s_i)|² with w_e = 1 / L_e²
// (L_e the mean of the edge's end lengths, bounded below by 1e-3 of the mean edge length), so every
// edge counts by its relative error and the overlay's short edges do not crumple. The matrix is the
// same at every frame: it is factorised once (Eigen's SimplicialLDLT, vertex 0 held), and a frame
// costs one right-hand side (the faces on two threads) and one forward and back substitution that
// carries the three coordinates together (one pass over the factor instead of three). The
// result is translated so that its vertex centroid follows the linear blend of the end centroids.
// At t = 0 and t = 1 the request is the source and target shape exactly; FrameEvaluator returns the
// end positions bit for bit there.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <span>
#include <vector>

#include "core/param/meta_mesh.h"

namespace mm {

class GradientMorph {
 public:
  // Precomputes the per-triangle decompositions and factorises the system. Throws mm::Error if the
  // meta-mesh's per-vertex arrays do not match it or the system cannot be factorised.
  explicit GradientMorph(const MetaMesh& mesh);
  ~GradientMorph();
  GradientMorph(GradientMorph&&) noexcept;
  GradientMorph& operator=(GradientMorph&&) noexcept;

  size_t n_vertices() const { return n_; }
  // Positions at frame t in [0, 1] into `out` (n_vertices() entries). `component_frames`, if not
  // empty, gives each meta-component its own frame (per-component time warps) in place of t for its
  // triangles; `component_turns`, if not empty, turns each meta-component's request by a further
  // rotation D_c on the left (the skeleton's bone keyframes: the keyed pose against the unkeyed one).
  // The centroid follows the blend at t.
  void evaluate(double t, std::span<Eigen::Vector3d> out, std::span<const double> component_frames = {},
                std::span<const Eigen::Matrix3d> component_turns = {}) const;
  // Triangles whose request blends edges linearly (degenerate at an end, e.g. null components).
  size_t linear_triangles() const { return linear_triangles_; }
  // The turn of meta-component c as a whole (its best rotation C_c, source onto target), degrees.
  size_t components() const { return component_rotation_.size(); }
  double component_turn_degrees(size_t c) const;

 private:
  struct Solver;
  size_t n_ = 0;
  std::vector<std::array<int, 3>> faces_;
  std::vector<int> face_component_;
  std::vector<Eigen::Vector3d> source_, target_;
  Eigen::Vector3d source_centroid_, target_centroid_;
  void cohere_turns(const TriMesh& mesh, const std::vector<double>& angle);
  // Per face: the relative rotation C_c^T R_f as a rotation vector (axis times angle; its length may
  // exceed π where coherence with the neighbours asks for the longer way), the stretch S_f, and
  // whether it is linear.
  std::vector<Eigen::Vector3d> relative_;
  std::vector<Eigen::Matrix3d> stretch_;
  std::vector<char> linear_;
  std::vector<Eigen::Quaterniond> component_rotation_;  // C_c per meta-component
  // Per face and edge k (from corner k to corner k + 1): the weight w_e.
  std::vector<std::array<double, 3>> weight_;
  size_t linear_triangles_ = 0;
  std::unique_ptr<Solver> solver_;
};

}  // namespace mm
