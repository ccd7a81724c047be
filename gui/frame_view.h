// The frame view (thesis 6.1, Fig 6.3): the morph at time t, played or scrubbed on a timeline with
// the keyframes marked, by the project's interpolation method (linear, or skeleton-guided with single,
// double or smooth binding, with or without blending), the meta-skeleton's bones over or instead of the
// mesh, quality plots over t, and the export of the morph (OBJ sequence, glb, PNG frames).
//
// Everything heavy runs on the worker: the meta-mesh (compute_morph) of a snapshot of the document,
// once per change of what it depends on; the frame evaluator and the quality samples, once per
// change of the interpolation sections (bones, keyframes, settings); and each frame shown. The view
// shows the last finished frame meanwhile. Changes to the method go through
// SetInterpolationSettingsCommand, so they are undone and saved like every other change.
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/interp/settings.h"
#include "core/param/meta_mesh.h"
#include "core/skeleton/morph.h"
#include "core/project/document.h"
#include "gui/camera.h"
#include "gui/colours.h"
#include "gui/frame.h"

namespace mm::gui {

enum class FrameShow { kMesh, kSkeleton, kBoth };
enum class ExportFormat { kObj, kGlb, kPng };
// The panel's tabs: the method, display and export; keyframe editing (5.5); time warps (5.5).
enum class FramePanel { kMorph, kKeyframes, kTimeWarp };
const char* export_format_name(ExportFormat f);

struct Playback {
  double t = 0;          // time of the animation in [0, 1]
  bool playing = false;
  bool loop = true;       // at the end: start again (or turn round with ping-pong); else stop
  bool ping_pong = false;
  int direction = 1;      // +1 forwards, -1 backwards (ping-pong)
  float speed = 1;        // x the nominal rate
  int frames = 61;        // frame count: frame i is at t = i / (frames - 1)
  double fps = 30;        // nominal rate: frames per second at speed 1
};

// Quality of the current method sampled over t (issue 10, "Quality read-outs").
struct QualityCurves {
  // volume_kept: the volume over the blend of the end volumes; flipped: triangles facing away from
  // both ends; folds: folds neither end has (FrameQuality, core/interp/quality.h).
  std::vector<float> t, volume, volume_kept, area, mean_edge_deviation, max_edge_deviation, flipped, folds;
  std::vector<int> worst_component;  // per sample: FrameQuality::worst_component (a G_st node, or -1)
  bool empty() const { return t.empty(); }
};

// The plots of "Quality over t" (volume, area, edge-length deviation, normal flips, in this order):
// the overlay shows `label`: value `unit` (the sample times `scale`, written with `format`), the
// tooltip `explanation` and the range over t.
struct QualityPlot {
  const char* id;
  const char* label;
  const char* format;
  const char* unit;
  double scale;
  const char* explanation;
};
std::span<const QualityPlot> quality_plots();

class FrameView {
 public:
  FrameView();
  ~FrameView();
  FrameView(const FrameView&) = delete;
  FrameView& operator=(const FrameView&) = delete;

  // A new document is shown (or none): drops the meta-mesh, the frames and the GPU data.
  void document_replaced(const Document* doc);

  // Builds the view's UI inside `area` (logical pixels), handles its input and advances playback.
  // `colours` are the object view's component colours (meta-components take their source's).
  void draw(FrameContext& ctx, const Rect& area, const ComponentColours& colours);
  // Draws the viewport's 3D content into the renderer's frame (after draw, before the UI).
  void render(Renderer& renderer, float pixel_scale);

  // ---- State, for the App, tests and documentation ----
  Playback& playback() { return playback_; }
  const Playback& playback() const { return playback_; }
  void set_time(double t);
  void go_to_frame(int frame);
  int frame() const;  // the frame nearest to t
  void set_playing(bool on);
  // Playing: the App keeps stepping frames.
  bool animating() const { return playback_.playing; }
  FrameShow show() const { return show_; }
  void set_show(FrameShow s) { show_ = s; }

