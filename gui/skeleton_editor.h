// The object view's skeletons (thesis 5.2-5.3; issue 8): both meshes' bones drawn over them (the
// automatic ones and those the user drew), bone editing through the project's commands (drag a
// skeletal vertex in the view, type its position, insert, delete, reverse, reset to automatic), and
// the skeleton-morph preview over f, available as soon as the global correspondence exists (the
// thesis advises checking the skeleton morph before any local work).
//
// The skeletons and the skeleton morph are computed on the worker from copies of the document's
// decompositions and sections; the view shows the last finished result meanwhile.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/interp/settings.h"
#include "core/skeleton/morph.h"
#include "core/skeleton/skeleton.h"
#include "gui/camera.h"
#include "gui/frame.h"
#include "gui/renderer.h"

namespace mm::gui {

// What the worker computed for one document revision.
struct SkeletonResult {
  std::uint64_t revision = 0;
  std::array<Skeleton, 2> skeletons;                  // per side
  std::array<std::vector<std::string>, 2> names;      // per side, per bone: the component's name
  std::shared_ptr<const SkeletonMorph> morph;         // null when the global stage failed
  InterpolationSettings settings;                     // time warps for the preview
  std::string morph_error;                            // why there is no morph
};

class SkeletonEditor {
 public:
  SkeletonEditor();
  ~SkeletonEditor();

  // View options (the Skeletons section of the tools panel).
  bool show = false;     // draw the bones over both meshes (off: they would hide the component colours)
  bool preview = false;  // the source viewport shows the skeleton morph at `f` instead of the mesh
  bool play = false;     // advance f (loops)
  double f = 0.5;

  // A new document: drops results and gestures.
  void reset();
  // Queues the computation for the document's revision if it is not the last one requested.
  void request(FrameContext& ctx);
  const SkeletonResult* result() const { return result_.get(); }

  // The tools-panel section. `selection` is each side's selected components (the bones edited).
  void draw_panel(FrameContext& ctx, const std::array<std::vector<ComponentId>, 2>& selection);
  // Advances the preview while playing (seconds since the last frame).
  void advance(double dt);

  // ---- Viewport gestures (local logical pixels) ----
  // A press at `local`: grabs the skeletal vertex drawn within a few pixels, if any (then the view
  // does not rotate). Only while bones are shown and not previewing.
  bool press(int side, const glm::dvec2& local, const ArcballCamera& camera, const glm::dvec2& viewport, float ui_scale);
  // Moves the grabbed vertex in the plane through it facing the camera.
  void drag(int side, const glm::dvec2& local, const ArcballCamera& camera, const glm::dvec2& viewport);
  // Ends the gesture: the move becomes an EditBoneCommand.
  void release(FrameContext& ctx);
  bool dragging() const { return grab_.has_value(); }
  // Ends the gesture without a change.
  void cancel_grab() { grab_.reset(); }
  // The skeletal vertex a press at `local` would grab: (bone, vertex), or nothing.
  std::optional<std::pair<int, int>> vertex_at(int side, const glm::dvec2& local, const ArcballCamera& camera,
                                               const glm::dvec2& viewport, float ui_scale) const;

  // ---- Drawing ----
  // The source viewport draws no mesh while previewing.
  bool hides_mesh(int side) const { return preview && side == 0 && result_ && result_->morph; }
  // The overlays of a viewport (uploads its buffers); `selection` highlights the selected bones.
  void overlays(int side, float pixel_scale, const std::vector<ComponentId>& selection, std::vector<Overlay>& out);
  // The preview pose at f (empty without a morph).
  const SkeletonPose& pose() const { return pose_; }
  // The skeletal vertices of the preview over the whole morph (the poses at `samples` frames from 0
  // to 1, world coordinates), what the source view frames while it previews; empty without a morph.
  std::vector<Eigen::Vector3d> preview_extent(int samples = 9) const;

 private:
  struct Grab {
    int side = 0, bone = 0, vertex = 0;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
  };
  const Bone* bone(int side, int index) const;
  int bone_of(int side, ComponentId id) const;
  void update_pose();

  std::shared_ptr<const SkeletonResult> result_;
  std::uint64_t requested_ = ~std::uint64_t{0};
  std::uint64_t generation_ = 0;
  std::optional<Grab> grab_;
  SkeletonPose pose_;
  double pose_f_ = -1;
  const SkeletonResult* pose_result_ = nullptr;
  std::array<std::array<float, 3>, 2> typed_{};  // the position field of the selected vertex
  std::array<int, 2> selected_vertex_{0, 0};     // per side, in the selected bone
  std::array<PointBuffer, 2> lines_, dots_, highlight_lines_, highlight_dots_;
  PointBuffer pose_lines_, pose_dots_, grab_dot_;
};

}  // namespace mm::gui
