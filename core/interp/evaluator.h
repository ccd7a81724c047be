// Frame evaluation of the morph (thesis 5.4, 5.5): precompute once per meta-mesh and settings, then
// evaluate(t, out) per frame into a buffer the caller reuses. This is what the editor's frame view
// and `metamorph-cli morph` call.
//
// Time and frames: t in [0, 1] is the time of the animation; the whole-morph time warp gives the
// frame f = W(t), and a per-component warp w_c gives meta-bone c (its parameters relative to its
// reference and its vertices' binding parameters) the frame f_c = w_c(W(t)). Keyframes are placed in
// frames, not times. t = 0 returns the source positions and t = 1 the target positions exactly
// (bit for bit), with or without keyframes and warps.
//
// Methods:
//   linear    v(f) = (1 - f) v_s + f v_t, f the frame of the vertex's home component.
//   skeleton  single, double or smooth binding of every vertex to its home meta-bone (binding.h), blended
//             near component boundaries with the partner meta-bone (blending.h); vertex keyframes
//             add binding keys at their frames, converted with the skeleton pose there (5.5).
//             With `fit_twist`, each meta-bone's frames at frame 1 are first rolled about the bone
//             by the angle that best turns its vertices' local coordinates at frame 0 onto those at
//             frame 1 (a least-squares rotation in the plane across the bone), so that a component
//             the correspondence twists about its bone turns rigidly instead of passing through its
//             bone; morph() is then that rolled skeleton morph.
//   gradient  every triangle turned and stretched from its source to its target shape, the mesh
//             stitched by one prefactored least-squares solve per frame (gradient.h; ours, issue
//             17). It follows the time warps (each meta-component's triangles at their bone's frame)
//             and the turns of bone keyframes: each meta-component's request is turned further by
//             its meta-bone's keyed pose against the unkeyed pose at the same frame; a vertex
//             keyframe moves its vertex alone by its offset from the unkeyed solve. Moves of bone
//             keyframes pose only the meta-skeleton that is drawn (a warning says so).
// Per-vertex data is kept in vertex order, each vertex's binding parameters contiguous, so a frame
// streams through memory once; the loop runs on `threads` threads (std::thread, started once).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/interp/binding.h"
#include "core/interp/blending.h"
#include "core/interp/gradient.h"
#include "core/interp/parallel.h"
#include "core/interp/settings.h"
#include "core/param/meta_mesh.h"
#include "core/skeleton/morph.h"
#include "core/skeleton/spec.h"

namespace mm {

class FrameEvaluator {
 public:
  // `morph` is the skeleton morph of the meta-skeleton of the same G_st as the meta-mesh: meta-bone i
  // drives the faces whose face_component is i. Throws mm::Error if a face names no meta-bone, or the
  // meta-mesh's per-vertex arrays do not match its vertices. Vertex keyframes naming no meta-vertex,
  // and time warps naming no meta-bone, are ignored with a warning.
  FrameEvaluator(const MetaMesh& mesh, const SkeletonMorph& morph, const InterpolationSettings& settings,
                 const KeyframeSpec& keyframes = {}, int threads = 2);
  ~FrameEvaluator();
  FrameEvaluator(FrameEvaluator&&) noexcept;
  FrameEvaluator& operator=(FrameEvaluator&&) noexcept;

  size_t n_vertices() const { return source_.size(); }
  const InterpolationSettings& settings() const { return settings_; }
  const SkeletonMorph& morph() const { return morph_; }
  const std::vector<std::string>& warnings() const { return warnings_; }

  // The frame of the whole morph at time t, and each meta-bone's frame.
  double frame(double t) const;
  void bone_frames(double t, std::vector<double>& out) const;

  // Vertex positions at time t into `out` (n_vertices() entries, by meta-mesh vertex index).
  // `posed_by`, if given, poses the meta-skeleton instead of morph(): a morph of the same
  // meta-skeleton and end rolls through other bone keyframes (SkeletonMorph::with_keyframes), which
  // leave the bindings at frames 0 and 1 as they are: the editor's preview of a keyframe being
  // dragged. (Vertex keyframes keep the bindings made with morph()'s poses at their frames.)
  void evaluate(double t, std::span<Eigen::Vector3d> out, const SkeletonMorph* posed_by = nullptr);
  // The skeleton pose of the last evaluate() (for drawing the meta-skeleton in the frame view).
  const SkeletonPose& pose() const { return pose_; }
  // The skeleton pose at time t without evaluating the mesh.
  void skeleton_pose(double t, SkeletonPose& out) const;

  // Blending (5.4.4): per-vertex home and partner meta-components and weights (Fig 5.10).
  const BlendWeights& blend() const { return blend_; }

  // Memory traffic of one evaluate(): bytes of per-vertex data read and of positions written.
  size_t bytes_read_per_frame() const;
  size_t bytes_written_per_frame() const { return n_vertices() * sizeof(Eigen::Vector3d); }

 private:
  struct KeyedVertex;
  void fit_twist(const MetaMesh& mesh);
  void precompute_skeleton(const MetaMesh& mesh, const KeyframeSpec& keyframes);
  void precompute_keyed(const MetaMesh& mesh, const KeyframeSpec& keyframes);
  void split_work();
  void set_pose_rows();
  void evaluate_range(size_t begin, size_t end, std::span<Eigen::Vector3d> out) const;
  void place_keyed(double f, std::span<const double> frames, std::span<const Eigen::Matrix3d> turns,
                   std::span<Eigen::Vector3d> out);

  InterpolationSettings settings_;
  SkeletonMorph morph_;
  std::unique_ptr<GradientMorph> gradient_;  // the gradient method's prefactored system
  std::unique_ptr<SkeletonMorph> plain_;     // the gradient method's: morph_ without keyframes
  SkeletonPose plain_pose_;
  std::vector<Eigen::Vector3d> unkeyed_;  // the gradient method's frame without the keyed turns
  std::vector<std::string> warnings_;
  std::vector<Eigen::Vector3d> source_, target_;
  std::vector<int> home_bone_;           // per vertex
  int stride_ = 0;                       // doubles per vertex binding record: 8 single or smooth, 16 double
  std::vector<double> home_;             // per vertex: ratio0, ratio1, local0[3], local1[3] (then secondary)
  std::vector<int> partner_vertex_, partner_bone_;  // blended vertices, ascending vertex
  std::vector<double> partner_;          // per blended vertex: u0, u1, then a binding record
  std::vector<KeyedVertex> keyed_;       // vertices with vertex keyframes
  std::vector<TimeWarp> bone_warp_;      // per meta-bone
  bool component_warps_ = false;
  BlendWeights blend_;
  std::vector<std::vector<double>> partition_;  // per meta-bone: relative-length partition
  std::vector<size_t> split_;            // the threads' vertex ranges (parts + 1 bounds), by cost

  // Per-frame state, reused.
  std::vector<double> frames_;
  SkeletonPose pose_;
  std::vector<SegmentRow> rows_;
  std::vector<BoneRows> bones_;
  std::unique_ptr<WorkerPool> pool_;
};

}  // namespace mm
