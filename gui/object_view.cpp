#include "gui/object_view.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "core/base/error.h"
#include "core/mesh/mesh.h"
#include "core/mesh/paths.h"
#include "core/project/commands.h"
#include "core/project/morph.h"
#include "core/project/pipeline.h"
#include "gui/canvas.h"
#include "gui/renderer.h"
#include "gui/text.h"
#include "gui/widgets.h"
#include "gui/worker.h"

namespace mm::gui {

namespace fs = std::filesystem;
using namespace widgets;

namespace {
// A pair that the morph treats as null components (issue 21): the component view's "refused" colour.
const ImVec4 kRefusedColour(1.0f, 0.5f, 0.42f, 1.0f);
constexpr double kRefusalDelay = 0.5;  // seconds
}  // namespace

const char* tool_name(Tool tool) {
  switch (tool) {
    case Tool::kSelect:
      return "Select & pair";
    case Tool::kCut:
      return "Cut by plane";
    case Tool::kAssign:
      return "Assign component";
    case Tool::kPass:
      return "Pass triangles";
  }
  return "?";
}

namespace {

Side side_enum(int s) {
  return s == kSourceSide ? Side::kSource : Side::kTarget;
}
const char* side_label(int s) {
  return s == kSourceSide ? "source" : "target";
}

glm::dvec3 to_glm(const OpenMesh::Vec3d& p) {
  return {p[0], p[1], p[2]};
}
glm::dvec3 to_glm(const Eigen::Vector3d& p) {
  return {p.x(), p.y(), p.z()};
}
Eigen::Vector3d to_eigen(const glm::dvec3& p) {
  return {p.x, p.y, p.z};
}
ImVec4 im_colour(const glm::vec3& c, float a = 1) {
  return ImVec4(c.r, c.g, c.b, a);
}

const glm::vec3 kAboveColour{0.96f, 0.55f, 0.18f};  // cut preview: the part with the crossed triangles
const glm::vec3 kBelowColour{0.28f, 0.55f, 0.95f};
const glm::vec4 kBoundaryColour{0.06f, 0.06f, 0.07f, 1.0f};
const glm::vec4 kHoleColour{0.9f, 0.15f, 0.1f, 1.0f};
const glm::vec4 kPathColour{1.0f, 0.85f, 0.1f, 1.0f};
const glm::vec4 kLivePathColour{1.0f, 0.95f, 0.6f, 0.85f};

std::string join_names(const Decomposition& d, const std::vector<ComponentId>& ids) {
  std::string s;
  for (ComponentId id : ids) {
    const Component* c = d.find(id);
    if (!c) continue;
    s += (s.empty() ? "" : ", ") + c->name;
  }
  return s.empty() ? "-" : s;
}

std::string group_text(const std::vector<std::string>& names) {
  std::string s = "{";
  for (size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
  return s + "}";
}

bool key_pressed(int key) {
  return ImGui::IsKeyPressed(key, false);
}

}  // namespace

// GPU data and caches of one viewport; derived from the document, rebuilt when it changes.
struct ObjectView::SideData {
  MeshGpu gpu;
  PointBuffer boundaries, holes, path, live_path, pick_dots, hover_dot;
  std::shared_ptr<const TriMesh> mesh;      // the mesh whose geometry is uploaded
  std::filesystem::path mesh_path;          // the file it came from
  glm::dvec3 lo{-1}, hi{1};                 // bounding box
  double radius = 1;                        // half its diagonal
  std::vector<ComponentId> slot_component;  // slot -> component id, in the decomposition's order
  std::map<ComponentId, int> slot_of;
  std::map<ComponentId, Eigen::Vector3d> centroids;  // area-weighted, for the name labels
  std::vector<int> face_slots;
  std::uint64_t face_slots_revision = ~std::uint64_t{0}, face_slots_preview = ~std::uint64_t{0};
  // The target's side: the source's edges drawn over it (PlacementPanel::show_source) and the mesh
  // they were taken from.
  PointBuffer ghost;
  std::shared_ptr<const TriMesh> ghost_of;
  // Picking buffer cache.
  FaceIdImage ids;
  bool frame_pending = false;
  // The current mouse gesture in this viewport.
  int button = -1;
  glm::dvec2 press{0}, last{0};
  bool dragging = false, drawing_cut = false, press_shift = false;
  double hover_since = 0;
  glm::dvec2 hover_position{-1};
  // Path preview cache key.
  std::vector<VertexHandle> path_picks;
  VertexHandle path_hover;
  int path_side = -1;
  Tool path_tool = Tool::kSelect;
};

ObjectView::ObjectView() {
  for (auto& d : data_) d = std::make_unique<SideData>();
}

ObjectView::~ObjectView() = default;

void ObjectView::set_tool(Tool t) {
  if (t == tool_) return;
  tool_ = t;
  cut_ = CutState{};
  path_ = PathState{};
}

void ObjectView::document_replaced(const Document* doc) {
  panel_content_height_ = 0;  // another document: its own panel
  doc_ = doc;
  ++generation_;
  revision_ = ~std::uint64_t{0};
  for (int s = 0; s < 2; ++s) {
    sides_[s].selection.clear();
    sides_[s].candidates.clear();
    sides_[s].hover = Pick();
    sides_[s].camera = ArcballCamera{};
    *data_[s] = SideData();
  }
  cut_ = CutState{};
  path_ = PathState{};
  pending_pairing_.reset();
  correspondence_.reset();
  correspondence_requested_ = ~std::uint64_t{0};
  refusals_.reset();
  refusals_requested_ = refusals_seen_ = ~std::uint64_t{0};
  skeletons_.reset();
  placement_.document_replaced();
  colour_preview_ = ColourPreview{};
  rename_for_ = {-1, -1};
  palette_ = {};
  if (doc) document_changed(*doc);
}

void ObjectView::document_changed(const Document& doc) {
  doc_ = &doc;
  if (revision_ == doc.revision()) return;
  revision_ = doc.revision();
  refresh_derived(doc);
}

void ObjectView::sync_geometry(const Document& doc, int s) {
  SideData& d = *data_[s];
  const Decomposition& dec = doc.model(side_enum(s)).decomposition;
  if (d.mesh != dec.mesh_ptr()) {
    // A new placement of the same mesh (issue 18) keeps the view's orientation; it is framed again.
    const MeshModel& model = doc.model(side_enum(s));
    const bool placed_again = d.mesh && d.mesh_path == model.absolute_path && d.mesh->n_vertices() == dec.mesh().n_vertices() &&
                              d.mesh->n_faces() == dec.mesh().n_faces();
    d.mesh_path = model.absolute_path;
    d.mesh = dec.mesh_ptr();
    d.gpu.upload_geometry(*d.mesh);
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (auto v : d.mesh->vertices()) {
      lo = glm::min(lo, to_glm(d.mesh->point(v)));
      hi = glm::max(hi, to_glm(d.mesh->point(v)));
    }
    d.lo = lo;
    d.hi = hi;
    d.radius = std::max(glm::length(hi - lo) * 0.5, 1e-9);
    if (!placed_again) sides_[s].camera.reset_orientation();
    d.frame_pending = true;  // framed when the viewport's size is known
    d.ids.invalidate();
  }
  d.slot_component.clear();
  d.slot_of.clear();
  for (const auto& c : dec.components()) {
    d.slot_of[c.id] = static_cast<int>(d.slot_component.size());
    d.slot_component.push_back(c.id);
  }
  // Centroids in one pass over the faces.
  d.centroids.clear();
  std::map<ComponentId, double> area;
  for (auto f : d.mesh->faces()) {
    const ComponentId c = dec.component_of(f);
    const double a = face_area(*d.mesh, f);
    auto& sum = d.centroids.try_emplace(c, Eigen::Vector3d::Zero()).first->second;
    sum += face_centroid(*d.mesh, f) * a;
    area[c] += a;
  }
  for (auto& [c, sum] : d.centroids)
    if (area[c] > 0) sum /= area[c];
  // Boundaries: every connection's edges, and the mesh's own holes in red.
  const TriMesh& mesh = *d.mesh;
  std::vector<glm::vec3> lines, holes;
  for (const auto& c : dec.connections())
    for (auto h : c.halfedges) {
      lines.emplace_back(to_glm(mesh.point(mesh.from_vertex_handle(h))));
      lines.emplace_back(to_glm(mesh.point(mesh.to_vertex_handle(h))));
    }
  for (auto h : mesh.halfedges())
    if (mesh.is_boundary(h)) {
      holes.emplace_back(to_glm(mesh.point(mesh.from_vertex_handle(h))));
      holes.emplace_back(to_glm(mesh.point(mesh.to_vertex_handle(h))));
    }
  d.boundaries.upload(lines);
  d.holes.upload(holes);
  d.face_slots_revision = ~std::uint64_t{0};
}

void ObjectView::refresh_derived(const Document& doc) {
  for (int s = 0; s < 2; ++s) {
    sync_geometry(doc, s);
    const Decomposition& dec = doc.model(side_enum(s)).decomposition;
    std::erase_if(sides_[s].selection, [&](ComponentId id) { return !dec.find(id); });
    if (sides_[s].hover.component >= 0 && !dec.find(sides_[s].hover.component)) sides_[s].hover = Pick();
  }
  // Tool work on a component that no longer exists is dropped; a cut preview is recomputed.
  if (cut_.active()) {
    const Decomposition& dec = doc.model(side_enum(cut_.side)).decomposition;
    if (!dec.find(cut_.component)) cut_ = CutState{};
  }
  if (path_.side >= 0) {
    const Decomposition& dec = doc.model(side_enum(path_.side)).decomposition;
    if (!dec.find(path_.component)) path_ = PathState{};
  }
  data_[0]->path_side = -2;  // force the path preview to be rebuilt
  update_candidates();
}

void ObjectView::update_candidates() {
  for (auto& s : sides_) s.candidates.clear();
  if (!correspondence_ || !doc_ || correspondence_->revision() != doc_->revision()) return;
  for (int s = 0; s < 2; ++s)
    if (!sides_[s].selection.empty()) sides_[1 - s].candidates = correspondence_->candidates(s, sides_[s].selection);
}

void ObjectView::request_correspondence(FrameContext& ctx) {
  if (!ctx.doc || correspondence_requested_ == ctx.doc->revision()) return;
  correspondence_requested_ = ctx.doc->revision();
  auto input = std::make_shared<CorrespondenceInput>(correspondence_input(*ctx.doc));
  ctx.worker->submit(
      "correspondence", "Deducing the complete correspondence",
      [this, input, generation = generation_](Worker::Progress&) -> Worker::Finish {
        auto result = Correspondence::compute(*input);
        return [this, result, generation] {
          if (generation != generation_) return;  // computed for a document no longer shown
          correspondence_ = result;
          update_candidates();
        };
      },
      [error = ctx.error](const std::string& message) { error(cat("Complete correspondence failed: ", message)); });
}

struct ObjectView::Refusals {
  std::uint64_t revision = 0;
  std::vector<RefusedPair> pairs;
};

std::vector<std::string> ObjectView::refusal_warnings() const {
  std::vector<std::string> out;
  if (refusals_current())
    for (const auto& r : refusals_->pairs) out.push_back(r.warning);
  return out;
}

bool ObjectView::refusals_current() const {
  return refusals_ && doc_ && refusals_->revision == doc_->revision();
}

void ObjectView::request_refusals(FrameContext& ctx) {
  if (!ctx.doc || refusals_requested_ == ctx.doc->revision()) return;
  // After a burst of edits settles (half a second without a new revision): the check reads both
  // meshes again and runs the local stage, which should not hold up the worker between quick edits.
  if (refusals_seen_ != ctx.doc->revision()) {
    refusals_seen_ = ctx.doc->revision();
    refusals_seen_at_ = ctx.time;
  }
  if (ctx.time - refusals_seen_at_ < kRefusalDelay && refusals_) return;
  refusals_requested_ = ctx.doc->revision();
  const Project project = ctx.doc->project();
  const fs::path base = ctx.doc->base_dir();
  const std::string name = ctx.doc->name();
  const std::uint64_t revision = ctx.doc->revision();
  ctx.worker->submit(
      "refusals", "Checking the component pairs' boundaries",
      [this, project, base, name, revision, generation = generation_,
       error = ctx.error](Worker::Progress&) -> Worker::Finish {
        auto result = std::make_shared<Refusals>();
        result->revision = revision;
        try {
          // What compute_morph does before any layout: the pairs it would morph as null components.
          const Document doc = Document::from_project(project, base, name);
          GlobalStage global = compute_global(doc);
          local::LocalStage local;
          result->pairs = null_refused_pairs(doc, global, local);
        } catch (const Error&) {
          // A stage that fails is reported by the panel (constraint problems) and by the views that
          // need it; there is nothing to mark on the rows then.
        }
        return [this, result, generation, error] {
          if (generation != generation_) return;  // computed for a document no longer shown
          auto names = [](const Refusals* r) {
            std::vector<std::string> out;
            if (r)
              for (const auto& p : r->pairs) out.push_back(p.name);
            return out;
          };
          const bool news = names(result.get()) != names(refusals_.get());
          refusals_ = result;
          // Said once when a refusal appears (or changes), not on every edit that keeps it.
          if (news && !result->pairs.empty())
            error(cat("Correspondence: ", result->pairs.front().warning,
                      result->pairs.size() > 1 ? cat(" (and ", result->pairs.size() - 1, " more, listed in the panel)")
                                               : std::string()));
        };
      },
      [error = ctx.error](const std::string& message) { error(cat("Checking the pairs failed: ", message)); });
}

glm::dvec2 ObjectView::viewport_size(int s) const {
  const glm::vec2 size = sides_[s].rect.size();
  return glm::dvec2(std::max(size.x, 1.0f), std::max(size.y, 1.0f));
}

std::optional<glm::dvec2> ObjectView::project(int s, const Eigen::Vector3d& world) const {
  return sides_[s].camera.project(to_glm(world), viewport_size(s));
}

void ObjectView::camera_changed(int s) {
  if (display_.link_cameras) sides_[1 - s].camera.follow(sides_[s].camera);
}

void ObjectView::frame_side(int s) {
  const SideData& d = *data_[s];
  if (!d.mesh) return;
  std::vector<glm::dvec3> points;
  if (skeletons_.hides_mesh(s)) {
    // The skeleton-morph preview: the meta-skeleton over the whole morph (it travels from the source
    // to the target's place and size), so that it stays in view while it plays.
    for (const auto& p : skeletons_.preview_extent()) points.push_back(to_glm(p));
  }
  if (points.empty()) {
    points.reserve(d.mesh->n_vertices());
    for (auto v : d.mesh->vertices()) points.push_back(to_glm(d.mesh->point(v)));
  }
  const glm::dvec2 vp = viewport_size(s);
  sides_[s].camera.frame(points, vp.x / vp.y);
}

void ObjectView::frame_all() {
  for (int s = 0; s < 2; ++s) frame_side(s);
}

void ObjectView::ensure_ids(int s) {
  SideData& d = *data_[s];
  if (!renderer_ || !d.mesh) return;
  const glm::dvec2 size = viewport_size(s) * static_cast<double>(pixel_scale_);
  const Size px{std::max(1, static_cast<int>(std::lround(size.x))), std::max(1, static_cast<int>(std::lround(size.y)))};
  d.ids.update(*renderer_, px, sides_[s].camera, d.gpu);
}

Pick ObjectView::pick_at(int s, const glm::dvec2& window_position) {
  Pick pick;
  if (!doc_ || !data_[s]->mesh) return pick;
  const glm::dvec2 local = window_position - glm::dvec2(sides_[s].rect.min);
  if (local.x < 0 || local.y < 0 || local.x >= viewport_size(s).x || local.y >= viewport_size(s).y) return pick;
  ensure_ids(s);
  const SideData& d = *data_[s];
  const std::uint32_t id = d.ids.at(static_cast<int>(local.x * pixel_scale_), static_cast<int>(local.y * pixel_scale_));
  if (id == 0 || id > d.mesh->n_faces()) return pick;
  const Decomposition& dec = doc_->model(side_enum(s)).decomposition;
  const TriMesh& mesh = *d.mesh;
  pick.face = static_cast<int>(id - 1);
  const FaceHandle f = mesh.face_handle(pick.face);
  pick.component = dec.component_of(f);
  double best = std::numeric_limits<double>::infinity();
  std::vector<glm::dvec3> corners;
  for (auto v : mesh.fv_range(f)) {
    corners.push_back(to_glm(mesh.point(v)));
    if (auto p = sides_[s].camera.project(corners.back(), viewport_size(s))) {
      const double dist = glm::length(*p - local);
      if (dist < best) {
        best = dist;
        pick.vertex = v;
      }
    }
  }
  const Ray ray = sides_[s].camera.ray(local, viewport_size(s));
  if (corners.size() == 3) {
    // Where the ray meets the face; at a silhouette pixel, where it meets the face's plane (still on
    // the ray, which the cut tool relies on).
    if (auto t = intersect_triangle(ray, corners[0], corners[1], corners[2])) {
      pick.point = ray.origin + ray.direction * *t;
    } else {
      const glm::dvec3 n = glm::cross(corners[1] - corners[0], corners[2] - corners[0]);
      const double along = glm::dot(ray.direction, n);
      pick.point = std::abs(along) > 1e-12 ? ray.origin + ray.direction * (glm::dot(corners[0] - ray.origin, n) / along)
                                           : (corners[0] + corners[1] + corners[2]) / 3.0;
    }
  }
  return pick;
}

std::optional<glm::dvec2> ObjectView::visible_point(int s, ComponentId id) {
  if (!doc_) return std::nullopt;
  const Decomposition& dec = doc_->model(side_enum(s)).decomposition;
  if (!dec.find(id)) return std::nullopt;
  ensure_ids(s);
  const SideData& d = *data_[s];
  if (!d.ids.valid()) return std::nullopt;
  auto centre = project(s, dec.stats(id).centroid);
  const glm::dvec2 target = centre ? *centre * static_cast<double>(pixel_scale_) : glm::dvec2(0);
  const int w = d.ids.size().width, h = d.ids.size().height;
  auto component_at = [&](int x, int y) -> ComponentId {
    const std::uint32_t f = d.ids.at(x, y);
    return f == 0 ? -1 : dec.component_of(d.mesh->face_handle(static_cast<int>(f - 1)));
  };
  // The pixel of the component nearest its projected centroid whose neighbourhood is all of it
  // (so that a click there cannot land on a neighbour); failing that, any pixel of it.
  const int margin = std::max(2, static_cast<int>(3 * pixel_scale_));
  std::optional<glm::dvec2> best, any;
  double best_distance = std::numeric_limits<double>::infinity();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (component_at(x, y) != id) continue;
      if (!any) any = glm::dvec2(x, y);
      const double dist = glm::length(glm::dvec2(x, y) - target);
      if (dist >= best_distance) continue;
      bool inside = true;
      for (int dy = -margin; dy <= margin && inside; dy += margin)
        for (int dx = -margin; dx <= margin && inside; dx += margin) inside = component_at(x + dx, y + dy) == id;
      if (!inside) continue;
      best_distance = dist;
      best = glm::dvec2(x, y);
    }
  if (!best) best = any;
  if (!best) return std::nullopt;
  return glm::dvec2(sides_[s].rect.min) + (*best + 0.5) / static_cast<double>(pixel_scale_);
}

std::vector<glm::vec4> ObjectView::styles(int s, double time) const {
  const SideData& d = *data_[s];
  const SideState& st = sides_[s];
  std::vector<glm::vec4> out;
  out.reserve(d.slot_component.size() + 2);
  const std::set<ComponentId> selected(st.selection.begin(), st.selection.end());
  const std::set<ComponentId> candidates(st.candidates.begin(), st.candidates.end());
  const bool preview = cut_.active() && cut_.side == s && !cut_.parts.empty();
  const double phase = std::fmod(time * 1.25, 1.0);
  for (ComponentId id : d.slot_component) {
    glm::vec3 c(0.6f);
    if (auto it = colours_.colour[s].find(id); it != colours_.colour[s].end()) c = it->second;
    if (colour_preview_.side == s && colour_preview_.id == id) c = colour_preview_.colour;
    int flags = colours_.null[s].count(id) ? MeshGpu::kNull : 0;
    const bool editing = path_.side == s && path_.component == id && (tool_ == Tool::kAssign || tool_ == Tool::kPass);
    if (selected.count(id) && !editing)
      c = selected_colour(c);
    else if (candidates.count(id) && display_.blink)
      c = blink_colour(c, phase);
    else if (tool_ == Tool::kSelect && st.hover.component == id)
      c = glm::min(c * 1.12f + glm::vec3(0.03f), glm::vec3(1.0f));
    if (preview) flags |= MeshGpu::kDimmed;
    out.emplace_back(c, static_cast<float>(flags));
  }
  out.emplace_back(kAboveColour, 0.0f);  // cut preview slots
  out.emplace_back(kBelowColour, 0.0f);
  return out;
}

void ObjectView::viewport_click(FrameContext& ctx, int s, const glm::dvec2& window_position, bool shift) {
  const Pick pick = pick_at(s, window_position);
  auto& selection = sides_[s].selection;
  switch (tool_) {
    case Tool::kSelect:
    case Tool::kCut:
      if (!pick) {
        if (!shift) selection.clear();
      } else if (shift && tool_ == Tool::kSelect) {
        auto it = std::find(selection.begin(), selection.end(), pick.component);
        if (it == selection.end())
          selection.push_back(pick.component);
        else
          selection.erase(it);
      } else {
        selection = {pick.component};
      }
      if (tool_ == Tool::kCut && cut_.active() && cut_.side == s) cut_ = CutState{};
      update_candidates();
      break;
    case Tool::kAssign:
    case Tool::kPass:
      if (pick && pick.vertex.is_valid()) click_vertex(ctx, s, pick.vertex);
      break;
  }
}

void ObjectView::click_vertex(FrameContext& ctx, int s, VertexHandle v) {
  if (!ctx.doc || !ctx.actions) return;
  const Decomposition& dec = ctx.doc->model(side_enum(s)).decomposition;
  if (path_.side != s || path_.picks.empty()) {
    // The component: the one selected on this side if it holds the vertex, else the first that does.
    ComponentId c = -1;
    const auto& sel = sides_[s].selection;
    if (sel.size() == 1 && dec.touches(sel[0], v)) c = sel[0];
    if (c < 0)
      for (auto f : dec.mesh().vf_range(v)) {
        c = dec.component_of(f);
        break;
      }
    if (c < 0) return;
    path_ = PathState{};
    path_.side = s;
    path_.component = c;
    const std::string& name = dec.find(c)->name;
    path_.inside = dec.unique_name(name + "-part");
    path_.outside = name;
    sides_[s].selection = {c};
    update_candidates();
  }
  if (!dec.touches(path_.component, v)) {
    ctx.error(cat("Vertex ", file_index(dec.mesh(), v) + 1, " is not on `", dec.find(path_.component)->name,
                  "`: pick the vertices on the component being edited, or press Esc to start again"));
    return;
  }
  if (file_index(dec.mesh(), v) < 0) {
    ctx.error("This vertex was created by Metamorph and has no index in the mesh file; pick another one");
    return;
  }
  if (!path_.picks.empty() && path_.picks.back() == v) return;
  // Clicking the first pick again closes an assign loop.
  if (tool_ == Tool::kAssign && path_.picks.size() >= 3 && path_.picks.front() == v) {
    apply_path(ctx);
    return;
  }
  path_.picks.push_back(v);
  path_.error.clear();
}

void ObjectView::update_path_preview(const Document& doc) {
  const int s = path_.side;
  VertexHandle hover;
  if (s >= 0 && sides_[s].hover && sides_[s].hover.vertex.is_valid() && !data_[s]->dragging)
    hover = sides_[s].hover.vertex;
  // The cache key lives in data_[0]: what the uploaded preview was built from.
  SideData& key = *data_[0];
  if (key.path_side == s && key.path_picks == path_.picks && key.path_hover == hover && key.path_tool == tool_) return;
  key.path_side = s;
  key.path_picks = path_.picks;
  key.path_hover = hover;
  key.path_tool = tool_;
  for (auto& x : data_) {
    x->path.upload({});
    x->live_path.upload({});
    x->pick_dots.upload({});
  }
  path_.legs.clear();
  if (s < 0 || path_.picks.empty()) return;
  SideData* d = data_[s].get();
  const Decomposition& dec = doc.model(side_enum(s)).decomposition;
  const TriMesh& mesh = dec.mesh();
  const ComponentId c = path_.component;
  // The same paths the edit will take: shortest edge paths inside the component (Algorithm A.2).
  const auto& labels = dec.face_labels();
  auto inside = [&](EdgeHandle e) {
    auto h = mesh.halfedge_handle(e, 0);
    FaceHandle f = mesh.face_handle(h), g = mesh.opposite_face_handle(h);
    return f.is_valid() && g.is_valid() && labels[f.idx()] == c && labels[g.idx()] == c;
  };
  const auto cost = edge_length_cost(mesh);
  std::vector<glm::vec3> fixed, live, dots;
  auto add_leg = [&](VertexHandle a, VertexHandle b, std::vector<glm::vec3>& out) {
    if (a == b) return true;
    auto leg = shortest_path(mesh, a, b, cost, inside);
    if (leg.empty()) return false;
    for (size_t i = 0; i + 1 < leg.size(); ++i) {
      out.emplace_back(to_glm(mesh.point(leg[i])));
      out.emplace_back(to_glm(mesh.point(leg[i + 1])));
    }
    path_.legs.push_back(std::move(leg));
    return true;
  };
  path_.error.clear();
  for (size_t i = 0; i + 1 < path_.picks.size(); ++i)
    if (!add_leg(path_.picks[i], path_.picks[i + 1], fixed))
      path_.error = cat("vertices ", file_index(mesh, path_.picks[i]) + 1, " and ",
                        file_index(mesh, path_.picks[i + 1]) + 1, " cannot be joined inside `", dec.find(c)->name, "`");
  VertexHandle end = path_.picks.back();
  if (hover.is_valid() && dec.touches(c, hover) && hover != end) {
    add_leg(end, hover, live);
    end = hover;
  }
  if (tool_ == Tool::kAssign && path_.picks.size() >= 2) add_leg(end, path_.picks.front(), live);
  for (auto v : path_.picks) dots.emplace_back(to_glm(mesh.point(v)));
  d->path.upload(fixed);
  d->live_path.upload(live);
  d->pick_dots.upload(dots);
}

void ObjectView::apply_path(FrameContext& ctx) {
  if (!ctx.doc || path_.side < 0 || path_.picks.empty()) return;
  const int s = path_.side;
  const Decomposition& dec = ctx.doc->model(side_enum(s)).decomposition;
  const Component* comp = dec.find(path_.component);
  if (!comp) return;
  std::vector<int> vertices;
  for (auto v : path_.picks) vertices.push_back(file_index(dec.mesh(), v));
  DecompositionEdit edit;
  if (tool_ == Tool::kAssign) {
    if (path_.picks.size() < 3) {
      ctx.error("Pick at least three vertices around the region of the new component");
      return;
    }
    edit = AssignEdit{comp->name, vertices, path_.inside, path_.outside};
  } else {
    if (path_.picks.size() < 2) {
      ctx.error("Pick at least two vertices: the first and the last on the boundary with the receiving component");
      return;
    }
    edit = PassEdit{comp->name, vertices};
  }
  const std::string inside = path_.inside;
  const bool assign = tool_ == Tool::kAssign;
  ctx.push(Action::execute(std::make_unique<EditDecompositionCommand>(side_enum(s), edit),
                           [this, s, inside, assign](const Command&) {
                             path_ = PathState{};
                             sides_[s].selection.clear();
                             if (assign && doc_)
                               if (const Component* c = doc_->model(side_enum(s)).decomposition.find(inside))
                                 sides_[s].selection = {c->id};
                           }));
}

CutSeed cut_seed(const Decomposition& dec, ComponentId c, const Plane& plane, const ArcballCamera& camera,
                 const glm::dvec2& viewport, const glm::dvec2& a, const glm::dvec2& b, const Eigen::Vector3d& hit) {
  const TriMesh& mesh = dec.mesh();
  const glm::dvec2 ab = b - a;
  const double length = glm::length(ab);
  constexpr double kTie = 2.0;  // pixels
  std::optional<CutSeed> best;
  double best_middle = 0;
  for (const auto& strip : dec.plane_crossings(c, plane)) {
    CutSeed here;
    here.seed = hit;
    double sum = 0, middle = std::numeric_limits<double>::infinity();
    for (FaceHandle f : strip) {
      const Eigen::Vector3d centre = face_centroid(mesh, f);
      const std::optional<glm::dvec2> q = camera.project(to_glm(centre), viewport);
      // Along the line: 0 at a, 1 at b (the plane's points all project onto the line). Behind the
      // eye: as far off the line as anything.
      const double u = q && length > 0 ? glm::dot(*q - a, ab) / (length * length) : 1e3;
      const double off = std::max({0.0, -u, u - 1}) * length;
      sum += off;
      here.beyond_max = std::max(here.beyond_max, off);
      if (const double m = std::abs(u - 0.5) * length; m < middle) middle = m, here.seed = centre;
    }
    here.beyond_mean = sum / static_cast<double>(strip.size());
    if (!best || here.beyond_mean < best->beyond_mean - kTie ||
        (here.beyond_mean < best->beyond_mean + kTie && middle < best_middle)) {
      best = here;
      best_middle = middle;
    }
  }
  return best ? *best : CutSeed{hit, 0, 0};
}

void ObjectView::finish_cut_line(FrameContext& ctx, int s) {
  SideData& d = *data_[s];
  const glm::dvec2 a = d.press, b = d.last;
  if (glm::length(b - a) < 5 || !ctx.doc) return;
  const Decomposition& dec = ctx.doc->model(side_enum(s)).decomposition;
  const glm::dvec2 origin(sides_[s].rect.min);
  // The component: the one selected on this side, else the first the line crosses (Step 3 walks
  // the line from a).
  ComponentId c = sides_[s].selection.size() == 1 ? sides_[s].selection[0] : -1;
  const int steps = std::max(2, static_cast<int>(glm::length(b - a) * pixel_scale_));
  std::optional<Pick> first;
  for (int i = 0; i <= steps && !first; ++i) {
    const glm::dvec2 p = a + (b - a) * (double(i) / steps);
    Pick pick = pick_at(s, origin + p);
    if (pick && (c < 0 || pick.component == c)) first = pick;
  }
  if (!first) {
    ctx.error(c < 0 ? cat("The line does not cross the ", side_label(s), " mesh; draw it across the component to cut")
                    : cat("The line does not cross `", dec.find(c)->name, "`; draw it across the selected component"));
    return;
  }
  c = first->component;
  const ScreenPlane plane = screen_line_plane(sides_[s].camera, a, b, viewport_size(s));
  cut_ = CutState{};
  cut_.side = s;
  cut_.component = c;
  cut_.a = a;
  cut_.b = b;
  cut_.camera = sides_[s].camera;
  cut_.viewport = viewport_size(s);
  cut_.point = to_eigen(plane.point);
  cut_.normal = to_eigen(plane.normal);
  // The seed: a triangle of the crossing under the line (not one that the plane, extended past the
  // line's ends, also crosses: a neck cut must not take a strip of the leg below the neck).
  const CutSeed seed = cut_seed(dec, c, Plane{cut_.point, cut_.normal}, sides_[s].camera, viewport_size(s), a, b,
                                to_eigen(first->point));
  cut_.seed = seed.seed;
  // A crossing that runs on past the line's ends (the plane through a neck runs on down the leg
  // below it, all one crossing) is cut where it runs too: say so beside the preview.
  if (seed.beyond_max > 12)
    cut_.warning = cat("The plane's crossing runs on ", std::lround(seed.beyond_max),
                       " px past the end of the line, and the cut follows it there. Turn the view (right-drag) "
                       "so that the plane crosses only where you mean, or use Assign component.");
  const std::string& name = dec.find(c)->name;
  cut_.above = dec.unique_name(name + "-1");
  cut_.below = dec.unique_name(name + "-2");
  sides_[s].selection = {c};
  update_candidates();
  request_cut_preview(ctx);
}

void ObjectView::request_cut_preview(FrameContext& ctx) {
  if (!cut_.active() || !ctx.doc) return;
  auto probe_copy = std::make_shared<Decomposition>(ctx.doc->model(side_enum(cut_.side)).decomposition);
  // Request numbers never repeat, so that a preview of an earlier cut (or document) is never taken
  // for this one's.
  const std::uint64_t request = cut_.request = ++cut_requests_;
  cut_.computing = true;
  cut_.error.clear();
  cut_.parts.clear();
  const ComponentId c = cut_.component;
  const Plane plane{cut_.point, cut_.normal};
  const Eigen::Vector3d seed = cut_.seed;
  ctx.worker->submit(
      "cut-preview", "Previewing the cut",
      [probe_copy, c, plane, seed, request, this](Worker::Progress&) -> Worker::Finish {
        Decomposition& probe = *probe_copy;
        const std::string above = probe.unique_name("preview-above"), below = probe.unique_name("preview-below");
        probe.cut_by_plane(c, plane, seed, above, below);
        const ComponentId above_id = probe.find(above)->id, below_id = probe.find(below)->id;
        auto parts = std::make_shared<std::vector<char>>(probe.face_labels().size(), 0);
        int n_above = 0, n_below = 0;
        for (size_t f = 0; f < parts->size(); ++f) {
          const ComponentId l = probe.face_labels()[f];
          if (l == above_id) (*parts)[f] = 1, ++n_above;
          if (l == below_id) (*parts)[f] = 2, ++n_below;
        }
        return [this, parts, n_above, n_below, request] {
          if (cut_.request != request) return;
          cut_.parts = std::move(*parts);
          cut_.above_faces = n_above;
          cut_.below_faces = n_below;
          cut_.computing = false;
        };
      },
      [this, request](const std::string& message) {
        if (cut_.request != request) return;
        cut_.computing = false;
        cut_.error = message;
      });
}

void ObjectView::apply_cut(FrameContext& ctx) {
  if (!cut_.active() || !ctx.doc) return;
  if (cut_.computing) {
    ctx.message("The cut preview is still being computed; press Enter again in a moment");
    return;
  }
  if (!cut_.error.empty()) {
    ctx.error(cat("Cannot cut: ", cut_.error));
    return;
  }
  const Decomposition& dec = ctx.doc->model(side_enum(cut_.side)).decomposition;
  const Component* comp = dec.find(cut_.component);
  if (!comp) return;
  const int s = cut_.side;
  // The plane was drawn on the placed mesh; the project keeps it in the file's coordinates.
  const Placement& placed = ctx.doc->model(side_enum(s)).placement;
  CutEdit edit{comp->name, placed.unapply(cut_.point), placed.unapply_direction(cut_.normal), placed.unapply(cut_.seed),
               cut_.above, cut_.below};
  ctx.push(Action::execute(std::make_unique<EditDecompositionCommand>(side_enum(s), edit), [this, s](const Command&) {
    cut_ = CutState{};
    sides_[s].selection.clear();
  }));
}

void ObjectView::pair(FrameContext& ctx, bool force) {
  if (!ctx.doc) return;
  const auto& src = sides_[kSourceSide].selection;
  const auto& tgt = sides_[kTargetSide].selection;
  if (src.empty() || tgt.empty()) {
    ctx.message("To pair, select components on both sides: click one, shift-click more, then press Enter");
    return;
  }
  Constraint constraint;
  for (ComponentId id : src) constraint.source.push_back(ctx.doc->model(Side::kSource).decomposition.find(id)->name);
  for (ComponentId id : tgt) constraint.target.push_back(ctx.doc->model(Side::kTarget).decomposition.find(id)->name);
  if (!force) {
    // The validity check of 4.1.5 against the current constraints (computed now if the worker's
    // result is older than the document; the graphs are small).
    std::shared_ptr<const Correspondence> current = correspondence_;
    if (!current || current->revision() != ctx.doc->revision())
      current = Correspondence::compute(correspondence_input(*ctx.doc));
    const PairingCheck check = current->check({src, tgt});
    if (!check.similar) {
      pending_pairing_ = PendingPairing{constraint, check.warning};
      open_pairing_popup_ = true;
      return;
    }
  }
  pending_pairing_.reset();
  ctx.push(Action::execute(std::make_unique<AddConstraintCommand>(constraint), [this](const Command&) {
    for (auto& s : sides_) {
      s.selection.clear();
      s.candidates.clear();
    }
  }));
}

void ObjectView::confirm(FrameContext& ctx) {
  if (!ctx.doc || !ctx.actions) return;
  switch (tool_) {
    case Tool::kSelect:
      pair(ctx, false);
      break;
    case Tool::kCut:
      apply_cut(ctx);
      break;
    case Tool::kAssign:
    case Tool::kPass:
      apply_path(ctx);
      break;
  }
}

void ObjectView::cancel() {
  if (cut_.active()) {
    cut_ = CutState{};
  } else if (path_.side >= 0) {
    path_ = PathState{};
  } else {
    for (auto& s : sides_) s.selection.clear();
    update_candidates();
  }
}

void ObjectView::draw(FrameContext& ctx, const Rect& area) {
  ctx_ = ctx;
  renderer_ = ctx.renderer;
  pixel_scale_ = ctx.pixel_scale;
  skeletons_.advance(std::clamp(ctx.time - time_, 0.0, 0.1));
  time_ = ctx.time;
  if (ctx.doc) {
    document_changed(*ctx.doc);
    request_correspondence(ctx);
    request_refusals(ctx);
    skeletons_.request(ctx);
  }
  // Colours: from the latest finished correspondence and the project's user colours.
  if (ctx.doc) {
    ColourInput in;
    for (int s = 0; s < 2; ++s)
      for (const auto& c : ctx.doc->model(side_enum(s)).decomposition.components()) in.components[s].push_back(c.id);
    choose_palette(
        in.components, [&](int s, int id) { return ctx.doc->model(side_enum(s)).decomposition.neighbours(id); },
        palette_);
    in.palette = palette_;
    for (int s = 0; s < 2; ++s) {
      const Decomposition& dec = ctx.doc->model(side_enum(s)).decomposition;
      for (const auto& [name, colour] : ctx.doc->project().mesh(side_enum(s)).colours)
        if (const Component* c = dec.find(name)) in.user[s][c->id] = glm::vec3(colour[0], colour[1], colour[2]);
    }
    if (correspondence_) in.pairs = &correspondence_->pairs();
    colours_ = assign_colours(in);
  }

  const float scale = ctx.ui_scale;
  float tools_width = 270 * scale, panel_width = 400 * scale;
  // The viewports keep at least half of the width, however large the UI scale.
  const float panels_max = area.size().x * 0.5f;
  if (tools_width + panel_width > panels_max) {
    const float shrink = panels_max / (tools_width + panel_width);
    tools_width *= shrink;
    panel_width *= shrink;
  }
  tools_width = std::round(tools_width);
  panel_width = std::round(panel_width);
  Rect tools{area.min, {area.min.x + tools_width, area.max.y}};
  Rect panel{{area.max.x - panel_width, area.min.y}, area.max};
  Rect views{{tools.max.x, area.min.y}, {panel.min.x, area.max.y}};
  const float half = std::floor((views.min.x + views.max.x) / 2);
  sides_[kSourceSide].rect = Rect{views.min, {half - 1, views.max.y}};
  sides_[kTargetSide].rect = Rect{{half + 1, views.min.y}, views.max};

  // Starting or ending the skeleton-morph preview frames the source view on what it now shows (the
  // meta-skeleton travels to the target's place and size, out of the source mesh's framing).
  if (skeletons_.hides_mesh(kSourceSide) != framed_preview_) {
    framed_preview_ = skeletons_.hides_mesh(kSourceSide);
    frame_side(kSourceSide);
  }
  for (int s = 0; s < 2; ++s) draw_viewport(ctx, s);
  if (ctx.doc) update_path_preview(*ctx.doc);
  draw_tools_panel(ctx, tools);
  draw_correspondence_panel(ctx, panel);
  draw_pairing_warning(ctx);

  // Keyboard shortcuts of the view (not while typing in a field or a dialog is open).
  const ImGuiIO& io = ImGui::GetIO();
  if (ctx.doc && !io.WantTextInput && !ImGui::IsPopupOpen("", ImGuiPopupFlags_AnyPopupId) && !io.KeyCtrl) {
    if (key_pressed(key::kEnter) || key_pressed(key::kKeypadEnter)) confirm(ctx);
    if (key_pressed(key::kEscape)) cancel();
    if (key_pressed(key::kBackspace) && !path_.picks.empty()) path_.picks.pop_back();
    if (key_pressed('F')) frame_all();
  }
}

void ObjectView::draw_viewport(FrameContext& ctx, int s) {
  SideState& st = sides_[s];
  SideData& d = *data_[s];
  const glm::vec2 size = st.rect.size();
  if (size.x < 4 || size.y < 4) return;
  if (d.frame_pending) {
    frame_side(s);
    d.frame_pending = false;
    if (display_.link_cameras && s == kTargetSide) st.camera.follow(sides_[kSourceSide].camera);
  }
  const CanvasInput in = begin_canvas(s == kSourceSide ? "##source-viewport" : "##target-viewport", st.rect);
  probe(ctx, s == kSourceSide ? "viewport/source" : "viewport/target");
  const ImGuiIO& io = ImGui::GetIO();
  const bool hovered = in.hovered;
  const glm::dvec2 mouse = in.mouse, local = in.local, vp = in.size;

  if (ctx.doc) {
    if (ImGui::IsItemActivated()) {
      d.button = pressed_button();
      d.press = d.last = local;
      d.dragging = false;
      d.drawing_cut = false;
      d.press_shift = io.KeyShift;
      // A double click on a component opens the component view on its pair.
      if (d.button == 0 && tool_ == Tool::kSelect && io.MouseDoubleClicked[0])
        if (const Pick pick = pick_at(s, mouse)) open_request_ = std::make_pair(s, pick.component);
      // A press on a skeletal vertex (select tool) grabs it instead of turning the view.
      if (d.button == 0 && tool_ == Tool::kSelect && skeletons_.press(s, local, st.camera, vp, ctx.ui_scale))
        d.button = -2;
    }
    if (ImGui::IsItemActive() && d.button == -2) skeletons_.drag(s, local, st.camera, vp);
    if (ImGui::IsItemActive() && d.button >= 0) {
      if (!d.dragging && glm::length(local - d.press) > 4.0 * ctx.ui_scale) d.dragging = true;
      if (d.dragging) {
        if (d.button == 0 && tool_ == Tool::kCut) {
          d.drawing_cut = true;  // the line is drawn by draw_overlays; the cut starts on release
          d.last = local;
        } else {
          drag_camera(st.camera, d.button, d.last, local, vp);
          camera_changed(s);
          d.last = local;
        }
      }
    }
    if (ImGui::IsItemDeactivated()) {
      if (d.button == -2) {
        // A click on a skeletal vertex that did not move it is a click on the mesh.
        if (glm::length(local - d.press) <= 4.0 * ctx.ui_scale) {
          skeletons_.cancel_grab();
          viewport_click(ctx, s, glm::dvec2(st.rect.min) + d.press, d.press_shift);
        } else {
          skeletons_.release(ctx);
        }
      }
      if (!d.dragging && d.button == 0) viewport_click(ctx, s, glm::dvec2(st.rect.min) + d.press, d.press_shift);
      if (d.drawing_cut) finish_cut_line(ctx, s);
      d.button = -1;
      d.dragging = d.drawing_cut = false;
    }
    if (hovered && io.MouseWheel != 0) {
      st.camera.zoom(io.MouseWheel);
      camera_changed(s);
    }
    if (hovered && !ImGui::IsItemActive()) {
      st.hover = pick_at(s, mouse);
      if (glm::length(local - d.hover_position) > 1.0) {
        d.hover_position = local;
        d.hover_since = ctx.time;
      }
    } else if (!ImGui::IsItemActive()) {
      st.hover = Pick();
    }
  }
  draw_overlays(ctx, s);
  // A tooltip naming what is under a resting mouse.
  if (ctx.doc && hovered && st.hover && !ImGui::IsItemActive() && ctx.time - d.hover_since > 0.6) {
    const Decomposition& dec = ctx.doc->model(side_enum(s)).decomposition;
    const Component* c = dec.find(st.hover.component);
    ImGui::BeginTooltip();
    ImGui::Text("%s", c ? c->name.c_str() : "?");
    ImGui::TextDisabled("face %d, vertex %d", st.hover.face + 1,
                        st.hover.vertex.is_valid() ? file_index(dec.mesh(), st.hover.vertex) + 1 : 0);
    ImGui::EndTooltip();
  }
  ImGui::End();
}

void ObjectView::draw_overlays(FrameContext& ctx, int s) {
  SideState& st = sides_[s];
  SideData& d = *data_[s];
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImVec2 origin(st.rect.min.x, st.rect.min.y);
  const float scale = ctx.ui_scale;
  auto at = [&](const glm::dvec2& local) { return ImVec2(origin.x + float(local.x), origin.y + float(local.y)); };
  // Header: which mesh this is.
  std::string header = s == kSourceSide ? "Source" : "Target";
  if (ctx.doc) {
    const MeshModel& m = ctx.doc->model(side_enum(s));
    header += cat("  ", m.loaded.display_name, "  (",
                  count(static_cast<long long>(m.decomposition.components().size()), "component"), ")");
    if (!m.placement.is_identity()) header += "  placed";  // not where its file has it (Target placement)
    if (skeletons_.hides_mesh(s)) header += cat("  - skeleton morph at f = ", std::round(skeletons_.f * 100) / 100);
  }
  const ImVec2 text_size = ImGui::CalcTextSize(header.c_str());
  const ImVec2 pad(8 * scale, 5 * scale);
  draw->AddRectFilled(ImVec2(origin.x + pad.x * 0.5f, origin.y + pad.y * 0.5f),
                      ImVec2(origin.x + pad.x * 1.5f + text_size.x, origin.y + pad.y * 1.5f + text_size.y),
                      IM_COL32(20, 22, 26, 170), 4 * scale);
  draw->AddText(ImVec2(origin.x + pad.x, origin.y + pad.y), IM_COL32(230, 232, 236, 255), header.c_str());
  if (!ctx.doc) return;

  // Component names at their centroids.
  if (display_.names) {
    const Decomposition& dec = ctx.doc->model(side_enum(s)).decomposition;
    for (const auto& c : dec.components()) {
      auto it = data_[s]->centroids.find(c.id);
      if (it == data_[s]->centroids.end()) continue;
      auto p = project(s, it->second);
      if (!p) continue;
      const ImVec2 sz = ImGui::CalcTextSize(c.name.c_str());
      const ImVec2 q = at(*p);
      draw->AddRectFilled(ImVec2(q.x - sz.x / 2 - 3 * scale, q.y - sz.y / 2 - 1 * scale),
                          ImVec2(q.x + sz.x / 2 + 3 * scale, q.y + sz.y / 2 + 1 * scale), IM_COL32(15, 15, 18, 160),
                          3 * scale);
      draw->AddText(ImVec2(q.x - sz.x / 2, q.y - sz.y / 2), IM_COL32(255, 255, 255, 235), c.name.c_str());
    }
  }

  // The cut line: while it is drawn, and with its preview while the camera has not moved.
  const ImU32 line_colour = IM_COL32(255, 160, 40, 255);
  if (d.drawing_cut) {
    draw->AddLine(at(d.press), at(d.last), line_colour, 2.5f * scale);
    draw->AddCircleFilled(at(d.press), 4 * scale, line_colour);
  }
  if (cut_.active() && cut_.side == s && cut_.camera.same_view(st.camera)) {
    draw->AddLine(at(cut_.a), at(cut_.b), line_colour, 2.5f * scale);
    draw->AddCircleFilled(at(cut_.a), 4 * scale, line_colour);
    draw->AddCircleFilled(at(cut_.b), 4 * scale, line_colour);
    // Which side of the line is part 1 (the normal's side).
    const glm::dvec2 mid = (cut_.a + cut_.b) * 0.5;
    const glm::dvec3 m3 = st.camera.unproject(mid, 0.5, cut_.viewport);
    auto q = st.camera.project(m3 + to_glm(cut_.normal) * (d.radius * 0.05), cut_.viewport);
    if (q && glm::length(*q - mid) > 1e-6) {
      const glm::dvec2 dir = glm::normalize(*q - mid) * (18.0 * scale);
      auto label = [&](const glm::dvec2& p, const char* text, ImU32 colour) {
        const ImVec2 sz = ImGui::CalcTextSize(text);
        const ImVec2 c = at(p);
        draw->AddCircleFilled(c, sz.y * 0.8f, colour);
        draw->AddText(ImVec2(c.x - sz.x / 2, c.y - sz.y / 2), IM_COL32(10, 10, 10, 255), text);
      };
      label(mid + dir, "1", ImGui::ColorConvertFloat4ToU32(im_colour(kAboveColour)));
      label(mid - dir, "2", ImGui::ColorConvertFloat4ToU32(im_colour(kBelowColour)));
    }
  }
}

void ObjectView::render(Renderer& renderer, float pixel_scale) {
  for (int s = 0; s < 2; ++s) {
    const SideState& st = sides_[s];
    SideData& d = *data_[s];
    const glm::vec2 size = st.rect.size();
    PixelRect rect{static_cast<int>(std::lround(st.rect.min.x * pixel_scale)),
                   static_cast<int>(std::lround(st.rect.min.y * pixel_scale)),
                   static_cast<int>(std::lround(size.x * pixel_scale)),
                   static_cast<int>(std::lround(size.y * pixel_scale))};
    if (rect.empty()) continue;
    std::vector<Overlay> overlays;
    const MeshGpu* mesh = nullptr;
    if (doc_ && d.mesh) {
      // Face -> slot table: the decomposition's labels, or the cut preview's parts.
      const bool preview = cut_.active() && cut_.side == s && !cut_.parts.empty();
      const std::uint64_t preview_key = preview ? cut_.request : ~std::uint64_t{0};
      if (d.face_slots_revision != revision_ || d.face_slots_preview != preview_key) {
        const Decomposition& dec = doc_->model(side_enum(s)).decomposition;
        const auto& labels = dec.face_labels();
        const int n = static_cast<int>(d.slot_component.size());
        d.face_slots.resize(labels.size());
        for (size_t f = 0; f < labels.size(); ++f) {
          auto it = d.slot_of.find(labels[f]);
          d.face_slots[f] = it == d.slot_of.end() ? -1 : it->second;
          if (preview && f < cut_.parts.size() && cut_.parts[f]) d.face_slots[f] = n + cut_.parts[f] - 1;
        }
        d.gpu.upload_face_slots(d.face_slots);
        d.face_slots_revision = revision_;
        d.face_slots_preview = preview_key;
      }
      d.gpu.upload_styles(styles(s, time_));
      mesh = &d.gpu;
      if (display_.boundaries) {
        overlays.push_back({&d.boundaries, false, kBoundaryColour, 2.5f * pixel_scale});
        overlays.push_back({&d.holes, false, kHoleColour, 2.5f * pixel_scale});
      }
      if (path_.side == s) {
        overlays.push_back({&d.path, false, kPathColour, 3.5f * pixel_scale, 1e-3f});
        overlays.push_back({&d.live_path, false, kLivePathColour, 2.5f * pixel_scale, 1e-3f});
        overlays.push_back({&d.pick_dots, true, kPathColour, 11.0f * pixel_scale, 2e-3f});
      }
      if ((tool_ == Tool::kAssign || tool_ == Tool::kPass) && st.hover && st.hover.vertex.is_valid()) {
        d.hover_dot.upload({glm::vec3(to_glm(d.mesh->point(st.hover.vertex)))});
        overlays.push_back({&d.hover_dot, true, glm::vec4(1, 1, 1, 1), 9.0f * pixel_scale, 2e-3f});
      }
      if (s == 1 && placement_.show_source() && data_[0]->mesh) {
        if (d.ghost_of != data_[0]->mesh) {
          // At most about 200 000 edges: every k-th of a larger mesh.
          const TriMesh& source = *data_[0]->mesh;
          const size_t stride = std::max<size_t>(1, source.n_edges() / 200000);
          std::vector<glm::vec3> segments;
          for (size_t e = 0; e < source.n_edges(); e += stride) {
            const auto h = source.halfedge_handle(source.edge_handle(static_cast<int>(e)), 0);
            segments.emplace_back(to_glm(source.point(source.from_vertex_handle(h))));
            segments.emplace_back(to_glm(source.point(source.to_vertex_handle(h))));
          }
          d.ghost.upload(segments);
          d.ghost_of = data_[0]->mesh;
        }
        // On top of the target, faint: where the source lies.
        overlays.push_back({&d.ghost, false, glm::vec4(1, 1, 1, 0.45f), 1.0f * pixel_scale, 1.0f});
      }
    }
    if (doc_ && d.mesh) {
      if (skeletons_.hides_mesh(s)) {
        mesh = nullptr;
        overlays.clear();
      }
      skeletons_.overlays(s, pixel_scale, st.selection, overlays);
    }
    renderer.draw_viewport(rect, st.camera, mesh, SurfaceStyle{!display_.smooth, display_.wireframe}, pixel_scale,
                           overlays);
  }
}

namespace {

const ImGuiWindowFlags kPanelFlags = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                     ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoBringToFrontOnFocus;

void colour_swatch(const glm::vec3& c, bool null = false) {
  const float h = ImGui::GetTextLineHeight();
  const ImVec2 p = ImGui::GetCursorScreenPos();
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->AddRectFilled(p, ImVec2(p.x + h, p.y + h), ImGui::ColorConvertFloat4ToU32(im_colour(c)), 2);
  if (null)  // striped like the null component in the view
    for (float x = -h; x < h; x += h / 3)
      draw->AddLine(ImVec2(p.x + std::max(0.0f, x), p.y + std::max(0.0f, -x)),
                    ImVec2(p.x + std::min(h, x + h), p.y + std::min(h, h - x)), IM_COL32(20, 20, 20, 200), 1.5f);
  ImGui::Dummy(ImVec2(h, h));
}

}  // namespace

void ObjectView::draw_tools_panel(FrameContext& ctx, const Rect& rect) {
  ImGui::SetNextWindowPos(ImVec2(rect.min.x, rect.min.y));
  ImGui::SetNextWindowSize(ImVec2(rect.size().x, rect.size().y));
  ImGui::Begin("Tools", nullptr, kPanelFlags);
  if (!ctx.doc) {
    help("Open a project (File > Open, Ctrl+O) or start one from two meshes (File > New).");
    ImGui::End();
    return;
  }
  section("Tool");
  const Tool tools[] = {Tool::kSelect, Tool::kCut, Tool::kAssign, Tool::kPass};
  const char* probes[] = {"tool/select", "tool/cut", "tool/assign", "tool/pass"};
  for (int i = 0; i < 4; ++i) {
    if (ImGui::RadioButton(tool_name(tools[i]), tool_ == tools[i])) set_tool(tools[i]);
    probe(ctx, probes[i]);
  }
  ImGui::Spacing();
  switch (tool_) {
    case Tool::kSelect:
      help(
          "Click a component to select it, shift-click to add more (on either side). Enter pairs the source "
          "group with the target group; candidates on the other side blink. Drag to rotate, right-drag or "
          "middle-drag to pan (shift+right-drag too), wheel to zoom, F to frame all.");
      break;
    case Tool::kCut:
      help(
          "Drag a line across the view: the plane through it, perpendicular to the screen, cuts the selected "
          "component (or the first one the line crosses). Part 1 holds the triangles the plane crosses. Check the "
          "preview, then Enter applies it, Esc cancels. Right-drag rotates.");
      break;
    case Tool::kAssign:
      help(
          "Click vertices around a region of one component, counter-clockwise as seen from outside; shortest "
          "paths join them. Clicking the first vertex again, or Enter, makes the region a new component. "
          "Backspace removes the last vertex, Esc cancels.");
      break;
    case Tool::kPass:
      help(
          "Click vertices inside a component counter-clockwise, the first and the last on its boundary with a "
          "neighbour: the triangles left of the path move to that neighbour. Enter applies, Backspace removes the "
          "last vertex, Esc cancels.");
      break;
  }

  if (tool_ == Tool::kCut && cut_.active()) {
    const Decomposition& dec = ctx.doc->model(side_enum(cut_.side)).decomposition;
    const Component* comp = dec.find(cut_.component);
    section("Cut preview");
    ImGui::Text("Cutting `%s` (%s)", comp ? comp->name.c_str() : "?", side_label(cut_.side));
    ImGui::PushItemWidth(-1);
    colour_swatch(kAboveColour);
    ImGui::SameLine();
    ImGui::InputText("##above", &cut_.above);
    probe(ctx, "cut/above");
    colour_swatch(kBelowColour);
    ImGui::SameLine();
    ImGui::InputText("##below", &cut_.below);
    probe(ctx, "cut/below");
    ImGui::PopItemWidth();
    if (cut_.computing)
      ImGui::TextDisabled("Computing the preview...");
    else if (cut_.error.empty())
      ImGui::Text("part 1: %s, part 2: %d", count(cut_.above_faces, "triangle").c_str(), cut_.below_faces);
    error_text(cut_.error);
    if (!cut_.warning.empty()) {
      ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.95f, 0.78f, 0.45f, 1));
      ImGui::TextWrapped("%s", cut_.warning.c_str());
      ImGui::PopStyleColor();
    }
    ImGui::BeginDisabled(cut_.computing || !cut_.error.empty());
    if (ImGui::Button("Apply cut")) apply_cut(ctx);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("Enter");
    probe(ctx, "cut/apply");
    ImGui::EndDisabled();
    ImGui::SameLine();
    if (ImGui::Button("Flip")) {
      cut_.normal = -cut_.normal;
      request_cut_preview(ctx);
    }
    probe(ctx, "cut/flip");
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("Swap which side of the plane gets the crossed triangles");
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) cut_ = CutState{};
  }
  if ((tool_ == Tool::kAssign || tool_ == Tool::kPass) && path_.side >= 0) {
    const Decomposition& dec = ctx.doc->model(side_enum(path_.side)).decomposition;
    const Component* comp = dec.find(path_.component);
    section(tool_ == Tool::kAssign ? "New component" : "Passing triangles");
    ImGui::TextWrapped("In `%s` (%s): %s picked", comp ? comp->name.c_str() : "?", side_label(path_.side),
                       count(static_cast<long long>(path_.picks.size()), "vertex", "vertices").c_str());
    if (tool_ == Tool::kAssign) {
      ImGui::PushItemWidth(-ImGui::GetFontSize() * 4.5f);
      ImGui::InputText("inside", &path_.inside);
      probe(ctx, "assign/inside");
      ImGui::InputText("outside", &path_.outside);
      probe(ctx, "assign/outside");
      ImGui::PopItemWidth();
    }
    error_text(path_.error);
    if (ImGui::Button("Apply")) apply_path(ctx);
    probe(ctx, "path/apply");
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("Enter; for a loop, clicking the first vertex again");
    ImGui::SameLine();
    if (ImGui::Button("Undo pick") && !path_.picks.empty()) path_.picks.pop_back();
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("Backspace");
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) path_ = PathState{};
  }

  draw_selection_tools(ctx);

  section("Display");
  ImGui::Checkbox("Smooth shading", &display_.smooth);
  ImGui::Checkbox("Wireframe", &display_.wireframe);
  ImGui::Checkbox("Boundaries", &display_.boundaries);
  ImGui::Checkbox("Component names", &display_.names);
  probe(ctx, "display/names");
  ImGui::Checkbox("Blink candidates", &display_.blink);
  if (ImGui::Checkbox("Link cameras", &display_.link_cameras) && display_.link_cameras)
    sides_[kTargetSide].camera.follow(sides_[kSourceSide].camera);
  probe(ctx, "display/link");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Rotating, panning or zooming one view moves the other the same way");
  if (ImGui::Button("Frame all (F)")) frame_all();
  probe(ctx, "display/frame");
  ImGui::SameLine();
  if (ImGui::Button("Reset views")) {
    for (auto& s : sides_) s.camera.reset_orientation();
    frame_all();
  }
  placement_.draw(ctx);
  ImGui::End();
}

