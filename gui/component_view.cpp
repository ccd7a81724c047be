#include "gui/component_view.h"

#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <tuple>

#include "core/base/error.h"
#include "core/local/correspondence.h"
#include "core/local/features.h"
#include "core/local/layout_input.h"
#include "core/param/exact.h"
#include "core/param/patch_map.h"
#include "core/patches/layout.h"
#include "core/project/commands.h"
#include "core/project/pipeline.h"
#include "gui/canvas.h"
#include "gui/renderer.h"
#include "gui/text.h"
#include "gui/worker.h"

namespace mm::gui {

namespace fs = std::filesystem;

namespace {

Side side_enum(int s) {
  return s == kSourceSide ? Side::kSource : Side::kTarget;
}
const char* side_label(int s) {
  return s == kSourceSide ? "source" : "target";
}

glm::vec3 to_vec3(const OpenMesh::Vec3d& p) {
  return {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])};
}

// Feature colours of the thesis (4.2.2-4.2.3): implied orange, assumed blue; the user's green.
const glm::vec3 kUserColour{0.30f, 0.88f, 0.36f};
const glm::vec3 kImpliedColour{1.00f, 0.55f, 0.10f};
const glm::vec3 kAssumedColour{0.25f, 0.55f, 1.00f};
const glm::vec3 kHighlightColour{1.0f, 1.0f, 1.0f};
const glm::vec4 kOutlineColour{0.04f, 0.04f, 0.05f, 1.0f};
const glm::vec4 kLinkColour{0.10f, 0.10f, 0.12f, 1.0f};
const glm::vec4 kNodeColour{0.96f, 0.96f, 0.98f, 1.0f};
const glm::vec4 kPickColour{1.0f, 0.85f, 0.1f, 1.0f};
const glm::vec4 kLivePathColour{1.0f, 0.95f, 0.6f, 0.85f};

glm::vec3 origin_colour(local::Origin o) {
  switch (o) {
    case local::Origin::kUser:
      return kUserColour;
    case local::Origin::kImplied:
      return kImpliedColour;
    case local::Origin::kAssumed:
      return kAssumedColour;
  }
  return kUserColour;
}

ImVec4 im_colour(const glm::vec3& c, float a = 1) {
  return ImVec4(c.r, c.g, c.b, a);
}

// Patch p's colour, the same on both sides: palette colours away from the feature colours (no
// blue, orange or green), then the palette's generated hues.
glm::vec3 patch_colour(int p) {
  static const int entries[] = {3, 5, 0, 14, 6, 11, 7, 13, 10};
  constexpr int n = static_cast<int>(std::size(entries));
  return p < n ? palette_colour(entries[p]) : palette_colour(kPaletteSize + p - n);
}

// The editor's font has no arrows: "body ↔ body" is shown as "body <-> body".
std::string shown(const std::string& name) {
  std::string out = name;
  const std::string arrow = "\u2194";
  for (size_t at = out.find(arrow); at != std::string::npos; at = out.find(arrow, at))
    out.replace(at, arrow.size(), "<->");
  return out;
}

void probe(const FrameContext& ctx, const std::string& name) {
  if (!ctx.probes) return;
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  (*ctx.probes)[name] = Rect{{a.x, a.y}, {b.x, b.y}};
}

void section(const char* title) {
  ImGui::Spacing();
  ImGui::TextColored(ImVec4(0.62f, 0.75f, 0.95f, 1.0f), "%s", title);
  ImGui::Separator();
}

void help(const std::string& text) {
  ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.72f, 0.74f, 0.78f, 1.0f));
  ImGui::TextWrapped("%s", text.c_str());
  ImGui::PopStyleColor();
}

void error_text(const std::string& text) {
  if (text.empty()) return;
  ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.5f, 0.42f, 1.0f));
  ImGui::TextWrapped("%s", text.c_str());
  ImGui::PopStyleColor();
}

const ImGuiWindowFlags kPanelFlags = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                     ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoBringToFrontOnFocus;

// Segments (pairs of points) along a vertex path of `mesh`; `closed` adds the edge back to the start.
void add_path(const TriMesh& mesh, const std::vector<VertexHandle>& path, bool closed, std::vector<glm::vec3>& out) {
  const size_t n = path.size();
  if (n < 2) return;
  for (size_t i = 0; i + 1 < n + (closed ? 1 : 0); ++i) {
    out.push_back(to_vec3(mesh.point(path[i])));
    out.push_back(to_vec3(mesh.point(path[(i + 1) % n])));
  }
}

