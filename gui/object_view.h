// The object view (thesis 6.1, Fig 6.1): the two meshes side by side (source | target), the
// decomposition tools of the Appendix, component pairing with candidates (4.1.5), the constraint
// history with flexible undo (4.1.4.1), the complete correspondence G_st (4.1.6), and the skeletons
// with the skeleton-morph preview (5.2-5.3, gui/skeleton_editor.h).
//
// It reads the Document and its own view state, and puts every change to the project into the
// frame's action queue as a command; nothing here changes the document directly.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <glm/glm.hpp>

#include "core/project/document.h"
#include "gui/camera.h"
#include "gui/colours.h"
#include "gui/correspondence.h"
#include "gui/frame.h"
#include "gui/placement_panel.h"
#include "gui/skeleton_editor.h"

namespace mm::gui {

enum class Tool { kSelect, kCut, kAssign, kPass };
const char* tool_name(Tool tool);

struct DisplayOptions {
  bool smooth = true;  // false: flat shading
  bool wireframe = false;
  bool boundaries = true;  // component boundaries as thick lines
  bool names = false;      // component names at their centroids
  bool link_cameras = false;
  bool blink = true;  // candidates blink (4.1.5)
};

// A hit of the picking buffer: the face under a pixel, its component and nearest corner.
struct Pick {
  int face = -1;
  ComponentId component = -1;
  VertexHandle vertex;  // the face's corner nearest to the pixel
  glm::dvec3 point{0};  // where the view ray meets the face (world)
  explicit operator bool() const { return face >= 0; }
};

// The cut-by-plane tool (Algorithm A.1): the line the user drew, the plane and seed it maps to, and
// the preview of the two parts, computed on the worker.
struct CutState {
  int side = -1;
  ComponentId component = -1;
  glm::dvec2 a{0}, b{0};  // the line, viewport-local logical pixels
  ArcballCamera camera;   // as it was when the line was drawn
  glm::dvec2 viewport{0};
  Eigen::Vector3d point = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::UnitZ(), seed = Eigen::Vector3d::Zero();
  std::string above, below;
  std::string warning;  // about the cut drawn (its crossing runs on past the line), shown with the preview
  // Preview: per face of the mesh, 0 not in the component, 1 above (with the crossed triangles), 2 below.
  std::vector<char> parts;
  int above_faces = 0, below_faces = 0;
  bool computing = false;
  std::string error;
  std::uint64_t request = 0;
  bool active() const { return side >= 0; }
};

// The seed of a cut by a line drawn from `a` to `b` (viewport-local logical pixels) in a view with
// `camera` over `viewport`: the plane through the line (perpendicular to the screen) crosses
// component `c` in one or more strips of triangles (Decomposition::plane_crossings). The strip cut is
// the one nearest the drawn line: the least far (mean over its triangles, pixels) beyond the ends of
// the segment a-b, for the plane also crosses what lies along the line past its ends; strips within
// 2 pixels of that go by the one reaching nearest the middle of the line. The seed is the centroid of
// that strip's triangle nearest the middle of the line; `hit` (world) if the plane misses `c`.
struct CutSeed {
  Eigen::Vector3d seed = Eigen::Vector3d::Zero();
  double beyond_mean = 0, beyond_max = 0;  // how far the chosen strip reaches past the line's ends, pixels
};
CutSeed cut_seed(const Decomposition& dec, ComponentId c, const Plane& plane, const ArcballCamera& camera,
                 const glm::dvec2& viewport, const glm::dvec2& a, const glm::dvec2& b, const Eigen::Vector3d& hit);

// The vertex-picking tools: assign a component by a loop (Algorithm A.2) and pass triangles.
struct PathState {
  int side = -1;
  ComponentId component = -1;
  std::vector<VertexHandle> picks;
  std::string inside, outside;  // assign: names of the new components
  // The live preview: the path through the picks (and on to the hovered vertex, and back to the
  // first pick for a loop), as vertex sequences.
  std::vector<std::vector<VertexHandle>> legs;
  std::string error;
  bool active() const { return side >= 0 && !picks.empty(); }
};

struct SideState {
  ArcballCamera camera;
  std::vector<ComponentId> selection;  // in click order
  Rect rect;                           // the viewport, logical window pixels
  Pick hover;
  std::vector<ComponentId> candidates;  // of the other side's selection (4.1.5)
};

// The pairing that waits for the user's answer to a failed connectivity check.
struct PendingPairing {
  Constraint constraint;
  std::string warning;
};

class ObjectView {
 public:
  ObjectView();
  ~ObjectView();
  ObjectView(const ObjectView&) = delete;
  ObjectView& operator=(const ObjectView&) = delete;

  // A new document is shown (or none): resets cameras, selection, tools, GPU data.
  void document_replaced(const Document* doc);
  // The document's revision changed (commands executed, undone, redone).
  void document_changed(const Document& doc);

  // Builds the view's UI inside `area` (logical pixels) and handles its input.
  void draw(FrameContext& ctx, const Rect& area);
  // Draws the viewports' 3D content into the renderer's frame (after draw, before the UI).
  void render(Renderer& renderer, float pixel_scale);