void ObjectView::draw_selection_tools(FrameContext& ctx) {
  const Document& doc = *ctx.doc;
  section("Selection");
  for (int s = 0; s < 2; ++s) {
    const Decomposition& dec = doc.model(side_enum(s)).decomposition;
    ImGui::TextDisabled("%s:", s == kSourceSide ? "Source" : "Target");
    ImGui::SameLine();
    ImGui::TextWrapped("%s", join_names(dec, sides_[s].selection).c_str());
  }
  if (tool_ == Tool::kSelect) {
    const bool ready = !sides_[0].selection.empty() && !sides_[1].selection.empty();
    ImGui::BeginDisabled(!ready);
    if (ImGui::Button("Pair (Enter)")) pair(ctx, false);
    probe(ctx, "pair");
    ImGui::EndDisabled();
    ImGui::SameLine();
    if (ImGui::Button("Clear (Esc)")) {
      for (auto& st : sides_) st.selection.clear();
      update_candidates();
    }
    if (!sides_[0].selection.empty() || !sides_[1].selection.empty()) {
      const bool fresh = correspondence_ && correspondence_->revision() == doc.revision();
      for (int s = 0; s < 2; ++s)
        if (!sides_[s].selection.empty())
          ImGui::TextWrapped(
              "Candidates on the %s: %s", side_label(1 - s),
              fresh ? join_names(doc.model(side_enum(1 - s)).decomposition, sides_[1 - s].candidates).c_str() : "...");
    }
  }
  // Editing one selected component, or merging two.
  for (int s = 0; s < 2; ++s) {
    const auto& sel = sides_[s].selection;
    if (sel.size() == 1) draw_component_tools(ctx, s, sel[0]);
    if (sel.size() == 2) {
      const Decomposition& dec = doc.model(side_enum(s)).decomposition;
      const Component* a = dec.find(sel[0]);
      const Component* b = dec.find(sel[1]);
      if (!a || !b) continue;
      section(s == kSourceSide ? "Merge (source)" : "Merge (target)");
      ImGui::PushID(s);
      if (merge_field_[s].empty() || (!dec.find(merge_field_[s]) && merge_field_[s] != a->name))
        merge_field_[s] = a->name;
      ImGui::SetNextItemWidth(-ImGui::GetFontSize() * 4.5f);
      ImGui::InputText("name", &merge_field_[s]);
      const bool adjacent = dec.adjacent(a->id, b->id);
      ImGui::BeginDisabled(!adjacent);
      if (ImGui::Button(cat("Merge `", a->name, "` and `", b->name, "`").c_str())) {
        ctx.push(Action::execute(
            std::make_unique<EditDecompositionCommand>(side_enum(s), MergeEdit{a->name, b->name, merge_field_[s]}),
            [this, s](const Command&) { sides_[s].selection.clear(); }));
      }
      probe(ctx, s == kSourceSide ? "merge/source" : "merge/target");
      ImGui::EndDisabled();
      if (!adjacent) help("These two components do not touch; only connected components can be merged.");
      ImGui::PopID();
    }
  }
}

