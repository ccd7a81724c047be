// The component view (thesis 6.1, Fig 6.2; issue 9): the user works at the local level on one
// component pair of G_st at a time. A list of every component pair with its status (user, implied
// and assumed feature pairs; patch layout compatible or refused, and why); the selected pair's two
// sides shown alone side by side (the rest of each mesh hidden), each framed by its camera, with
// its feature pairs (implied orange, assumed blue, user green, thesis 4.2.2-4.2.3), the unpaired
// boundaries that block its layout (4.2.2, 4.2.6), and its compatible patch layouts (4.2.4: patch
// i has the same colour on both sides, links drawn as lines, layout nodes as points).
//
// The local stage and the layouts of every pair are computed on the worker from a snapshot of the
// document (mm::local::compute_local, mm::build_compatible_layouts, as `metamorph-cli correspond`),
// once per document revision; the view shows the last finished result meanwhile. Every vertex the
// view holds (features, picks) is a vertex of the snapshot's parent meshes, which has the same
// vertices as the shown document's at the same revision. Edits go through the project's commands
// (AddFeaturePairCommand, RemoveFeaturePairCommand, AddLayoutLinkCommand), so they are undone and
// saved like every other change; a refused command leaves the project unchanged and its message in
// the status bar.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "core/project/document.h"
#include "gui/camera.h"
#include "gui/colours.h"
#include "gui/frame.h"

namespace mm::gui {

// What the pair list shows of one component pair.
struct ComponentPairStatus {
  std::string name;  // "body ↔ body"
  int user = 0, implied = 0, assumed = 0;
  bool compatible = false;  // a compatible patch layout exists
  std::string refused;      // why not (the layout stage's message), empty when compatible
  int patches = 0, links = 0, refinement_vertices = 0;
  int blocking = 0;    // unpaired boundaries that block the layout (4.2.2)
  double seconds = 0;  // time the pair's layout took
};

// What the clicks in the viewports build.
enum class PickMode { kFeature, kLink };

// One patch of a pair's compatible layouts mapped onto the common unit-disk domain by each side (thesis
// 4.2.5, Fig 4.19: the maps the meta-mesh stage overlays), for the 2D panel.
struct PatchMapView {
  std::string pair;  // the component pair
  int patch = -1;
  std::array<std::vector<glm::dvec2>, 2> points;                // per side: map vertices in the unit disk
  std::array<std::vector<std::array<int, 3>>, 2> triangles;     // per side
  std::array<std::vector<std::array<int, 2>>, 2> edges;         // per side, each edge once
  std::array<int, 2> flipped{0, 0};       // triangles whose orientation in the domain is reversed (expected 0)
  std::array<bool, 2> mean_value{true, true};  // false: the uniform (Tutte) fallback was used
  // The points where a source edge crosses a target edge (Fig 4.19), in double precision for display:
  // proper crossings only (segments sharing a point or collinear are not counted). `crossing_count` is
  // every crossing; `crossings` holds at most kMaxCrossingsShown of them (`crossings_capped` then).
  static constexpr size_t kMaxCrossingsShown = 20000;
  std::vector<glm::dvec2> crossings;
  size_t crossing_count = 0;
  bool crossings_capped = false;
  std::string error;                      // the map could not be computed
};

class ComponentView {
 public:
  ComponentView();
  ~ComponentView();
  ComponentView(const ComponentView&) = delete;
  ComponentView& operator=(const ComponentView&) = delete;

  // A new document is shown (or none): drops the stage, the selection, the picks and GPU data.
  void document_replaced(const Document* doc);

  // Builds the view's UI inside `area` (logical pixels) and handles its input. `colours` are the
  // object view's component colours (used when patches are not shown).
  void draw(FrameContext& ctx, const Rect& area, const ComponentColours& colours);
  // Draws the viewports' 3D content into the renderer's frame (after draw, before the UI).
  void render(Renderer& renderer, float pixel_scale);

  // ---- State, for the App, tests and documentation ----
  // The stage of the current document revision is known (not being computed, no error).
  bool ready() const;
  // The user cancelled the stage of the current revision (Cancel in the pair list): nothing of it,
  // nor an older stage, is shown until "Compute" or the next edit.
  bool cancelled() const { return cancelled_; }
  const std::string& error() const { return error_; }
  const std::vector<ComponentPairStatus>& pairs() const { return status_; }
  // Selects a pair (index into pairs()); frames the cameras on it.
  void select(int pair);
  int selected() const { return selected_; }
  // The feature pairs of the selected pair, as listed in its history panel.
  int feature_pair_count() const;
  // The assumed pairs of the selected pair, one line each ("rule: source vertex -> target vertex"),
  // in the order of its history panel.
  std::vector<std::string> assumed_pairs() const;