  // The meta-mesh of the current document is known (not being computed, no error).
  bool meta_ready() const;
  // The meta-mesh's computation was cancelled (the Cancel button under Warnings); nothing of it is
  // shown, and "Compute the morph" starts it again (issue 19).
  bool meta_cancelled() const { return meta_cancelled_; }
  const MetaMesh* meta() const;
  const std::vector<std::string>& node_names() const;
  // The message of the failed stage ("" if none): the meta-mesh, reading the interpolation sections,
  // or preparing the frames.
  const std::string& error() const;
  // The frame shown: the time it was evaluated at (nothing before the first) and the positions of the
  // meta-vertices then.
  std::optional<double> shown_time() const;
  const std::vector<Eigen::Vector3d>& shown_positions() const;
  // The interpolation settings the frames are evaluated with (those of the project when ready).
  std::optional<InterpolationSettings> evaluated_settings() const;
  const QualityCurves& quality() const;
  // What the panel's Warnings list shows (issues 17, 18, 21): the morph's (pairs refused and nulled,
  // a correspondence that is a guess), the method's, and frames that collapse, fold or face away
  // from both ends among the quality samples. Empty until the frames are sampled.
  std::vector<std::string> warnings() const;
  // Keyframe frames of the project (bone and vertex keyframes), for the timeline.
  const std::vector<double>& keyframe_marks() const { return marks_; }

  // Side by side: the project's method (left) and another one at the same t (right), chosen here and
  // not saved (view state).
  void set_compare(bool on);
  bool compare() const { return compare_; }
  void set_compare_settings(InterpolationMethod method, BindingKind binding, BlendMode blend);
  const InterpolationSettings& compare_settings() const { return compare_settings_; }
  // The comparison's frame shown and its settings (as shown_time / shown_positions / evaluated_settings).
  std::optional<double> compare_shown_time() const;
  const std::vector<Eigen::Vector3d>& compare_shown_positions() const;
  std::optional<InterpolationSettings> compare_evaluated_settings() const;

  ArcballCamera& camera() { return camera_; }
  const Rect& viewport_rect() const { return viewport_; }

  // ---- Keyframe editing (thesis 5.5) ----
  FramePanel panel() const { return panel_; }
  void open_panel(FramePanel p) { panel_ = p; panel_pending_ = true; }
  // The skeleton morph the shown frames are evaluated with (as the evaluator has it, rolls included);
  // null until the frames are prepared.
  const SkeletonMorph* morph() const;
  // The meta-bone being edited (index into the meta-skeleton's bones; -1: none), and the meta-vertex.
  int selected_bone() const { return bone_; }
  void select_bone(int bone);
  int selected_vertex() const { return vertex_; }
  // While a gizmo drag is under way: the meta-skeleton as its keyframe would pose it (per meta-bone,
  // the skeletal vertices), drawn over the view; empty otherwise.
  const std::vector<std::vector<Eigen::Vector3d>>& gizmo_preview() const { return gizmo_preview_; }
  // Whether a frame of the project's track (a preview among them) is still to come from the worker.
  bool frame_pending() const { return preview_morph_ != nullptr || tracks_[0].in_flight || tracks_[0].computing; }
  void select_vertex(int meta_vertex);
  // The frame of meta-bone `bone` at the current time (the whole-morph warp, then the bone's own).
  std::optional<double> bone_frame(int bone) const;
  // The first time at which the whole-morph warp reaches frame f (where the timeline marks it).
  double time_of_frame(double f) const;
  // A keyframe's place f in [0, 1] (the project stores fractions of the morph) as the frame number
  // the timeline and the guide speak of: f * (frames - 1) with the timeline's frame count, and back;
  // frame_text writes it without decimals when it is a whole frame ("30", "12.5").
  double frame_number(double f) const;
  double fraction_of_frame(double number) const;
  std::string frame_text(double f) const;
  // The time-warp tab's target: -1 the whole morph, else a meta-bone.
  int warp_target() const { return warp_target_; }
  void set_warp_target(int bone) { warp_target_ = bone; warp_dirty_ = false; }