void ObjectView::draw_component_tools(FrameContext& ctx, int s, ComponentId id) {
  const Document& doc = *ctx.doc;
  const Decomposition& dec = doc.model(side_enum(s)).decomposition;
  const Component* comp = dec.find(id);
  if (!comp) return;
  const std::string prefix = s == kSourceSide ? "component/source/" : "component/target/";
  section(cat("`", comp->name, "` (", side_label(s), ")").c_str());
  ImGui::PushID(100 + s);
  const ComponentStats stats = dec.stats(id);
  help(cat(count(stats.triangles, "triangle"), ", ", stats.boundaries, stats.boundaries == 1 ? " boundary" : " boundaries",
           ", genus ", stats.genus, stats.pieces > 1 ? cat(", ", stats.pieces, " pieces") : std::string())
           .c_str());
  if (rename_for_[s] != id) {
    rename_for_[s] = id;
    rename_field_[s] = comp->name;
  }
  ImGui::SetNextItemWidth(-ImGui::GetFontSize() * 5.5f);
  const bool entered = ImGui::InputText("##name", &rename_field_[s], ImGuiInputTextFlags_EnterReturnsTrue);
  probe(ctx, prefix + "name");
  ImGui::SameLine();
  if ((ImGui::Button("Rename") || entered) && rename_field_[s] != comp->name) {
    ctx.push(Action::execute(
        std::make_unique<EditDecompositionCommand>(side_enum(s), RenameEdit{comp->name, rename_field_[s]})));
  }
  probe(ctx, prefix + "rename");

  // Colour: the drag is a preview (view state); one command when the gesture ends.
  const auto& user = doc.project().mesh(side_enum(s)).colours;
  auto it = colours_.colour[s].find(id);
  glm::vec3 shown = it != colours_.colour[s].end() ? it->second : glm::vec3(0.6f);
  if (colour_preview_.side == s && colour_preview_.id == id) shown = colour_preview_.colour;
  float rgb[3] = {shown.r, shown.g, shown.b};
  if (ImGui::ColorEdit3("colour", rgb, ImGuiColorEditFlags_NoInputs))
    colour_preview_ = {s, id, glm::vec3(rgb[0], rgb[1], rgb[2])};
  probe(ctx, prefix + "colour");
  // The picker session is one gesture: it commits when the picker closes and the mouse is up.
  const bool picking = ImGui::IsPopupOpen("", ImGuiPopupFlags_AnyPopupId) || ImGui::IsMouseDown(0);
  if (colour_preview_.side == s && colour_preview_.id == id && !picking) {
    const Colour c{colour_preview_.colour.r, colour_preview_.colour.g, colour_preview_.colour.b};
    ctx.push(Action::execute(std::make_unique<SetColourCommand>(side_enum(s), comp->name, c)));
    colour_preview_ = ColourPreview{};
  }
  // Quick colours: one click, one command.
  for (int i = 0; i < 8; ++i) {
    const glm::vec3 c = palette_colour(i);
    if (i > 0) ImGui::SameLine(0, 3 * ctx.ui_scale);
    ImGui::PushID(i);
    if (ImGui::ColorButton("##quick", im_colour(c), ImGuiColorEditFlags_NoTooltip,
                           ImVec2(ImGui::GetFrameHeight() * 0.8f, ImGui::GetFrameHeight())))
      ctx.push(Action::execute(std::make_unique<SetColourCommand>(side_enum(s), comp->name, Colour{c.r, c.g, c.b})));
    probe(ctx, cat(prefix, "palette/", i));
    ImGui::PopID();
  }
  if (user.count(comp->name)) {
    ImGui::SameLine();
    if (ImGui::SmallButton("Reset colour"))
      ctx.push(Action::execute(std::make_unique<SetColourCommand>(side_enum(s), comp->name, std::nullopt)));
    probe(ctx, prefix + "reset-colour");
  }
  ImGui::BeginDisabled(stats.pieces < 2);
  if (ImGui::Button("Split into connected parts"))
    ctx.push(Action::execute(std::make_unique<EditDecompositionCommand>(side_enum(s), SplitEdit{comp->name})));
  probe(ctx, prefix + "split");
  ImGui::EndDisabled();
  ImGui::PopID();
}