  PickMode mode() const { return mode_; }
  void set_mode(PickMode m);
  FeatureType& feature_type(int side) { return type_[side]; }
  // The vertices picked on each side (parent-mesh vertices), in click order.
  const std::vector<VertexHandle>& picks(int side) const { return picks_[side]; }
  // The same as clicking vertex `v` of `side` (a parent-mesh vertex of the shown document).
  void click_vertex(int side, VertexHandle v);
  void clear_picks();
  // Window position (logical pixels) of a parent-mesh vertex of `side`, or nothing if the vertex is
  // not in the selected pair or behind the camera.
  std::optional<glm::dvec2> vertex_position(int side, VertexHandle v) const;
  // A vertex of the selected pair's `side` visible near the viewport's centre (picking buffer), with
  // no feature on it; invalid if none.
  VertexHandle free_vertex_near_centre(int side);
  ArcballCamera& camera(int side) { return sides_[side].camera; }
  const Rect& viewport_rect(int side) const { return sides_[side].rect; }
  bool& show_patches() { return show_patches_; }
  // The "Back to the object view" button was clicked since the last call.
  bool take_back_request() { return std::exchange(back_, false); }
  // Opens the view on the pair containing component `component` (by name) of `side`, as a double
  // click in the object view does: selected (cameras framed) once the stage of the current revision
  // is known; a component in no pair is said in the status bar.
  void enter(int side, const std::string& component);
  // enter() is waiting for the stage.
  bool entering() const { return entering_.has_value(); }

  // ---- Layout adjustment: dragging a link vertex (4.2.4, last paragraph) ----
  // Parent-mesh vertices inside the inter-links of the selected pair's `side` layout (not the
  // nodes), that are visible in the viewport: a press on one and a drag re-routes its link.
  std::vector<VertexHandle> link_vertices(int side);
  // A parent-mesh vertex next to `v` on no side of the layout and off the boundary, visible in the
  // viewport (a place to drop a dragged link vertex); invalid if none.
  VertexHandle free_vertex_beside(int side, VertexHandle v);
  // A link vertex is being dragged on `side`.
  bool dragging_link(int side) const;

  // ---- Patch maps (4.2.5, Fig 4.19) ----
  // The patch of the selected pair whose maps the 2D panel shows.
  int map_patch() const { return map_patch_; }
  void set_map_patch(int patch);
  // The maps of that patch at the current revision; null while they are computed (on the worker)
  // or when the pair has no layout.
  const PatchMapView* patch_map() const;

 private:
  struct Stage;
  struct SideView;
  void sync(FrameContext& ctx);
  void request_stage(FrameContext& ctx);
  void stage_arrived();
  void upload_pair();
  void upload_preview();
  void frame_cameras();
  void draw_viewport(FrameContext& ctx, int side);
  void draw_pair_list(FrameContext& ctx, const Rect& rect);
  void draw_panel(FrameContext& ctx, const Rect& rect);
  void draw_history(FrameContext& ctx);
  void draw_potential(FrameContext& ctx);
  void draw_layout(FrameContext& ctx);
  void draw_picking(FrameContext& ctx);
  void pair_picks(FrameContext& ctx);
  void add_link(FrameContext& ctx);
  void reroute_link(FrameContext& ctx, int side, int layout_side, VertexHandle through);
  bool link_names(LayoutLinkSpec& link) const;
  void resolve_enter(FrameContext& ctx);
  void request_patch_map(FrameContext& ctx);
  void cancel_stage(FrameContext& ctx);
  void draw_patch_maps(FrameContext& ctx);
  // The layout side and the position in its path of the inter-link vertex nearest to a window
  // position within `radius` logical pixels and visible; {-1, -1} if none.
  std::pair<int, int> link_vertex_at(int side, const glm::dvec2& window_position, double radius);
  int face_at(int side, const glm::dvec2& window_position);  // region face under a window position, or -1
  void ensure_ids(int side);
  VertexHandle pick_vertex(int side, const glm::dvec2& window_position);
  std::string feature_text(int side, const std::vector<VertexHandle>& path, FeatureType type) const;

  const Document* doc_ = nullptr;
  std::uint64_t generation_ = 0;                 // bumped by document_replaced: results for older documents are dropped
  std::uint64_t requested_ = ~std::uint64_t{0};  // revision the stage was requested for
  bool computing_ = false;
  bool cancelled_ = false;
  std::string error_;
  std::shared_ptr<const Stage> stage_;
  std::vector<ComponentPairStatus> status_;
  int selected_ = -1;
  std::string selected_name_;  // keeps the selection across recomputations
  bool uploaded_ = false;      // the GPU holds the selected pair of the current stage
  int highlight_ = -1;         // feature pair under the mouse in the history list

  PickMode mode_ = PickMode::kFeature;
  std::array<FeatureType, 2> type_{FeatureType::kVertex, FeatureType::kVertex};
  std::array<std::vector<VertexHandle>, 2> picks_;
  std::string pick_error_;
  int last_side_ = -1;  // the side of the last pick (Backspace removes it)
  bool show_patches_ = true, show_features_ = true, link_cameras_ = false;
  bool back_ = false;
  bool scroll_to_selected_ = false;  // the pair list scrolls to the selected pair (selected from elsewhere)
  std::optional<std::pair<int, std::string>> entering_;
  // The patch maps: the chosen patch, the key of the map computed or being computed, the result.
  int map_patch_ = 0;
  std::string map_requested_;
  std::shared_ptr<const PatchMapView> patch_map_;
  std::string patch_map_key_;  // of patch_map_
  std::string map_key() const;

  ComponentColours colours_;
  std::array<std::unique_ptr<SideView>, 2> data_;
  struct SideState {
    ArcballCamera camera;
    Rect rect;
    VertexHandle hover;  // parent-mesh vertex under the mouse
  };
  std::array<SideState, 2> sides_;
  FrameContext ctx_;  // of the last frame drawn
  Renderer* renderer_ = nullptr;
  float pixel_scale_ = 1;
};

}  // namespace mm::gui