// Twice the signed area of (a, b, c).
double orient2(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// The points where a source edge of `m` properly crosses a target edge (each segment's ends strictly on
// opposite sides of the other), found through a uniform grid of bounding boxes over the maps' extent.
void find_crossings(PatchMapView& m) {
  const auto& ps = m.points[kSourceSide];
  const auto& pt = m.points[kTargetSide];
  const auto& es = m.edges[kSourceSide];
  const auto& et = m.edges[kTargetSide];
  if (es.empty() || et.empty()) return;
  glm::dvec2 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (const auto* pts : {&ps, &pt})
    for (const auto& q : *pts) lo = glm::min(lo, q), hi = glm::max(hi, q);
  const int n = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(std::max(es.size(), et.size())))), 1, 512);
  const glm::dvec2 size = glm::max(hi - lo, glm::dvec2(1e-12));
  auto cell = [&](double v, double l, double s) { return std::clamp(static_cast<int>((v - l) / s * n), 0, n - 1); };
  auto cells = [&](const glm::dvec2& a, const glm::dvec2& b) {
    return std::array<int, 4>{cell(std::min(a.x, b.x), lo.x, size.x), cell(std::max(a.x, b.x), lo.x, size.x),
                              cell(std::min(a.y, b.y), lo.y, size.y), cell(std::max(a.y, b.y), lo.y, size.y)};
  };
  std::vector<std::vector<int>> grid(static_cast<size_t>(n) * n);
  for (size_t i = 0; i < et.size(); ++i) {
    const auto c = cells(pt[et[i][0]], pt[et[i][1]]);
    for (int y = c[2]; y <= c[3]; ++y)
      for (int x = c[0]; x <= c[1]; ++x) grid[static_cast<size_t>(y) * n + x].push_back(static_cast<int>(i));
  }
  std::vector<int> seen(et.size(), -1);  // the last source edge each target edge was tested against
  for (size_t j = 0; j < es.size(); ++j) {
    const glm::dvec2 a = ps[es[j][0]], b = ps[es[j][1]];
    const auto c = cells(a, b);
    for (int y = c[2]; y <= c[3]; ++y)
      for (int x = c[0]; x <= c[1]; ++x)
        for (int i : grid[static_cast<size_t>(y) * n + x]) {
          if (seen[i] == static_cast<int>(j)) continue;
          seen[i] = static_cast<int>(j);
          const glm::dvec2 p = pt[et[i][0]], q = pt[et[i][1]];
          const double d1 = orient2(a, b, p), d2 = orient2(a, b, q);
          const double d3 = orient2(p, q, a), d4 = orient2(p, q, b);
          if (!((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) || !((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) continue;
          ++m.crossing_count;
          if (m.crossings.size() < PatchMapView::kMaxCrossingsShown)
            m.crossings.push_back(a + (b - a) * (d3 / (d3 - d4)));
          else
            m.crossings_capped = true;
        }
  }
}

// Patch p of `l` mapped onto the unit disk by both sides, as the meta-mesh stage maps it (4.2.5): the
// sides' parameters merged, the boundary points at their angles, each side's interior solved.
PatchMapView compute_patch_map(const CompatibleLayouts& l, int p, bool low_distortion) {
  PatchMapView out;
  out.patch = p;
  std::vector<MergedSide> merged;
  for (size_t i = 0; i < l.source.sides.size(); ++i)
    merged.push_back(merge_parameters(arc_parameters(l.source.region.mesh(), l.source.sides[i].path),
                                      arc_parameters(l.target.region.mesh(), l.target.sides[i].path)));
  const PatchBoundary boundary = patch_boundary(l.source.patches[p], merged);
  PatchMap source_map;
  for (int which = 0; which < 2; ++which) {
    const PatchMap m = map_patch(which == 0 ? l.source : l.target, p, boundary, merged, which,
                                 which == 1 ? &source_map : nullptr, low_distortion);
    if (which == 0) source_map = m;
    for (const auto& q : m.map.points) out.points[which].emplace_back(exact::unsnap(q.x), exact::unsnap(q.y));
    out.triangles[which] = m.map.triangles;
    // Reversed orientation in the domain, counted here from the exact coordinates (the map counts
    // the same way: not counter-clockwise).
    int flipped = 0;
    std::set<std::pair<int, int>> edges;
    for (const auto& t : m.map.triangles) {
      if (exact::orient(m.map.points[t[0]], m.map.points[t[1]], m.map.points[t[2]]) <= 0) ++flipped;
      for (int k = 0; k < 3; ++k) edges.insert(std::minmax(t[k], t[(k + 1) % 3]));
    }
    for (const auto& [a, b] : edges) out.edges[which].push_back({a, b});
    out.flipped[which] = flipped;
    out.mean_value[which] = m.mean_value;
  }
  find_crossings(out);
  return out;
}

constexpr float kMapSize = 230;  // the patch map canvas, logical pixels at UI scale 1
const ImU32 kMapSourceColour = IM_COL32(240, 120, 70, 230);
const ImU32 kMapTargetColour = IM_COL32(80, 200, 235, 200);
const ImU32 kMapCrossingColour = IM_COL32(255, 255, 255, 235);

}  // namespace

// The local stage and the layouts of every pair of one snapshot of the document (immutable once
// delivered). The snapshot owns the parent meshes every vertex handle here refers to.
struct ComponentView::Stage {
  std::unique_ptr<Document> doc;
  local::LocalStage local;
  struct Pair {
    std::optional<CompatibleLayouts> layouts;
    std::string refused;
    std::array<std::vector<FaceHandle>, 2> faces;    // parent faces of each side
    std::array<std::optional<RegionMesh>, 2> plain;  // the region of each side when there is no layout
    double seconds = 0;
    const RegionMesh& region(int s) const {
      if (layouts) return s == kSourceSide ? layouts->source.region : layouts->target.region;
      return *plain[s];
    }
    const SideLayout* layout(int s) const {
      if (!layouts) return nullptr;
      return s == kSourceSide ? &layouts->source : &layouts->target;
    }
  };
  std::vector<Pair> pairs;
  std::uint64_t revision = 0;
  const TriMesh& mesh(int s) const { return doc->model(side_enum(s)).decomposition.mesh(); }
};

// GPU data, picking buffer and gesture of one viewport.
struct ComponentView::SideView {
  MeshGpu gpu;
  std::vector<int> patch_slots, component_slots;
  std::vector<ComponentId> slot_component;
  bool slots_patches = false;
  int patch_count = 0;
  PointBuffer links, nodes, lines[4], dots[4], picks, path, live_path, hover_dot;
  // Per parent vertex on a feature: the feature pair (index into PairFeatures::pairs), for tooltips.
  std::map<int, int> feature_at;
  std::optional<local::Region> region;  // the pair's faces on the parent mesh (feature paths)
  // Picking buffer cache.
  FaceIdImage ids;
  // The current mouse gesture.
  int button = -1;
  glm::dvec2 press{0}, last{0};
  bool dragging = false;
  // What the path preview was built from.
  std::vector<VertexHandle> preview_picks;
  VertexHandle preview_hover;
  FeatureType preview_type = FeatureType::kVertex;
  bool preview_valid = false;
  std::string preview_error;  // why the picked line or loop cannot be built
  int uploaded_highlight = -2;
  // Dragging a link vertex: the layout side and the position in its path of the grabbed vertex, and
  // the vertex it would be dropped on; the link vertex under a resting mouse.
  int grab_side = -1, grab_index = -1;
  VertexHandle drop;
  std::pair<int, int> hover_link{-1, -1};
};

ComponentView::ComponentView() {
  for (auto& d : data_) d = std::make_unique<SideView>();
}

ComponentView::~ComponentView() = default;

void ComponentView::document_replaced(const Document* doc) {
  doc_ = doc;
  ++generation_;
  requested_ = ~std::uint64_t{0};
  computing_ = false;
  cancelled_ = false;
  error_.clear();
  stage_.reset();
  status_.clear();
  selected_ = -1;
  selected_name_.clear();
  uploaded_ = false;
  highlight_ = -1;
  clear_picks();
  entering_.reset();
  map_patch_ = 0;
  map_requested_.clear();
  patch_map_.reset();
  patch_map_key_.clear();
  for (int s = 0; s < 2; ++s) {
    *data_[s] = SideView();
    sides_[s] = SideState();
  }
}

bool ComponentView::ready() const {
  return doc_ && stage_ && !computing_ && error_.empty() && stage_->revision == doc_->revision();
}

int ComponentView::feature_pair_count() const {
  if (!stage_ || selected_ < 0) return 0;
  return static_cast<int>(stage_->local.pairs[selected_].pairs.size());
}

std::vector<std::string> ComponentView::assumed_pairs() const {
  std::vector<std::string> out;
  if (!stage_ || selected_ < 0) return out;
  for (const local::FeaturePair& fp : stage_->local.pairs[selected_].pairs) {
    if (fp.origin != local::Origin::kAssumed) continue;
    auto first = [&](int s, const local::Feature& f) {
      return f.path.empty() ? std::string("-") : cat(feature_type_name(f.type), " ", file_index(stage_->mesh(s), f.path.front()));
    };
    out.push_back(cat(local::rule_name(fp.rule), ": ", first(kSourceSide, fp.source), " -> ", first(kTargetSide, fp.target)));
  }
  return out;
}

void ComponentView::set_mode(PickMode m) {
  if (m == mode_) return;
  mode_ = m;
  clear_picks();
}

void ComponentView::clear_picks() {
  for (auto& p : picks_) p.clear();
  pick_error_.clear();
  for (auto& d : data_)
    if (d) d->preview_valid = false;
}

void ComponentView::select(int pair) {
  if (!stage_ || pair < 0 || pair >= static_cast<int>(stage_->pairs.size())) return;
  if (pair != selected_) {
    clear_picks();
    map_patch_ = 0;
  }
  if (pair != selected_) scroll_to_selected_ = true;
  selected_ = pair;
  selected_name_ = stage_->local.pairs[pair].name;
  uploaded_ = false;
  highlight_ = -1;
  upload_pair();
  frame_cameras();
}

// ---- The stage, on the worker ----

void ComponentView::sync(FrameContext& ctx) {
  if (!ctx.doc) return;
  if (doc_ != ctx.doc) document_replaced(ctx.doc);
  if (requested_ != ctx.doc->revision()) request_stage(ctx);
}

void ComponentView::request_stage(FrameContext& ctx) {
  requested_ = ctx.doc->revision();
  computing_ = true;
  cancelled_ = false;
  const Project project = ctx.doc->project();
  const fs::path base = ctx.doc->base_dir();
  const std::string name = ctx.doc->name();
  const std::uint64_t revision = ctx.doc->revision();
  ctx.worker->submit(
      "component-stage", "Computing local features and patch layouts",
      [this, project, base, name, revision, generation = generation_](Worker::Progress& progress) -> Worker::Finish {
        // Superseded (an edit) or cancelled: stop between the steps and between pairs; the result
        // is dropped either way.
        auto stage = std::make_shared<Stage>();
        stage->revision = revision;
        stage->doc = std::make_unique<Document>(Document::from_project(project, base, name));
        if (progress.superseded) return {};
        const Document& doc = *stage->doc;
        const GlobalStage global = compute_global(doc);
        if (progress.superseded) return {};
        stage->local = local::compute_local(doc, global);
        const size_t n = stage->local.pairs.size();
        stage->pairs.resize(n);
        for (size_t i = 0; i < n && !progress.superseded; ++i) {
          const local::PairFeatures& pf = stage->local.pairs[i];
          Stage::Pair& out = stage->pairs[i];
          const auto start = std::chrono::steady_clock::now();
          try {
            out.layouts.emplace(build_compatible_layouts(local::to_layout_input(doc, pf)));
          } catch (const Error& e) {
            out.layouts.reset();
            out.refused = e.what();
          }
          out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          for (int s = 0; s < 2; ++s) {
            const Decomposition& dec = doc.model(side_enum(s)).decomposition;
            const auto& comps = pf.components(side_enum(s));
            const std::set<ComponentId> wanted(comps.begin(), comps.end());
            const auto& labels = dec.face_labels();
            for (size_t f = 0; f < labels.size(); ++f)
              if (wanted.count(labels[f])) out.faces[s].push_back(dec.mesh().face_handle(static_cast<int>(f)));
            if (!out.layouts) out.plain[s].emplace(dec.mesh(), out.faces[s]);
          }
          progress.fraction = static_cast<float>(i + 1) / static_cast<float>(n);
        }
        return [this, stage, generation] {
          if (generation != generation_) return;  // computed for a document no longer shown
          stage_ = stage;
          computing_ = false;
          error_.clear();
          stage_arrived();
        };
      },
      [this, generation = generation_, error = ctx.error](const std::string& message) {
        if (generation != generation_) return;
        computing_ = false;
        error_ = message;
        error(cat("Component view: the local stage failed: ", message));
      });
}

void ComponentView::cancel_stage(FrameContext& ctx) {
  if (!computing_) return;
  ctx.worker->cancel("component-stage", "Cancelling the local stage", [this, generation = generation_] {
    if (generation != generation_) return;
    computing_ = false;
    cancelled_ = true;
    stage_.reset();
    status_.clear();
    selected_ = -1;
    uploaded_ = false;
    patch_map_.reset();
    patch_map_key_.clear();
    map_requested_.clear();
  });
}

void ComponentView::stage_arrived() {
  status_.clear();
  for (size_t i = 0; i < stage_->pairs.size(); ++i) {
    const local::PairFeatures& pf = stage_->local.pairs[i];
    const Stage::Pair& p = stage_->pairs[i];
    ComponentPairStatus st;
    st.name = pf.name;
    st.user = pf.count(local::Origin::kUser);
    st.implied = pf.count(local::Origin::kImplied);
    st.assumed = pf.count(local::Origin::kAssumed);
    st.compatible = p.layouts.has_value();
    st.refused = p.refused;
    st.seconds = p.seconds;
    for (const auto& pot : pf.potential) st.blocking += pot.blocks_layout ? 1 : 0;
    if (p.layouts) {
      st.patches = static_cast<int>(p.layouts->source.patches.size());
      st.links = p.layouts->first_tree_links + p.layouts->second_tree_links + p.layouts->splitting_links +
                 p.layouts->hinted_links;
      st.refinement_vertices = p.layouts->source.region.added_vertices() + p.layouts->target.region.added_vertices();
    }
    status_.push_back(std::move(st));
  }
  // Keep the selected pair by name; else the first.
  int found = -1;
  for (size_t i = 0; i < status_.size(); ++i)
    if (status_[i].name == selected_name_) found = static_cast<int>(i);
  const bool same = found >= 0;
  if (!same) {
    clear_picks();
    map_patch_ = 0;
  }
  selected_ = found >= 0 ? found : (status_.empty() ? -1 : 0);
  selected_name_ = selected_ >= 0 ? status_[selected_].name : std::string();
  uploaded_ = false;
  highlight_ = -1;
  // Picks refer to the previous snapshot's meshes: the same vertices (same decomposition), but they
  // must lie in the pair's region.
  if (selected_ >= 0) {
    for (int s = 0; s < 2; ++s) {
      const RegionMesh& region = stage_->pairs[selected_].region(s);
      std::erase_if(picks_[s], [&](VertexHandle v) {
        return !v.is_valid() || v.idx() >= static_cast<int>(stage_->mesh(s).n_vertices()) ||
               !region.region_vertex(v).is_valid();
      });
    }
    upload_pair();
    if (!same) frame_cameras();
  }
}

// ---- GPU data of the selected pair ----

void ComponentView::upload_pair() {
  if (!stage_ || selected_ < 0 || !renderer_) return;
  const Stage::Pair& p = stage_->pairs[selected_];
  const local::PairFeatures& pf = stage_->local.pairs[selected_];
  for (int s = 0; s < 2; ++s) {
    SideView& d = *data_[s];
    const RegionMesh& region = p.region(s);
    const TriMesh& mesh = region.mesh();
    const TriMesh& parent = stage_->mesh(s);
    const Decomposition& dec = stage_->doc->model(side_enum(s)).decomposition;
    d.gpu.upload_geometry(mesh);
    d.ids.invalidate();
    d.preview_valid = false;
    d.region.emplace(parent, p.faces[s]);
    // Slots: by patch (layout), or by component.
    d.patch_slots.assign(mesh.n_faces(), 0);
    d.component_slots.assign(mesh.n_faces(), 0);
    d.slot_component.clear();
    std::map<ComponentId, int> slot_of;
    for (ComponentId c : pf.components(side_enum(s))) {
      slot_of[c] = static_cast<int>(d.slot_component.size());
      d.slot_component.push_back(c);
    }
    const SideLayout* layout = p.layout(s);
    d.patch_count = layout ? static_cast<int>(layout->patches.size()) : 0;
    for (auto f : mesh.faces()) {
      const FaceHandle pfh = region.parent_face(f);
      const ComponentId c = pfh.is_valid() ? dec.component_of(pfh) : -1;
      auto it = slot_of.find(c);
      d.component_slots[f.idx()] = it == slot_of.end() ? 0 : it->second;
      d.patch_slots[f.idx()] = layout && f.idx() < static_cast<int>(layout->face_patch.size())
                                   ? std::max(0, layout->face_patch[f.idx()])
                                   : d.component_slots[f.idx()];
    }
    d.slots_patches = show_patches_ && layout;
    d.gpu.upload_face_slots(d.slots_patches ? d.patch_slots : d.component_slots);
    // The layout: inter-links as lines, nodes as points.
    std::vector<glm::vec3> links, nodes;
    if (layout) {
      for (const auto& side : layout->sides)
        if (side.kind == SideKind::kInterLink) add_path(mesh, side.path, false, links);
      for (auto v : layout->nodes) nodes.push_back(to_vec3(mesh.point(v)));
    }
    d.links.upload(links);
    d.nodes.upload(nodes);
    d.uploaded_highlight = -2;
  }
  uploaded_ = true;
}

void ComponentView::upload_preview() {
  if (!stage_ || selected_ < 0) return;
  const local::PairFeatures& pf = stage_->local.pairs[selected_];
  for (int s = 0; s < 2; ++s) {
    SideView& d = *data_[s];
    const TriMesh& parent = stage_->mesh(s);
    // Features, by origin (the highlighted pair apart).
    if (d.uploaded_highlight != highlight_) {
      d.uploaded_highlight = highlight_;
      std::vector<glm::vec3> lines[4], dots[4];
      d.feature_at.clear();
      for (size_t i = 0; i < pf.pairs.size(); ++i) {
        const local::FeaturePair& fp = pf.pairs[i];
        const local::Feature& f = s == kSourceSide ? fp.source : fp.target;
        const int k = static_cast<int>(i) == highlight_ ? 3 : static_cast<int>(fp.origin);
        if (f.type == FeatureType::kVertex) {
          for (auto v : f.path) dots[k].push_back(to_vec3(parent.point(v)));
        } else {
          add_path(parent, f.path, f.type == FeatureType::kLoop, lines[k]);
          if (f.type == FeatureType::kLine && !f.path.empty()) {
            dots[k].push_back(to_vec3(parent.point(f.path.front())));
            dots[k].push_back(to_vec3(parent.point(f.path.back())));
          }
        }
        for (auto v : f.path) d.feature_at.try_emplace(v.idx(), static_cast<int>(i));
      }
      for (int k = 0; k < 4; ++k) {
        d.lines[k].upload(lines[k]);
        d.dots[k].upload(dots[k]);
      }
    }
    // Picks and the live path preview (the dihedral-cost paths the feature will take, 4.2.1).
    VertexHandle hover = d.dragging ? VertexHandle() : sides_[s].hover;
    const FeatureType type = mode_ == PickMode::kLink ? FeatureType::kLine : type_[s];
    if (d.preview_valid && d.preview_picks == picks_[s] && d.preview_hover == hover && d.preview_type == type) continue;
    d.preview_valid = true;
    d.preview_picks = picks_[s];
    d.preview_hover = hover;
    d.preview_type = type;
    d.preview_error.clear();
    std::vector<glm::vec3> dots, fixed, live;
    for (auto v : picks_[s]) dots.push_back(to_vec3(parent.point(v)));
    if (type != FeatureType::kVertex && d.region && !picks_[s].empty()) {
      const auto& pk = picks_[s];
      std::string problem;
      if (pk.size() >= 2) {
        try {
          if (type == FeatureType::kLoop && pk.size() >= 2)
            add_path(parent, local::loop_through(*d.region, pk, side_label(s)), true, fixed);
          else
            add_path(parent, local::line_through(*d.region, pk, side_label(s)), false, fixed);
        } catch (const Error& e) {
          problem = e.what();
          for (size_t i = 0; i + 1 < pk.size(); ++i)
            add_path(parent, local::feature_path(*d.region, {pk[i]}, {pk[i + 1]}), false, fixed);
        }
      }
      d.preview_error = problem;
      if (hover.is_valid() && hover != pk.back() && d.region->contains(hover)) {
        add_path(parent, local::feature_path(*d.region, {pk.back()}, {hover}), false, live);
        if (type == FeatureType::kLoop && pk.size() >= 2)
          add_path(parent, local::feature_path(*d.region, {hover}, {pk.front()}), false, live);
      }
    }
    d.picks.upload(dots);
    d.path.upload(fixed);
    d.live_path.upload(live);
  }
}

void ComponentView::frame_cameras() {
  if (!stage_ || selected_ < 0) return;
  for (int s = 0; s < 2; ++s) {
    const TriMesh& mesh = stage_->pairs[selected_].region(s).mesh();
    std::vector<glm::dvec3> points;
    points.reserve(mesh.n_vertices());
    for (auto v : mesh.vertices()) {
      const auto& p = mesh.point(v);
      points.emplace_back(p[0], p[1], p[2]);
    }
    if (points.empty()) continue;
    const glm::vec2 size = sides_[s].rect.size();
    sides_[s].camera.reset_orientation();
    sides_[s].camera.frame(points, size.y > 1 ? size.x / size.y : 1.0);
  }
}

// ---- Picking ----

void ComponentView::ensure_ids(int s) {
  SideView& d = *data_[s];
  if (!renderer_ || !uploaded_) return;
  const glm::vec2 size = sides_[s].rect.size() * pixel_scale_;
  const Size px{std::max(1, static_cast<int>(std::lround(size.x))), std::max(1, static_cast<int>(std::lround(size.y)))};
  d.ids.update(*renderer_, px, sides_[s].camera, d.gpu);
}

int ComponentView::face_at(int s, const glm::dvec2& window_position) {
  if (!stage_ || selected_ < 0 || !uploaded_) return -1;
  const glm::dvec2 vp(std::max(1.0f, sides_[s].rect.size().x), std::max(1.0f, sides_[s].rect.size().y));
  const glm::dvec2 local = window_position - glm::dvec2(sides_[s].rect.min);
  if (local.x < 0 || local.y < 0 || local.x >= vp.x || local.y >= vp.y) return -1;
  ensure_ids(s);
  const SideView& d = *data_[s];
  const std::uint32_t id = d.ids.at(static_cast<int>(local.x * pixel_scale_), static_cast<int>(local.y * pixel_scale_));
  if (id == 0 || id > stage_->pairs[selected_].region(s).mesh().n_faces()) return -1;
  return static_cast<int>(id - 1);
}

VertexHandle ComponentView::pick_vertex(int s, const glm::dvec2& window_position) {
  const int face = face_at(s, window_position);
  if (face < 0) return VertexHandle();
  const glm::dvec2 vp(std::max(1.0f, sides_[s].rect.size().x), std::max(1.0f, sides_[s].rect.size().y));
  const glm::dvec2 local = window_position - glm::dvec2(sides_[s].rect.min);
  const RegionMesh& region = stage_->pairs[selected_].region(s);
  const TriMesh& mesh = region.mesh();
  // The face's corner nearest to the pixel that is a vertex of the parent mesh (not a refinement one).
  VertexHandle best;
  double best_distance = std::numeric_limits<double>::infinity();
  for (auto v : mesh.fv_range(mesh.face_handle(face))) {
    const VertexHandle p = region.parent_vertex(v);
    if (!p.is_valid()) continue;
    const auto& q = mesh.point(v);
    if (auto at = sides_[s].camera.project(glm::dvec3(q[0], q[1], q[2]), vp)) {
      const double dist = glm::length(*at - local);
      if (dist < best_distance) best_distance = dist, best = p;
    }
  }
  return best;
}

std::optional<glm::dvec2> ComponentView::vertex_position(int s, VertexHandle v) const {
  if (!stage_ || selected_ < 0 || !v.is_valid()) return std::nullopt;
  if (!stage_->pairs[selected_].region(s).region_vertex(v).is_valid()) return std::nullopt;
  const auto& p = stage_->mesh(s).point(v);
  const glm::dvec2 vp(std::max(1.0f, sides_[s].rect.size().x), std::max(1.0f, sides_[s].rect.size().y));
  auto at = sides_[s].camera.project(glm::dvec3(p[0], p[1], p[2]), vp);
  if (!at) return std::nullopt;
  return glm::dvec2(sides_[s].rect.min) + *at;
}

VertexHandle ComponentView::free_vertex_near_centre(int s) {
  if (!stage_ || selected_ < 0) return VertexHandle();
  const glm::dvec2 c(sides_[s].rect.centre());
  const SideView& d = *data_[s];
  // Spiral out from the centre until a vertex without a feature on it and off the boundary shows.
  for (int r = 0; r < 200; r += 4)
    for (int a = 0; a < 8; ++a) {
      const double t = a * 0.785398;
      const VertexHandle v = pick_vertex(s, c + glm::dvec2(std::cos(t), std::sin(t)) * double(r));
      if (!v.is_valid() || d.feature_at.count(v.idx())) continue;
      if (d.region && d.region->on_boundary(v)) continue;
      auto at = vertex_position(s, v);
      if (!at || pick_vertex(s, *at) != v) continue;  // hidden, or not the nearest corner at its own pixel
      return v;
    }
  return VertexHandle();
}

std::pair<int, int> ComponentView::link_vertex_at(int s, const glm::dvec2& window_position, double radius) {
  if (!stage_ || selected_ < 0 || !uploaded_ || !show_patches_) return {-1, -1};
  const SideLayout* layout = stage_->pairs[selected_].layout(s);
  if (!layout) return {-1, -1};
  const TriMesh& mesh = layout->region.mesh();
  const glm::dvec2 vp(std::max(1.0f, sides_[s].rect.size().x), std::max(1.0f, sides_[s].rect.size().y));
  std::pair<int, int> best{-1, -1};
  double best_distance = radius;
  for (size_t i = 0; i < layout->sides.size(); ++i) {
    const LayoutSide& side = layout->sides[i];
    if (side.kind != SideKind::kInterLink) continue;
    for (size_t k = 1; k + 1 < side.path.size(); ++k) {
      const auto& q = mesh.point(side.path[k]);
      const auto at = sides_[s].camera.project(glm::dvec3(q[0], q[1], q[2]), vp);
      if (!at) continue;
      const glm::dvec2 w = glm::dvec2(sides_[s].rect.min) + *at;
      const double distance = glm::length(w - window_position);
      if (distance >= best_distance) continue;
      // Visible: the face under its pixel is one of its own.
      const int f = face_at(s, w);
      bool own = false;
      for (auto fh : mesh.vf_range(side.path[k])) own |= fh.idx() == f;
      if (!own) continue;
      best_distance = distance;
      best = {static_cast<int>(i), static_cast<int>(k)};
    }
  }
  return best;
}

std::vector<VertexHandle> ComponentView::link_vertices(int s) {
  std::vector<VertexHandle> out;
  if (!stage_ || selected_ < 0) return out;
  const SideLayout* layout = stage_->pairs[selected_].layout(s);
  if (!layout) return out;
  for (const LayoutSide& side : layout->sides) {
    if (side.kind != SideKind::kInterLink || side.hint >= 0) continue;
    for (size_t k = 1; k + 1 < side.path.size(); ++k) {
      const VertexHandle p = layout->region.parent_vertex(side.path[k]);
      if (!p.is_valid()) continue;
      const auto at = vertex_position(s, p);
      if (!at) continue;
      const auto [i, j] = link_vertex_at(s, *at, 1.5);
      if (i >= 0 && layout->region.parent_vertex(layout->sides[i].path[j]) == p) out.push_back(p);
    }
  }
  return out;
}

VertexHandle ComponentView::free_vertex_beside(int s, VertexHandle v) {
  if (!stage_ || selected_ < 0 || !v.is_valid()) return VertexHandle();
  const SideLayout* layout = stage_->pairs[selected_].layout(s);
  if (!layout) return VertexHandle();
  const RegionMesh& region = layout->region;
  const TriMesh& mesh = region.mesh();
  const VertexHandle rv = region.region_vertex(v);
  if (!rv.is_valid()) return VertexHandle();
  std::set<int> on_side;
  for (const LayoutSide& side : layout->sides)
    for (auto w : side.path) on_side.insert(w.idx());
  for (auto w : mesh.vv_range(rv)) {
    const VertexHandle p = region.parent_vertex(w);
    if (on_side.count(w.idx()) || mesh.is_boundary(w) || !p.is_valid()) continue;
    const auto at = vertex_position(s, p);
    if (at && pick_vertex(s, *at) == p) return p;
  }
  return VertexHandle();
}

bool ComponentView::dragging_link(int s) const {
  return data_[s]->dragging && data_[s]->grab_side >= 0;
}

void ComponentView::click_vertex(int s, VertexHandle v) {
  if (!stage_ || selected_ < 0 || !v.is_valid()) return;
  if (!stage_->pairs[selected_].region(s).region_vertex(v).is_valid()) return;
  pick_error_.clear();
  if (file_index(stage_->mesh(s), v) < 0) {
    pick_error_ = "this vertex was created by Metamorph and has no index in the mesh file; pick another one";
    return;
  }
  last_side_ = s;
  auto& pk = picks_[s];
  if (mode_ == PickMode::kLink && s == kSourceSide && pk.empty()) {
    // The link starts at a layout node: snap to the nearest node in the window.
    if (const SideLayout* layout = stage_->pairs[selected_].layout(s)) {
      const auto at = vertex_position(s, v);
      double best = 14.0 * ctx_.ui_scale;
      for (auto n : layout->nodes) {
        const VertexHandle p = layout->region.parent_vertex(n);
        auto q = vertex_position(s, p);
        if (at && q && glm::length(*q - *at) < best) best = glm::length(*q - *at), v = p;
      }
    }
  }
  if (mode_ == PickMode::kFeature && type_[s] == FeatureType::kVertex) {
    pk = {v};
    return;
  }
  if (!pk.empty() && pk.back() == v) return;
  pk.push_back(v);
}

// ---- Edits ----

void ComponentView::pair_picks(FrameContext& ctx) {
  if (!stage_ || selected_ < 0 || !ctx.actions) return;
  FeaturePairSpec spec;
  for (int s = 0; s < 2; ++s) {
    const size_t need = type_[s] == FeatureType::kVertex ? 1 : type_[s] == FeatureType::kLine ? 2 : 3;
    if (picks_[s].size() < need || (type_[s] == FeatureType::kVertex && picks_[s].size() != 1)) {
      ctx.error(cat("Pair: the ", side_label(s), " feature (", feature_type_name(type_[s]), ") needs ",
                    need == 1 ? "one picked vertex" : cat("at least ", need, " picked vertices"), "; it has ",
                    picks_[s].size()));
      return;
    }
    FeatureSpec& f = s == kSourceSide ? spec.source : spec.target;
    f.type = type_[s];
    for (auto v : picks_[s]) f.vertices.push_back(file_index(stage_->mesh(s), v));
  }
  ctx.push(
      Action::execute(std::make_unique<AddFeaturePairCommand>(spec), [this, message = ctx.message](const Command& c) {
        clear_picks();
        message(c.name());
      }));
}

void ComponentView::add_link(FrameContext& ctx) {
  if (!stage_ || selected_ < 0 || !ctx.actions) return;
  if (picks_[kSourceSide].size() < 2) {
    ctx.error(
        "Add link: pick two feature vertices on the source (and optionally vertices between them on either side)");
    return;
  }
  LayoutLinkSpec link;
  link_names(link);
  const TriMesh& source = stage_->mesh(kSourceSide);
  const auto& sp = picks_[kSourceSide];
  link.from = file_index(source, sp.front());
  link.to = file_index(source, sp.back());
  for (size_t i = 1; i + 1 < sp.size(); ++i) link.source_via.push_back(file_index(source, sp[i]));
  for (auto v : picks_[kTargetSide]) link.target_via.push_back(file_index(stage_->mesh(kTargetSide), v));
  ctx.push(
      Action::execute(std::make_unique<AddLayoutLinkCommand>(link), [this, message = ctx.message](const Command& c) {
        clear_picks();
        message(c.name());
      }));
}

bool ComponentView::link_names(LayoutLinkSpec& link) const {
  if (!stage_ || selected_ < 0) return false;
  const local::PairFeatures& pf = stage_->local.pairs[selected_];
  for (int s = 0; s < 2; ++s) {
    const Decomposition& dec = stage_->doc->model(side_enum(s)).decomposition;
    // The pair is named by the components of its G_st node (the merged-back ones left out).
    std::vector<std::string>& names = s == kSourceSide ? link.source : link.target;
    names.clear();
    const auto& comps = pf.components(side_enum(s));
    const auto& merged = s == kSourceSide ? pf.merged_source : pf.merged_target;
    for (ComponentId c : comps)
      if (std::find(merged.begin(), merged.end(), c) == merged.end())
        if (const Component* x = dec.find(c)) names.push_back(x->name);
  }
  return true;
}

// A dragged link vertex dropped on `through`: the link (layout side `layout_side`, the same on both
// sides) is added to the project as a layout link between its nodes that passes through the vertex.
void ComponentView::reroute_link(FrameContext& ctx, int s, int layout_side, VertexHandle through) {
  if (!stage_ || selected_ < 0 || !ctx.actions) return;
  const Stage::Pair& p = stage_->pairs[selected_];
  if (!p.layouts || layout_side < 0 || layout_side >= static_cast<int>(p.layouts->source.sides.size())) return;
  const LayoutSide& side = p.layout(s)->sides[layout_side];
  if (!through.is_valid()) {
    ctx.error("Move link vertex: drop it on a vertex of the pair");
    return;
  }
  if (side.hint >= 0) {
    ctx.error(
        "Move link vertex: this link is one of the project's layout links; remove it under Layout links and add it "
        "again through the vertex");
    return;
  }
  const int file = file_index(stage_->mesh(s), through);
  if (file < 0) {
    ctx.error("Move link vertex: that vertex was created by Metamorph and has no index in the mesh file; drop it on "
              "another one");
    return;
  }
  LayoutLinkSpec link;
  link_names(link);
  const SideLayout& source = p.layouts->source;
  link.from = file_index(stage_->mesh(kSourceSide), source.region.parent_vertex(source.nodes[side.from]));
  link.to = file_index(stage_->mesh(kSourceSide), source.region.parent_vertex(source.nodes[side.to]));
  (s == kSourceSide ? link.source_via : link.target_via).push_back(file);
  ctx.push(Action::execute(std::make_unique<AddLayoutLinkCommand>(link),
                           [message = ctx.message, file, s](const Command& c) {
                             message(cat(c.name(), ": the link now passes through ", side_label(s), " vertex ", file));
                           }));
}

void ComponentView::enter(int s, const std::string& component) {
  entering_ = std::make_pair(s, component);
  if (ready()) resolve_enter(ctx_);
}

void ComponentView::resolve_enter(FrameContext& ctx) {
  if (!entering_ || !stage_) return;
  const auto [s, name] = *entering_;
  entering_.reset();
  const Decomposition& dec = stage_->doc->model(side_enum(s)).decomposition;
  for (size_t i = 0; i < stage_->local.pairs.size(); ++i)
    for (ComponentId c : stage_->local.pairs[i].components(side_enum(s)))
      if (const Component* x = dec.find(c); x && x->name == name) {
        select(static_cast<int>(i));
        return;
      }
  if (ctx.error)
    ctx.error(cat("Component view: the ", side_label(s), " component `", name,
                  "` is in no component pair; pair it with a target component in the object view first"));
}

// ---- Patch maps ----

std::string ComponentView::map_key() const {
  if (!stage_ || selected_ < 0) return {};
  return cat(generation_, "/", stage_->revision, "/", selected_, "/", map_patch_);
}

void ComponentView::set_map_patch(int patch) {
  map_patch_ = std::max(0, patch);
  if (stage_ && selected_ >= 0 && stage_->pairs[selected_].layouts)
    map_patch_ = std::min(map_patch_, static_cast<int>(stage_->pairs[selected_].layouts->source.patches.size()) - 1);
}

const PatchMapView* ComponentView::patch_map() const {
  return patch_map_ && !patch_map_key_.empty() && patch_map_key_ == map_key() ? patch_map_.get() : nullptr;
}

void ComponentView::request_patch_map(FrameContext& ctx) {
  if (!ready() || selected_ < 0 || !stage_->pairs[selected_].layouts || !ctx.worker) return;
  set_map_patch(map_patch_);
  const std::string key = map_key();
  if (key == map_requested_) return;
  map_requested_ = key;
  std::shared_ptr<const Stage> stage = stage_;
  const int pair = selected_, patch = map_patch_;
  const bool low_distortion = doc_->project().maps == "low-distortion";  // as compute_morph maps
  ctx.worker->submit(
      "component-patch-map", "Mapping a patch onto the unit disk",
      [this, stage, pair, patch, key, low_distortion, generation = generation_](Worker::Progress&) -> Worker::Finish {
        auto view =
            std::make_shared<PatchMapView>(compute_patch_map(*stage->pairs[pair].layouts, patch, low_distortion));
        view->pair = stage->local.pairs[pair].name;
        return [this, view, key, generation] {
          if (generation != generation_) return;
          patch_map_ = view;
          patch_map_key_ = key;
        };
      },
      [this, key, pair_name = stage->local.pairs[pair].name, patch, generation = generation_](const std::string& m) {
        if (generation != generation_) return;
        auto view = std::make_shared<PatchMapView>();
        view->pair = pair_name;
        view->patch = patch;
        view->error = m;
        patch_map_ = view;
        patch_map_key_ = key;
      });
}

void ComponentView::draw_patch_maps(FrameContext& ctx) {
  if (!stage_ || selected_ < 0) return;
  const Stage::Pair& p = stage_->pairs[selected_];
  section("Patch maps");
  if (!p.layouts) {
    help("The pair has no compatible layout, hence no patch maps.");
    return;
  }
  const int n = static_cast<int>(p.layouts->source.patches.size());
  int patch = map_patch_;
  ImGui::SetNextItemWidth(std::max(60.0f, ImGui::GetContentRegionAvail().x - ImGui::GetFrameHeight() - 60 * ctx.ui_scale));
  if (ImGui::SliderInt("Patch", &patch, 0, std::max(0, n - 1))) set_map_patch(patch);
  probe(ctx, "component/map-patch");
  ImGui::SameLine();
  const glm::vec3 c = patch_colour(map_patch_);
  ImGui::ColorButton("##patch-colour", ImVec4(c.r, c.g, c.b, 1), ImGuiColorEditFlags_NoTooltip);
  // The map shown: this patch's, or the last one while it is computed.
  const PatchMapView* m = patch_map_.get();
  const bool current = patch_map() != nullptr;
  if (m && (m->pair != stage_->local.pairs[selected_].name || m->patch != map_patch_)) m = nullptr;
  const float w = std::min(ImGui::GetContentRegionAvail().x, kMapSize * ctx.ui_scale);
  ImGui::SetCursorPosX(ImGui::GetCursorPosX() + std::max(0.0f, (ImGui::GetContentRegionAvail().x - w) / 2));
  const ImVec2 at = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("##patch-map", ImVec2(w, w));
  probe(ctx, "component/patch-map");
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImVec2 centre(at.x + w / 2, at.y + w / 2);
  const float r = w / 2 - 6 * ctx.ui_scale;
  draw->AddRectFilled(at, ImVec2(at.x + w, at.y + w), IM_COL32(24, 26, 31, 255), 4 * ctx.ui_scale);
  draw->AddCircle(centre, r, IM_COL32(120, 124, 132, 255), 96, 1.0f);
  if (m && m->error.empty()) {
    auto to_screen = [&](const glm::dvec2& q) {
      return ImVec2(centre.x + static_cast<float>(q.x) * r, centre.y - static_cast<float>(q.y) * r);
    };
    for (int which : {kTargetSide, kSourceSide}) {
      const ImU32 colour = which == kSourceSide ? kMapSourceColour : kMapTargetColour;
      for (const auto& e : m->edges[which])
        draw->AddLine(to_screen(m->points[which][e[0]]), to_screen(m->points[which][e[1]]), colour, 1.0f);
    }
    const float dot = 1.3f * ctx.ui_scale;
    for (const auto& q : m->crossings) {
      const ImVec2 c = to_screen(q);
      draw->AddRectFilled(ImVec2(c.x - dot, c.y - dot), ImVec2(c.x + dot, c.y + dot), kMapCrossingColour);
    }
  }
  ImGui::TextColored(ImVec4(0.94f, 0.47f, 0.27f, 1), "source");
  ImGui::SameLine(0, 4);
  ImGui::TextDisabled("and");
  ImGui::SameLine(0, 4);
  ImGui::TextColored(ImVec4(0.31f, 0.78f, 0.92f, 1), "target");
  ImGui::SameLine(0, 4);
  ImGui::TextDisabled("edges,");
  ImGui::SameLine(0, 4);
  ImGui::Text("intersections");
  ImGui::SameLine(0, 4);
  ImGui::TextDisabled("(white)");
  if (!m) {
    ImGui::TextDisabled("Mapping patch %d...", map_patch_);
  } else if (!m->error.empty()) {
    error_text(cat("The patch cannot be mapped: ", m->error));
  } else {
    for (int which : {kSourceSide, kTargetSide}) {
      const int f = m->flipped[which];
      ImGui::Text("%s: %s,", which == kSourceSide ? "Source" : "Target",
                  count(static_cast<long long>(m->triangles[which].size()), "triangle").c_str());
      ImGui::SameLine(0, 4);
      ImGui::TextColored(f == 0 ? ImVec4(0.55f, 0.9f, 0.55f, 1) : ImVec4(1.0f, 0.5f, 0.42f, 1), "%d flipped", f);
      if (!m->mean_value[which]) {
        ImGui::SameLine(0, 4);
        ImGui::TextDisabled("(uniform weights)");
      }
    }
    if (m->crossings_capped)
      ImGui::Text("%s (the first %zu drawn)", count(static_cast<long long>(m->crossing_count), "intersection point").c_str(),
                  m->crossings.size());
    else
      ImGui::Text("%s", count(static_cast<long long>(m->crossing_count), "intersection point").c_str());
    if (!current) ImGui::TextDisabled("Updating...");
  }
  if (ImGui::IsMouseHoveringRect(at, ImVec2(at.x + w, at.y + w))) {
    ImGui::BeginTooltip();
    ImGui::PushTextWrapPos(ImGui::GetFontSize() * 26);
    ImGui::TextWrapped(
        "Patch %d of each side mapped onto the same unit disk, its corners at equal angles (4.2.5); the meta-mesh "
        "stage overlays the two maps; the white dots are where a source edge crosses a target edge. A flipped "
        "triangle (orientation reversed) would break the overlay: expected 0.",
        map_patch_);
    ImGui::PopTextWrapPos();
    ImGui::EndTooltip();
  }
}

std::string ComponentView::feature_text(int s, const std::vector<VertexHandle>& path, FeatureType type) const {
  if (!stage_ || path.empty()) return "-";
  const TriMesh& mesh = stage_->mesh(s);
  if (type == FeatureType::kVertex) return cat("vertex ", file_index(mesh, path.front()));
  return cat(feature_type_name(type), " of ", count(static_cast<long long>(path.size()), "vertex", "vertices"), " from ",
             file_index(mesh, path.front()));
}

// ---- UI ----

void ComponentView::draw(FrameContext& ctx, const Rect& area, const ComponentColours& colours) {
  ctx_ = ctx;
  renderer_ = ctx.renderer;
  pixel_scale_ = ctx.pixel_scale;
  colours_ = colours;
  sync(ctx);
  if (entering_ && ready()) resolve_enter(ctx);
  if (stage_ && selected_ >= 0 && !uploaded_) upload_pair();
  request_patch_map(ctx);

  const float scale = ctx.ui_scale;
  float list_width = 290 * scale, panel_width = 380 * scale;
  const float panels_max = area.size().x * 0.5f;
  if (list_width + panel_width > panels_max) {
    const float shrink = panels_max / (list_width + panel_width);
    list_width *= shrink;
    panel_width *= shrink;
  }
  list_width = std::round(list_width);
  panel_width = std::round(panel_width);
  const Rect list{area.min, {area.min.x + list_width, area.max.y}};
  const Rect panel{{area.max.x - panel_width, area.min.y}, area.max};
  const Rect views{{list.max.x, area.min.y}, {panel.min.x, area.max.y}};
  const float half = std::floor((views.min.x + views.max.x) / 2);
  const Rect old[2] = {sides_[0].rect, sides_[1].rect};
  sides_[kSourceSide].rect = Rect{views.min, {half - 1, views.max.y}};
  sides_[kTargetSide].rect = Rect{{half + 1, views.min.y}, views.max};
  if (old[0].size() == glm::vec2(0) && stage_) frame_cameras();  // the first frame with a size

  for (int s = 0; s < 2; ++s) draw_viewport(ctx, s);
  draw_pair_list(ctx, list);
  draw_panel(ctx, panel);
  if (stage_ && selected_ >= 0 && uploaded_) upload_preview();

  const ImGuiIO& io = ImGui::GetIO();
  if (ctx.doc && !io.WantTextInput && !ImGui::IsPopupOpen("", ImGuiPopupFlags_AnyPopupId) && !io.KeyCtrl) {
    if (ImGui::IsKeyPressed(key::kEnter, false) || ImGui::IsKeyPressed(key::kKeypadEnter, false)) {
      if (mode_ == PickMode::kFeature)
        pair_picks(ctx);
      else
        add_link(ctx);
    }
    if (ImGui::IsKeyPressed(key::kEscape, false)) clear_picks();
    if (ImGui::IsKeyPressed(key::kBackspace, false) && last_side_ >= 0 && !picks_[last_side_].empty()) {
      picks_[last_side_].pop_back();
      pick_error_.clear();
    }
    if (ImGui::IsKeyPressed('F', false)) frame_cameras();
  }
}

void ComponentView::draw_viewport(FrameContext& ctx, int s) {
  SideState& st = sides_[s];
  SideView& d = *data_[s];
  const glm::vec2 size = st.rect.size();
  if (size.x < 4 || size.y < 4) return;
  const CanvasInput in = begin_canvas(s == kSourceSide ? "##component-source" : "##component-target", st.rect);
  probe(ctx, s == kSourceSide ? "component/viewport/source" : "component/viewport/target");
  const ImGuiIO& io = ImGui::GetIO();
  const bool hovered = in.hovered;
  const glm::dvec2 mouse = in.mouse, local = in.local, vp = in.size;
  if (stage_ && selected_ >= 0) {
    if (ImGui::IsItemActivated()) {
      d.button = pressed_button();
      d.press = d.last = local;
      d.dragging = false;
      // A press on a vertex inside a link grabs it (dragged, it re-routes the link; clicked, it is a pick).
      d.grab_side = d.grab_index = -1;
      if (d.button == 0) std::tie(d.grab_side, d.grab_index) = link_vertex_at(s, mouse, 7.0 * ctx.ui_scale);
    }
    if (ImGui::IsItemActive() && d.button >= 0) {
      if (!d.dragging && glm::length(local - d.press) > 4.0 * ctx.ui_scale) d.dragging = true;
      if (d.dragging && d.grab_side >= 0) {
        d.drop = pick_vertex(s, mouse);
      } else if (d.dragging) {
        drag_camera(st.camera, d.button, d.last, local, vp);
        if (link_cameras_) sides_[1 - s].camera.follow(st.camera);
        d.last = local;
      }
    }
    if (ImGui::IsItemDeactivated()) {
      if (!d.dragging && d.button == 0) {
        click_vertex(s, pick_vertex(s, glm::dvec2(st.rect.min) + d.press));
      } else if (d.dragging && d.grab_side >= 0) {
        const SideLayout* layout = stage_->pairs[selected_].layout(s);
        const VertexHandle drop = pick_vertex(s, mouse);
        const VertexHandle grabbed = layout ? layout->region.parent_vertex(layout->sides[d.grab_side].path[d.grab_index])
                                            : VertexHandle();
        if (layout && drop != grabbed) reroute_link(ctx, s, d.grab_side, drop);
      }
      d.button = -1;
      d.dragging = false;
      d.grab_side = d.grab_index = -1;
      d.drop = VertexHandle();
    }
    if (hovered && io.MouseWheel != 0) {
      st.camera.zoom(io.MouseWheel);
      if (link_cameras_) sides_[1 - s].camera.follow(st.camera);
    }
    st.hover = hovered && !ImGui::IsItemActive() ? pick_vertex(s, mouse) : VertexHandle();
    d.hover_link = hovered && !ImGui::IsItemActive() ? link_vertex_at(s, mouse, 7.0 * ctx.ui_scale)
                                                      : std::pair<int, int>{-1, -1};
  }
  // Header, and the feature under a resting mouse with its reason.
  ImDrawList* draw = ImGui::GetWindowDrawList();
  std::string header = s == kSourceSide ? "Source" : "Target";
  if (stage_ && selected_ >= 0) {
    const local::PairFeatures& pf = stage_->local.pairs[selected_];
    std::string names;
    const Decomposition& dec = stage_->doc->model(side_enum(s)).decomposition;
    for (ComponentId c : pf.components(side_enum(s)))
      if (const Component* x = dec.find(c)) names += (names.empty() ? "" : ", ") + x->name;
    header += cat("  ", names);
  }
  const ImVec2 text_size = ImGui::CalcTextSize(header.c_str());
  const float sc = ctx.ui_scale;
  draw->AddRectFilled(ImVec2(st.rect.min.x + 4 * sc, st.rect.min.y + 2.5f * sc),
                      ImVec2(st.rect.min.x + 12 * sc + text_size.x, st.rect.min.y + 7.5f * sc + text_size.y),
                      IM_COL32(20, 22, 26, 170), 4 * sc);
  draw->AddText(ImVec2(st.rect.min.x + 8 * sc, st.rect.min.y + 5 * sc), IM_COL32(230, 232, 236, 255), header.c_str());
  if (!stage_ && ctx.doc)
    draw->AddText(ImVec2(st.rect.min.x + 8 * sc, st.rect.min.y + 30 * sc), IM_COL32(200, 200, 200, 255),
                  cancelled_ ? "Cancelled" : "Computing local features...");
  // The link vertex under the mouse (a ring: it can be dragged), and the one being dragged with the
  // vertex it would be dropped on.
  if (stage_ && selected_ >= 0) {
    if (const SideLayout* layout = stage_->pairs[selected_].layout(s)) {
      const TriMesh& mesh = layout->region.mesh();
      auto screen = [&](int side, int k) -> std::optional<ImVec2> {
        const auto& q = mesh.point(layout->sides[side].path[k]);
        const auto at = st.camera.project(glm::dvec3(q[0], q[1], q[2]), vp);
        if (!at) return std::nullopt;
        return ImVec2(st.rect.min.x + float(at->x), st.rect.min.y + float(at->y));
      };
      const ImU32 ring = IM_COL32(255, 220, 60, 255);
      if (d.dragging && d.grab_side >= 0) {
        if (auto a = screen(d.grab_side, d.grab_index)) {
          draw->AddCircle(*a, 6 * sc, ring, 16, 2 * sc);
          const auto b = vertex_position(s, d.drop);
          const ImVec2 to = b ? ImVec2(float(b->x), float(b->y)) : ImVec2(float(mouse.x), float(mouse.y));
          draw->AddLine(*a, to, ring, 1.5f * sc);
          if (b) draw->AddCircleFilled(to, 5 * sc, ring);
        }
      } else if (d.hover_link.first >= 0) {
        if (auto a = screen(d.hover_link.first, d.hover_link.second)) {
          draw->AddCircle(*a, 6 * sc, ring, 16, 2 * sc);
          ImGui::SetTooltip("Drag to move this link vertex: the link is re-routed through the vertex it is dropped on");
        }
      }
    }
  }
  if (stage_ && selected_ >= 0 && hovered && st.hover.is_valid()) {
    auto it = d.feature_at.find(st.hover.idx());
    if (it != d.feature_at.end() && it->second < static_cast<int>(stage_->local.pairs[selected_].pairs.size())) {
      const local::FeaturePair& fp = stage_->local.pairs[selected_].pairs[it->second];
      ImGui::BeginTooltip();
      ImGui::TextColored(im_colour(origin_colour(fp.origin)), "%s %s pair (%s)", local::origin_name(fp.origin),
                         feature_type_name((s == kSourceSide ? fp.source : fp.target).type), local::rule_name(fp.rule));
      ImGui::PushTextWrapPos(ImGui::GetFontSize() * 28);
      ImGui::TextWrapped("%s", shown(fp.reason).c_str());
      ImGui::PopTextWrapPos();
      ImGui::TextDisabled("vertex %d", file_index(stage_->mesh(s), st.hover));
      ImGui::EndTooltip();
    }
  }
  ImGui::End();
}

void ComponentView::draw_pair_list(FrameContext& ctx, const Rect& rect) {
  ImGui::SetNextWindowPos(ImVec2(rect.min.x, rect.min.y));
  ImGui::SetNextWindowSize(ImVec2(rect.size().x, rect.size().y));
  ImGui::Begin("Component pairs##component", nullptr, kPanelFlags);
  if (!ctx.doc) {
    help("Open a project to see its component pairs.");
    ImGui::End();
    return;
  }
  if (cancelled_) {
    help("The local stage was cancelled: nothing is shown.");
    if (ImGui::SmallButton("Compute")) request_stage(ctx);
    probe(ctx, "component/stage/compute");
  } else if (computing_ || !stage_) {
    ImGui::TextDisabled("%s", stage_ ? "Updating..." : "Computing the local stage...");
    if (computing_) {
      ImGui::SameLine();
      if (ImGui::SmallButton("Cancel")) cancel_stage(ctx);
      probe(ctx, "component/stage/cancel");
    }
  }
  error_text(error_);
  help(
      "Every component pair of the complete correspondence G_st: feature pairs (user / implied / assumed) and "
      "whether a compatible patch layout exists. Select one to work on it.");
  // The list scrolls; below it the Back button and the patch maps of the selected pair.
  const float line = ImGui::GetTextLineHeightWithSpacing();
  const bool maps = stage_ && selected_ >= 0 && stage_->pairs[selected_].layouts;
  const float below = line * 2.5f + (maps ? std::min(ImGui::GetContentRegionAvail().x, kMapSize * ctx.ui_scale) + line * 7
                                          : line * 3);
  ImGui::BeginChild("##pairs", ImVec2(0, std::max(line * 5, ImGui::GetContentRegionAvail().y - below)));
  for (size_t i = 0; i < status_.size(); ++i) {
    const ComponentPairStatus& st = status_[i];
    ImGui::PushID(static_cast<int>(i));
    if (ImGui::Selectable("##pair", selected_ == static_cast<int>(i), 0,
                          ImVec2(0, ImGui::GetTextLineHeightWithSpacing() * 2))) {
      select(static_cast<int>(i));
      scroll_to_selected_ = false;  // it is in view: it was clicked
    }
    probe(ctx, cat("component/pair/", i));
    if (static_cast<int>(i) == selected_ && scroll_to_selected_) {
      ImGui::SetScrollHereY(0.5f);
      scroll_to_selected_ = false;
    }
    ImGui::SameLine(ImGui::GetStyle().ItemSpacing.x);
    ImGui::BeginGroup();
    ImGui::Text("%s", shown(st.name).c_str());
    ImGui::TextColored(im_colour(kUserColour), "%d", st.user);
    ImGui::SameLine(0, 2);
    ImGui::TextDisabled("/");
    ImGui::SameLine(0, 2);
    ImGui::TextColored(im_colour(kImpliedColour), "%d", st.implied);
    ImGui::SameLine(0, 2);
    ImGui::TextDisabled("/");
    ImGui::SameLine(0, 2);
    ImGui::TextColored(im_colour(kAssumedColour), "%d", st.assumed);
    ImGui::SameLine();
    if (st.compatible)
      ImGui::TextColored(ImVec4(0.55f, 0.9f, 0.55f, 1), "compatible, %s", count(st.patches, "patch", "patches").c_str());
    else
      ImGui::TextColored(ImVec4(1.0f, 0.5f, 0.42f, 1), "refused");
    ImGui::EndGroup();
    if (ImGui::IsItemHovered() && !st.compatible) {
      ImGui::BeginTooltip();
      ImGui::PushTextWrapPos(ImGui::GetFontSize() * 30);
      ImGui::TextWrapped("%s", shown(st.refused).c_str());
      ImGui::PopTextWrapPos();
      ImGui::EndTooltip();
    }
    ImGui::PopID();
  }
  if (stage_ && !stage_->local.inactive.empty()) {
    section("Inactive user pairs");
    for (const auto& in : stage_->local.inactive)
      error_text(cat("feature pair ", in.user_index + 1, ": ", shown(in.reason)));
  }
  ImGui::EndChild();
  ImGui::Spacing();
  if (ImGui::Button("Back to the object view")) back_ = true;
  probe(ctx, "component/back");
  draw_patch_maps(ctx);
  ImGui::End();
}

void ComponentView::draw_panel(FrameContext& ctx, const Rect& rect) {
  ImGui::SetNextWindowPos(ImVec2(rect.min.x, rect.min.y));
  ImGui::SetNextWindowSize(ImVec2(rect.size().x, rect.size().y));
  ImGui::Begin("Component pair##component-panel", nullptr, kPanelFlags);
  if (!stage_ || selected_ < 0) {
    help(stage_      ? "No component pair: pair components in the object view first."
         : cancelled_ ? "Cancelled: Compute in the pair list starts the local stage again."
                      : "Computing...");
    ImGui::End();
    return;
  }
  const ComponentPairStatus& st = status_[selected_];
  ImGui::TextColored(ImVec4(0.95f, 0.85f, 0.55f, 1), "%s", shown(st.name).c_str());
  ImGui::Text("Features: %d user, %d implied, %d assumed", st.user, st.implied, st.assumed);
  if (st.compatible)
    ImGui::TextWrapped("Layout: %s, %s, %s, %.0f ms", count(st.patches, "patch", "patches").c_str(),
                       count(st.links, "link").c_str(),
                       count(st.refinement_vertices, "refinement vertex", "refinement vertices").c_str(),
                       st.seconds * 1000);
  else
    error_text(cat("Layout refused: ", shown(st.refused)));
  ImGui::Checkbox("Patches", &show_patches_);
  probe(ctx, "component/show-patches");
  ImGui::SameLine();
  ImGui::Checkbox("Features", &show_features_);
  ImGui::SameLine();
  if (ImGui::Checkbox("Link cameras", &link_cameras_) && link_cameras_)
    sides_[kTargetSide].camera.follow(sides_[kSourceSide].camera);
  if (ImGui::Button("Frame (F)")) frame_cameras();
  draw_picking(ctx);
  draw_potential(ctx);
  draw_history(ctx);
  draw_layout(ctx);
  ImGui::End();
}

void ComponentView::draw_picking(FrameContext& ctx) {
  section("Pick");
  int mode = mode_ == PickMode::kFeature ? 0 : 1;
  if (ImGui::RadioButton("Feature pair", &mode, 0)) set_mode(PickMode::kFeature);
  probe(ctx, "component/mode/feature");
  ImGui::SameLine();
  if (ImGui::RadioButton("Layout link", &mode, 1)) set_mode(PickMode::kLink);
  probe(ctx, "component/mode/link");
  if (mode_ == PickMode::kFeature) {
    help(
        "Click vertices on each side: one for a feature vertex, two or more for a line, three or more for a loop "
        "(picks on one boundary select that boundary). Paths follow creases (dihedral cost). Enter pairs them.");
    for (int s = 0; s < 2; ++s) {
      ImGui::PushID(s);
      ImGui::Text("%s:", s == kSourceSide ? "Source" : "Target");
      for (FeatureType t : {FeatureType::kVertex, FeatureType::kLine, FeatureType::kLoop}) {
        ImGui::SameLine();
        if (ImGui::RadioButton(feature_type_name(t), type_[s] == t)) {
          type_[s] = t;
          if (t == FeatureType::kVertex && picks_[s].size() > 1) picks_[s] = {picks_[s].back()};
        }
        probe(ctx, cat("component/type/", side_label(s), "/", feature_type_name(t)));
      }
      ImGui::SameLine();
      ImGui::TextDisabled("%zu picked", picks_[s].size());
      ImGui::PopID();
    }
    const bool any = !picks_[0].empty() || !picks_[1].empty();
    ImGui::BeginDisabled(picks_[0].empty() || picks_[1].empty());
    if (ImGui::Button("Pair (Enter)")) pair_picks(ctx);
    ImGui::EndDisabled();
    probe(ctx, "component/pair-button");
    ImGui::SameLine();
    ImGui::BeginDisabled(!any);
    if (ImGui::Button("Clear (Esc)")) clear_picks();
    ImGui::EndDisabled();
  } else {
    help(
        "Click two feature vertices (layout nodes, white) on the source; clicks between them route the link through "
        "those vertices, and clicks on the target route it there. Enter adds the link; it is refused if the layouts "
        "would no longer be compatible.");
    ImGui::Text("Source: %zu picked, target: %zu picked", picks_[0].size(), picks_[1].size());
    ImGui::BeginDisabled(picks_[0].size() < 2);
    if (ImGui::Button("Add link (Enter)")) add_link(ctx);
    ImGui::EndDisabled();
    probe(ctx, "component/add-link");
    ImGui::SameLine();
    if (ImGui::Button("Clear (Esc)")) clear_picks();
  }
  error_text(pick_error_);
  for (int s = 0; s < 2; ++s) error_text(data_[s]->preview_error);
}

void ComponentView::draw_potential(FrameContext& ctx) {
  const local::PairFeatures& pf = stage_->local.pairs[selected_];
  if (pf.potential.empty()) return;
  section("Unpaired boundaries");
  help(
      "These boundaries have no counterpart yet (thesis 4.2.2). Pair each with a feature of the other side (a "
      "boundary, or a line or vertex for a component without counterpart), or leave it.");
  for (size_t i = 0; i < pf.potential.size(); ++i) {
    const local::PotentialFeature& pot = pf.potential[i];
    const int s = pot.side == Side::kSource ? kSourceSide : kTargetSide;
    const Decomposition& dec = stage_->doc->model(pot.side).decomposition;
    std::string across;
    for (ComponentId c : pot.across)
      if (const Component* x = dec.find(c)) across += (across.empty() ? "" : ", ") + x->name;
    ImGui::PushID(static_cast<int>(i));
    ImGui::Bullet();
    ImGui::TextWrapped("%s boundary with %s, %s%s", s == kSourceSide ? "Source" : "Target",
                       across.empty() ? "(open)" : across.c_str(),
                       count(static_cast<long long>(pot.loop.size()), "vertex", "vertices").c_str(),
                       pot.blocks_layout ? " - blocks the layout" : "");
    help(cat("Pair it: pick it (button) and a feature on the other side, then Pair. Leave it: ", shown(pot.note)));
    if (ImGui::SmallButton("Pick this boundary") && pot.loop.size() >= 3) {
      set_mode(PickMode::kFeature);
      type_[s] = FeatureType::kLoop;
      const size_t n = pot.loop.size();
      picks_[s] = {pot.loop[0], pot.loop[n / 3], pot.loop[2 * n / 3]};
      pick_error_.clear();
    }
    probe(ctx, cat("component/potential/", i));
    ImGui::PopID();
  }
}

void ComponentView::draw_history(FrameContext& ctx) {
  const local::PairFeatures& pf = stage_->local.pairs[selected_];
  section("Feature pairs");
  help(
      "In order: the user's, then the implied (orange) and the assumed (blue), recomputed after every change. "
      "Hover one to see it in the viewports and why it is there.");
  highlight_ = -1;
  ImGui::BeginChild("##feature-pairs", ImVec2(0, std::max(120.0f, ImGui::GetContentRegionAvail().y * 0.6f)), true);
  for (size_t i = 0; i < pf.pairs.size(); ++i) {
    const local::FeaturePair& fp = pf.pairs[i];
    ImGui::PushID(static_cast<int>(i));
    ImGui::BeginGroup();
    ImGui::TextColored(im_colour(origin_colour(fp.origin)), "%zu %s", i + 1, local::origin_name(fp.origin));
    ImGui::SameLine();
    ImGui::Text("%s %s - %s", fp.mixed() ? "mixed" : feature_type_name(fp.source.type), local::rule_name(fp.rule),
                fp.source.type == fp.target.type ? "" : feature_type_name(fp.target.type));
    ImGui::EndGroup();
    const bool hovered = ImGui::IsItemHovered();
    if (fp.origin == local::Origin::kUser && fp.user_index >= 0) {
      ImGui::SameLine();
      if (ImGui::SmallButton("Remove"))
        ctx.push(Action::execute(std::make_unique<RemoveFeaturePairCommand>(static_cast<size_t>(fp.user_index))));
      probe(ctx, cat("component/remove/", i));
    }
    if (hovered) {
      highlight_ = static_cast<int>(i);
      ImGui::BeginTooltip();
      ImGui::PushTextWrapPos(ImGui::GetFontSize() * 30);
      ImGui::TextWrapped("%s", shown(fp.reason).c_str());
      ImGui::TextDisabled("source: %s", feature_text(kSourceSide, fp.source.path, fp.source.type).c_str());
      ImGui::TextDisabled("target: %s", feature_text(kTargetSide, fp.target.path, fp.target.type).c_str());
      ImGui::PopTextWrapPos();
      ImGui::EndTooltip();
    }
    ImGui::PopID();
  }
  ImGui::EndChild();
}

void ComponentView::draw_layout(FrameContext& ctx) {
  const Stage::Pair& p = stage_->pairs[selected_];
  if (!p.layouts || !ctx.doc) return;
  section("Layout links");
  const auto& links = ctx.doc->project().layout_links;
  const local::PairFeatures& pf = stage_->local.pairs[selected_];
  std::set<std::string> mine;
  const Decomposition& dec = stage_->doc->model(Side::kSource).decomposition;
  for (ComponentId c : pf.source_components)
    if (const Component* x = dec.find(c)) mine.insert(x->name);
  bool any = false;
  for (size_t i = 0; i < links.size(); ++i) {
    if (links[i].source.empty() || !mine.count(links[i].source.front())) continue;
    any = true;
    ImGui::PushID(static_cast<int>(i));
    ImGui::Text("link %zu: %d - %d (%zu + %zu via)", i + 1, links[i].from, links[i].to, links[i].source_via.size(),
                links[i].target_via.size());
    ImGui::SameLine();
    if (ImGui::SmallButton("Remove")) ctx.push(Action::execute(std::make_unique<RemoveLayoutLinkCommand>(i)));
    probe(ctx, cat("component/remove-link/", i));
    ImGui::PopID();
  }
  for (const auto& sk : p.layouts->skipped_links) error_text(sk.reason);
  if (!any) help("None: the links are the algorithm's (4.2.4). Add one with the Layout link pick mode.");
}

// ---- Rendering ----

void ComponentView::render(Renderer& renderer, float pixel_scale) {
  renderer_ = &renderer;
  for (int s = 0; s < 2; ++s) {
    const SideState& st = sides_[s];
    SideView& d = *data_[s];
    const glm::vec2 size = st.rect.size();
    PixelRect rect{static_cast<int>(std::lround(st.rect.min.x * pixel_scale)),
                   static_cast<int>(std::lround(st.rect.min.y * pixel_scale)),
                   static_cast<int>(std::lround(size.x * pixel_scale)),
                   static_cast<int>(std::lround(size.y * pixel_scale))};
    if (rect.empty()) continue;
    std::vector<Overlay> overlays;
    const MeshGpu* mesh = nullptr;
    if (stage_ && selected_ >= 0 && uploaded_) {
      const bool patches = show_patches_ && d.patch_count > 0;
      if (patches != d.slots_patches) {
        d.slots_patches = patches;
        d.gpu.upload_face_slots(patches ? d.patch_slots : d.component_slots);
      }
      std::vector<glm::vec4> styles;
      if (patches) {
        // Patch i of the source corresponds to patch i of the target: the same colour on both sides.
        for (int p = 0; p < d.patch_count; ++p) styles.emplace_back(patch_colour(p), 0.0f);
      } else {
        for (ComponentId c : d.slot_component) {
          glm::vec3 colour(0.6f);
          if (auto it = colours_.colour[s].find(c); it != colours_.colour[s].end()) colour = it->second;
          styles.emplace_back(colour, 0.0f);
        }
      }
      if (styles.empty()) styles.emplace_back(glm::vec3(0.6f), 0.0f);
      d.gpu.upload_styles(styles);
      mesh = &d.gpu;
      const float px = pixel_scale;
      if (show_patches_) {
        overlays.push_back({&d.links, false, kLinkColour, 2.5f * px});
      }
      if (show_features_) {
        for (int k = 0; k < 4; ++k) {
          const glm::vec3 c = k == 3 ? kHighlightColour : origin_colour(static_cast<local::Origin>(k));
          overlays.push_back({&d.lines[k], false, kOutlineColour, 6.0f * px, 8e-4f});
          overlays.push_back({&d.lines[k], false, glm::vec4(c, 1), 3.5f * px, 1e-3f});
        }
        for (int k = 0; k < 4; ++k) {
          const glm::vec3 c = k == 3 ? kHighlightColour : origin_colour(static_cast<local::Origin>(k));
          overlays.push_back({&d.dots[k], true, glm::vec4(c, 1), 13.0f * px, 1.8e-3f});
        }
      }
      // Layout nodes under the feature dots (most nodes are feature vertices: their colour shows).
      if (show_patches_) overlays.push_back({&d.nodes, true, kNodeColour, 9.0f * px, 1.2e-3f});
      overlays.push_back({&d.path, false, kPickColour, 3.5f * px, 2e-3f});
      overlays.push_back({&d.live_path, false, kLivePathColour, 2.5f * px, 2e-3f});
      overlays.push_back({&d.picks, true, kPickColour, 11.0f * px, 3e-3f});
      if (st.hover.is_valid()) {
        const auto& q = stage_->mesh(s).point(st.hover);
        d.hover_dot.upload({to_vec3(q)});
        overlays.push_back({&d.hover_dot, true, glm::vec4(1, 1, 1, 1), 9.0f * px, 3e-3f});
      }
    }
    renderer.draw_viewport(rect, st.camera, mesh, SurfaceStyle{}, pixel_scale, overlays);
  }
}

}  // namespace mm::gui