void ObjectView::draw_correspondence_panel(FrameContext& ctx, const Rect& rect) {
  ImGui::SetNextWindowPos(ImVec2(rect.min.x, rect.min.y));
  ImGui::SetNextWindowSize(ImVec2(rect.size().x, rect.size().y));
  ImGui::Begin("Correspondence", nullptr, kPanelFlags);
  if (!ctx.doc) {
    ImGui::End();
    return;
  }
  const Document& doc = *ctx.doc;
  const Decomposition& src = doc.model(Side::kSource).decomposition;
  const Decomposition& tgt = doc.model(Side::kTarget).decomposition;

  section("Constraints (in order)");
  const auto& constraints = doc.project().constraints;
  if (constraints.empty()) help("No components paired yet. Select components on both sides and press Enter.");
  for (size_t i = 0; i < constraints.size(); ++i) {
    ImGui::PushID(static_cast<int>(i));
    if (ImGui::SmallButton("Undo")) ctx.push(Action::execute(std::make_unique<RemoveConstraintCommand>(i)));
    probe(ctx, cat("history/undo/", i));
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Flexible undo (4.1.4.1): removes this constraint only; the others stay");
    ImGui::SameLine();
    ImGui::TextWrapped("%zu. %s  <->  %s", i + 1, group_text(constraints[i].source).c_str(),
                       group_text(constraints[i].target).c_str());
    ImGui::PopID();
  }
  if (ctx.notes && !ctx.notes->empty()) {
    section("Notes on your edits");
    for (const auto& note : *ctx.notes) {
      ImGui::Bullet();
      ImGui::TextWrapped("%s", note.text.c_str());
    }
  }

  // The progress indicator sits on the header line, so that the layout does not jump.
  ImGui::Spacing();
  ImGui::TextColored(ImVec4(0.62f, 0.75f, 0.95f, 1.0f), "Complete correspondence (G_st)");
  const bool fresh = correspondence_ && correspondence_->revision() == doc.revision();
  if (!fresh) {
    const char spinner[] = "|/-\\";
    ImGui::SameLine();
    ImGui::TextDisabled("updating %c", spinner[static_cast<int>(ctx.time * 8) % 4]);
  }
  ImGui::Separator();
  if (correspondence_) {
    for (const auto& p : correspondence_->problems()) error_text(p);
    // Pairs the morph will treat as null components (issue 21): named above the table and on their rows.
    const Refusals* refusals = refusals_ && refusals_->revision == doc.revision() ? refusals_.get() : nullptr;
    auto refusal_of = [&](const DeducedPair& pair) -> const RefusedPair* {
      if (!refusals) return nullptr;
      std::vector<ComponentId> source(pair.source.begin(), pair.source.end()), target(pair.target.begin(), pair.target.end());
      std::sort(source.begin(), source.end());
      std::sort(target.begin(), target.end());
      for (const auto& r : refusals->pairs) {
        std::vector<ComponentId> rs = r.source, rt = r.target;
        std::sort(rs.begin(), rs.end());
        std::sort(rt.begin(), rt.end());
        if (rs == source && rt == target) return &r;
      }
      return nullptr;
    };
    if (refusals)
      for (const auto& r : refusals->pairs) {
        std::string text = r.warning;  // "the pair ... was refused (...)": a sentence here
        text[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(text[0])));
        ImGui::PushStyleColor(ImGuiCol_Text, kRefusedColour);
        ImGui::TextWrapped("%s.", text.c_str());
        ImGui::PopStyleColor();
      }
    if (ImGui::BeginTable("##gst", 3, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingStretchProp)) {
      ImGui::TableSetupColumn("source", ImGuiTableColumnFlags_WidthStretch, 1.0f);
      ImGui::TableSetupColumn("target", ImGuiTableColumnFlags_WidthStretch, 1.0f);
      ImGui::TableSetupColumn("how", ImGuiTableColumnFlags_WidthFixed, ImGui::CalcTextSize("nulls merged (H2)").x);
      ImGui::TableHeadersRow();
      int row = 0;
      for (const auto& pair : correspondence_->pairs()) {
        ImGui::TableNextRow();
        ImGui::PushID(row++);
        const int colour_side = pair.source.empty() ? kTargetSide : kSourceSide;
        const int colour_id = pair.source.empty() ? (pair.target.empty() ? -1 : pair.target[0]) : pair.source[0];
        auto it = colours_.colour[colour_side].find(colour_id);
        ImGui::TableSetColumnIndex(0);
        colour_swatch(it != colours_.colour[colour_side].end() ? it->second : glm::vec3(0.5f), pair.null());
        ImGui::SameLine();
        const std::string s_names = pair.source.empty() ? std::string("(null)") : join_names(src, pair.source);
        const std::string t_names = pair.target.empty() ? std::string("(null)") : join_names(tgt, pair.target);
        if (ImGui::Selectable(s_names.c_str(), false, ImGuiSelectableFlags_SpanAllColumns)) {
          sides_[kSourceSide].selection = pair.source;
          sides_[kTargetSide].selection = pair.target;
          std::erase_if(sides_[kSourceSide].selection, [&](ComponentId id) { return !src.find(id); });
          std::erase_if(sides_[kTargetSide].selection, [&](ComponentId id) { return !tgt.find(id); });
          update_candidates();
        }
        ImGui::TableSetColumnIndex(1);
        ImGui::TextUnformatted(t_names.c_str());
        ImGui::TableSetColumnIndex(2);
        const RefusedPair* refused = refusal_of(pair);
        if (refused)
          ImGui::TextColored(kRefusedColour, "refused");
        else if (pair.constraint >= 0)
          ImGui::TextColored(ImVec4(0.55f, 0.9f, 0.55f, 1), "%s", pair.rule.c_str());
        else
          ImGui::TextDisabled("%s", pair.rule.c_str());
        probe(ctx, cat("gst/how/", row - 1));
        if (refused) probe(ctx, cat("gst/refused/", row - 1));
        const std::string explanation =
            refused ? cat(pair.rule, ", but ", refused->warning, ".") : pair.explanation;
        if (ImGui::IsItemHovered() && !explanation.empty()) {
          ImGui::BeginTooltip();
          ImGui::PushTextWrapPos(ImGui::GetFontSize() * 26);
          ImGui::TextUnformatted(explanation.c_str());
          ImGui::PopTextWrapPos();
          ImGui::EndTooltip();
        }
        ImGui::PopID();
      }
      ImGui::EndTable();
    }
    help(
        "Each row is one node of G_st; striped components have no counterpart (the null component). "
        "\"yours\" are your constraints (their number in the list), \"deduced\" pairs follow from them, the "
        "heuristics (H3-H5) are assumptions: add a constraint to override them. Hover a cell of the how column for "
        "its meaning.");
  }

  section("Components");
  for (int s = 0; s < 2; ++s) {
    const Decomposition& dec = doc.model(side_enum(s)).decomposition;
    if (ImGui::TreeNodeEx(s == kSourceSide ? "Source components" : "Target components",
                          ImGuiTreeNodeFlags_DefaultOpen)) {
      for (const auto& c : dec.components()) {
        auto it = colours_.colour[s].find(c.id);
        colour_swatch(it != colours_.colour[s].end() ? it->second : glm::vec3(0.5f), colours_.null[s].count(c.id) > 0);
        ImGui::SameLine();
        auto& sel = sides_[s].selection;
        const bool selected = std::find(sel.begin(), sel.end(), c.id) != sel.end();
        ImGui::PushID(c.id + s * 100000);
        if (ImGui::Selectable(c.name.c_str(), selected)) {
          if (ImGui::GetIO().KeyShift) {
            if (selected)
              std::erase(sel, c.id);
            else
              sel.push_back(c.id);
          } else {
            sel = {c.id};
          }
          update_candidates();
        }
        probe(ctx, cat("components/", side_label(s), "/", c.name));
        ImGui::PopID();
      }
      ImGui::TreePop();
    }
  }

  section("Skeletons");
  skeletons_.draw_panel(ctx, {sides_[kSourceSide].selection, sides_[kTargetSide].selection});
  // The panel's content never gets shorter while the document stays the same: scrolled to its end
  // (where the Skeletons section is), a shorter content would move everything under the cursor
  // (ticking Show bones replaced two lines of help by one while the bones were computed).
  const float end = ImGui::GetCursorPosY();
  if (end < panel_content_height_) ImGui::Dummy(ImVec2(1, panel_content_height_ - end));
  panel_content_height_ = std::max(panel_content_height_, end);
  ImGui::End();
}