  // Export (on the worker): `frames` frames of the current method into `folder` as an OBJ sequence
  // (frame_0000.obj ...), one morph.glb, or PNG frames (frame_0000.png ...). The files appear
  // together at the end; a failed or cancelled export leaves none.
  void start_export(FrameContext& ctx, ExportFormat format, const std::filesystem::path& folder);
  void cancel_export(FrameContext& ctx);
  void cancel_meta(FrameContext& ctx);
  // Cancels by superseding: a job on `channel` that does nothing makes that channel's running job
  // stop at its next check (or never start); `then` runs on the UI thread if the document is the same.
  void supersede(FrameContext& ctx, const char* channel, const char* label, std::function<void()> then);
  bool exporting() const { return exporting_; }
  const std::string& export_result() const { return export_result_; }
  ExportFormat& export_format() { return export_format_; }
  std::string& export_folder() { return export_folder_; }
  // Width and height of PNG frames, pixels (16 to 8192).
  std::array<int, 2>& export_size() { return export_size_; }

 private:
  struct MetaData;
  struct EvalData;
  struct FrameResult;
  struct Gpu;
  static constexpr int kTracks = 2;
  void sync(FrameContext& ctx);
  void request_meta(FrameContext& ctx, const std::string& key);
  void request_evaluator(FrameContext& ctx, int track);
  // `preview`: pose the mesh by that morph instead (FrameEvaluator::evaluate), for a gizmo drag.
  void request_frame(FrameContext& ctx, int track, std::shared_ptr<const SkeletonMorph> preview = nullptr);
  void render_track(Renderer& renderer, float pixel_scale, int track, const Rect& rect);
  Rect track_rect(int track) const;  // the viewport, or its half when comparing
  void advance(double dt);
  void set_method(FrameContext& ctx, const InterpolationSettings& settings);
  void draw_viewport(FrameContext& ctx);
  void draw_panel(FrameContext& ctx, const Rect& rect);
  void draw_timeline(FrameContext& ctx, const Rect& rect);
  void draw_morph_tab(FrameContext& ctx);
  void draw_keyframe_tab(FrameContext& ctx);
  void draw_keyframe_list(FrameContext& ctx);
  void draw_warp_tab(FrameContext& ctx);
  void draw_gizmo(FrameContext& ctx);
  bool gizmo_centre(glm::dvec3& world, glm::dvec2& screen, glm::dvec3& along) const;
  // The selected vertex's handle (its viewport position) while it can be keyed by dragging: it
  // coincides with an original vertex and its meta-bone is at an intermediate frame.
  bool vertex_handle(glm::dvec2& screen) const;
  // The bone keyframe the gizmo drag under way would set (none before the mouse moves); throws
  // mm::Error as SkeletonMorph's keyframe helpers do.
  std::optional<BoneKeyframe> gizmo_keyframe(const glm::dvec2& viewport) const;
  // A keyframe of `bone` at frame f: its parameters there, turned by the world rotation `turn` about
  // its first skeletal vertex and moved by the world offset `move` (needs morph()).
  BoneKeyframe bone_key(int bone, double f, const Eigen::Quaterniond& turn, const Eigen::Vector3d& move) const;
  // The meta-skeleton posed with that keyframe, drawn over the view while the drag lasts.
  void update_gizmo_preview(const glm::dvec2& viewport);
  void draw_gizmo_preview(FrameContext& ctx);
  void draw_vertex_handle(FrameContext& ctx);
  void pick(const glm::dvec2& local);
  // A keyframe of `bone` at its frame now: its parameters as they are, turned by the world rotation
  // `turn` about its first skeletal vertex and moved by the world offset `move`.
  void key_bone(FrameContext& ctx, int bone, const Eigen::Quaterniond& turn, const Eigen::Vector3d& move);
  void key_vertex(FrameContext& ctx, int meta_vertex, const Eigen::Vector3d& position);
  TimeWarp project_warp(int target) const;
  void commit_warp(FrameContext& ctx, const TimeWarp& warp);
  void frame_camera();