  // ---- State, for the App, tests and documentation ----
  SideState& side(int s) { return sides_[s]; }
  const SideState& side(int s) const { return sides_[s]; }
  Tool tool() const { return tool_; }
  void set_tool(Tool t);
  DisplayOptions& display() { return display_; }
  const CutState& cut() const { return cut_; }
  CutState& cut() { return cut_; }
  const PathState& path() const { return path_; }
  PathState& path() { return path_; }
  const std::optional<PendingPairing>& pending_pairing() const { return pending_pairing_; }
  const std::shared_ptr<const Correspondence>& correspondence() const { return correspondence_; }
  // The warnings of the pairs the local stage refuses for the document's latest finished check
  // (empty while none is refused or the check is under way).
  std::vector<std::string> refusal_warnings() const;
  // The latest check is of the document's current revision (it runs half a second after an edit).
  bool refusals_current() const;
  // The bones over both meshes, their editing and the skeleton-morph preview (thesis 5.2-5.3).
  SkeletonEditor& skeletons() { return skeletons_; }
  const SkeletonEditor& skeletons() const { return skeletons_; }
  // The target's placement: automatic alignment and the fields (issue 18, gui/placement_panel.h).
  PlacementPanel& placement() { return placement_; }
  const PlacementPanel& placement() const { return placement_; }
  // The colours the view draws components with (before highlighting).
  const ComponentColours& colours() const { return colours_; }
  // Viewport-local logical position of a world point of `side`, or nothing behind the camera.
  std::optional<glm::dvec2> project(int side, const Eigen::Vector3d& world) const;
  // A window position where component `id` of `side` is visible, near its projected centroid
  // (found in the picking buffer), or nothing if it is hidden.
  std::optional<glm::dvec2> visible_point(int side, ComponentId id);
  // What the picking buffer shows at a window position.
  Pick pick_at(int side, const glm::dvec2& window_position);
  // Frame all: fits each mesh in its viewport.
  void frame_all();
  // The same as clicking a vertex with the assign/pass tool (requests go to the queue of the last
  // frame drawn).
  void click_vertex(int side, VertexHandle v) { click_vertex(ctx_, side, v); }
  // Enter: pair, apply the cut, or apply the picked path, depending on the tool.
  void confirm() { confirm(ctx_); }
  // Escape: cancels the tool's work in progress, else clears the selection.
  void cancel();
  // A component double-clicked with the select tool since the last call (its side and id): the App
  // opens the component view on the pair containing it.
  std::optional<std::pair<int, ComponentId>> take_open_request() { return std::exchange(open_request_, std::nullopt); }

 private:
  struct SideData;
  void click_vertex(FrameContext& ctx, int side, VertexHandle v);
  void confirm(FrameContext& ctx);
  void sync_geometry(const Document& doc, int side);
  void refresh_derived(const Document& doc);
  void request_correspondence(FrameContext& ctx);
  void update_candidates();
  void draw_viewport(FrameContext& ctx, int side);
  void viewport_click(FrameContext& ctx, int side, const glm::dvec2& local, bool shift);
  void finish_cut_line(FrameContext& ctx, int side);
  void request_cut_preview(FrameContext& ctx);
  void update_path_preview(const Document& doc);
  void draw_tools_panel(FrameContext& ctx, const Rect& rect);
  void draw_correspondence_panel(FrameContext& ctx, const Rect& rect);
  void request_refusals(FrameContext& ctx);
  void draw_selection_tools(FrameContext& ctx);
  void draw_component_tools(FrameContext& ctx, int side, ComponentId id);
  void draw_pairing_warning(FrameContext& ctx);
  void draw_overlays(FrameContext& ctx, int side);
  void pair(FrameContext& ctx, bool force);
  void apply_path(FrameContext& ctx);
  void apply_cut(FrameContext& ctx);
  void camera_changed(int side);
  void frame_side(int side);
  void ensure_ids(int side);
  std::vector<glm::vec4> styles(int side, double time) const;
  glm::dvec2 viewport_size(int side) const;

  FrameContext ctx_;  // of the last frame drawn
  const Document* doc_ = nullptr;
  std::uint64_t revision_ = ~std::uint64_t{0};
  std::array<SideState, 2> sides_;
  std::array<std::unique_ptr<SideData>, 2> data_;
  Tool tool_ = Tool::kSelect;
  DisplayOptions display_;
  CutState cut_;
  PathState path_;
  std::optional<PendingPairing> pending_pairing_;
  bool open_pairing_popup_ = false;
  std::optional<std::pair<int, ComponentId>> open_request_;
  std::shared_ptr<const Correspondence> correspondence_;
  std::uint64_t correspondence_requested_ = ~std::uint64_t{0};
  // The component pairs that the morph will treat as null components (null_refused_pairs), computed
  // on the worker after each revision: shown on their rows and in the status bar (issue 21).
  struct Refusals;
  std::shared_ptr<const Refusals> refusals_;
  std::uint64_t refusals_requested_ = ~std::uint64_t{0};
  std::uint64_t refusals_seen_ = ~std::uint64_t{0};  // the revision whose age is timed, and since when
  double refusals_seen_at_ = 0;
  std::uint64_t generation_ = 0;    // bumped by document_replaced: results of older documents are dropped
  std::uint64_t cut_requests_ = 0;  // cut previews ever requested
  SkeletonEditor skeletons_;
  PlacementPanel placement_;
  bool framed_preview_ = false;     // the source view was framed on the skeleton-morph preview
  float panel_content_height_ = 0;  // the Correspondence panel's tallest content for this document
  ComponentColours colours_;
  std::array<std::map<ComponentId, int>, 2> palette_;  // palette entry per component (view state)
  // Colour being dragged in the colour editor (view state until the gesture ends: STYLE.md §7).
  struct ColourPreview {
    int side = -1;
    ComponentId id = -1;
    glm::vec3 colour{0};
  } colour_preview_;
  std::array<std::string, 2> rename_field_, merge_field_;
  std::array<ComponentId, 2> rename_for_{-1, -1};
  double time_ = 0;
  float pixel_scale_ = 1;
  Renderer* renderer_ = nullptr;
};

}  // namespace mm::gui