void ObjectView::draw_pairing_warning(FrameContext& ctx) {
  const char* id = "Pairing fails the connectivity check";
  if (open_pairing_popup_) {
    ImGui::OpenPopup(id);
    open_pairing_popup_ = false;
  }
  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(viewport->GetCenter(), ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(ImGui::GetFontSize() * 32, 0));
  if (ImGui::BeginPopupModal(id, nullptr, ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoSavedSettings)) {
    if (pending_pairing_) {
      ImGui::TextWrapped("%s  <->  %s", group_text(pending_pairing_->constraint.source).c_str(),
                         group_text(pending_pairing_->constraint.target).c_str());
      ImGui::Spacing();
      ImGui::TextWrapped("%s", pending_pairing_->warning.c_str());
      ImGui::Spacing();
      help(
          "The two groups are not similar in connectivity (thesis 4.1.5): the system may not be able to deduce a "
          "sensible correspondence for their neighbours. Pair them anyway?");
      if (ImGui::Button("Pair anyway")) {
        ctx.push(Action::execute(std::make_unique<AddConstraintCommand>(pending_pairing_->constraint),
                                 [this](const Command&) {
                                   for (auto& s : sides_) s.selection.clear();
                                   update_candidates();
                                 }));
        pending_pairing_.reset();
        ImGui::CloseCurrentPopup();
      }
      probe(ctx, "pairing/anyway");
      ImGui::SameLine();
      if (ImGui::Button("Cancel") || key_pressed(key::kEscape)) {
        pending_pairing_.reset();
        ImGui::CloseCurrentPopup();
      }
      probe(ctx, "pairing/cancel");
    } else {
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
}

}  // namespace mm::gui