  const Document* doc_ = nullptr;
  std::uint64_t generation_ = 0;  // bumped by document_replaced: results for older documents are dropped
  std::uint64_t revision_ = ~std::uint64_t{0};
  std::string meta_key_;          // what the meta-mesh requested last depends on
  bool meta_computing_ = false;
  bool meta_cancelled_ = false;
  std::shared_ptr<MetaData> meta_;
  // What one viewport shows: its evaluator and its last finished frame.
  struct Track {
    std::shared_ptr<EvalData> eval;
    std::shared_ptr<const FrameResult> shown;
    std::optional<double> requested_t;
    bool computing = false;  // the evaluator is being prepared
    bool in_flight = false;  // one frame is evaluated at a time; then the latest t is requested
    std::string requested_for;  // the document revision (and comparison settings) of the last request
    std::string error;
  };
  std::array<Track, 2> tracks_;  // [0] the project's method, [1] the comparison
  std::string meta_error_, spec_error_;
  bool compare_ = false;
  InterpolationSettings compare_settings_;  // view state: method, binding and blend of the comparison
  std::uint64_t compare_version_ = 0;
  std::vector<double> marks_;
  InterpolationSettings project_settings_;
  bool settings_valid_ = false;

  Playback playback_;
  FrameShow show_ = FrameShow::kBoth;
  ComponentColours colours_;
  double last_time_ = -1;
  int goto_field_ = 0;
  bool goto_editing_ = false;

  ArcballCamera camera_;
  Rect viewport_;
  bool frame_pending_ = false;
  bool framed_with_samples_ = false;  // the camera was fitted to the sampled frames of this meta-mesh
  std::array<std::unique_ptr<Gpu>, 2> gpu_;
  // Viewport gesture.
  int button_ = -1;
  glm::dvec2 last_{0};

  // Keyframe editing.
  FramePanel panel_ = FramePanel::kMorph;
  bool panel_pending_ = false;
  KeyframeSpec keyframes_;  // of the project (read in sync)
  int bone_ = -1, vertex_ = -1;
  std::array<double, 3> move_{0, 0, 0}, axis_{0, 0, 1}, vertex_move_{0, 0, 0};
  double angle_ = 0;  // degrees
  std::vector<double> retime_;  // per row of the keyframe list: the frame typed
  int retime_row_ = -1;         // the row being typed into
  // The gizmo: 0 none, 1 the ring (turn about the view axis), 2 the centre (move in the view plane),
  // 3 the arrow (move along the bone); the drag's start and current mouse position in the viewport.
  int gizmo_ = 0;  // the dragged handle: 1 ring, 2 centre, 3 arrow (the bone gizmo), 4 the selected vertex
  glm::dvec2 gizmo_from_{0}, gizmo_to_{0};
  glm::dvec2 preview_to_{-1e30};                         // gizmo_to_ of gizmo_preview_
  std::vector<std::vector<Eigen::Vector3d>> gizmo_preview_;  // per meta-bone: skeletal vertices
  std::shared_ptr<const SkeletonMorph> preview_morph_;       // the next mesh preview to evaluate
  bool previewed_ = false;                                   // a preview frame was requested this drag
  // Time warp being edited (committed as one command when no widget of it is active).
  int warp_target_ = -1;
  TimeWarp warp_edit_;
  bool warp_dirty_ = false;
  int curve_drag_ = -1;

  ExportFormat export_format_ = ExportFormat::kObj;
  std::string export_folder_;
  std::array<int, 2> export_size_{960, 720};
  bool exporting_ = false;
  std::string export_result_;
};

}  // namespace mm::gui
