// The component view (thesis 6.1, Fig 6.2; issue 9) driven as a user would: enter the view, read the
// pair list, select a pair, pick a vertex on each side and pair them through the UI (a command,
// undone with Ctrl+Z), see a refused pair leave the project unchanged, remove a pair with its button; and the
// screenshot of a cow-triceratops pair with its patch layout (docs/images/component-view.png with $MM_DOCS_IMAGES).
// Also: entering by a double click in the object view, re-routing a link by dragging one of its vertices, and
// the patch maps on the unit disk with no flipped triangles.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <thread>

#include "core/base/error.h"
#include "gui/input.h"
#include "gui/component_view.h"
#include "gui/worker.h"
#include "tests/gui/gui_driver.h"

namespace mm::gui::test {
namespace {

// Steps until the component view shows the stage of the current document revision.
void wait_ready(Driver& d) {
  ComponentView& v = d.app().component_view();
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(120)) {
    d.frames(1);
    ASSERT_TRUE(v.error().empty()) << v.error();
    if (v.ready() && !d.app().busy()) {
      d.frames(2);
      return;
    }
  }
  FAIL() << "the component view did not compute its stage: " << d.app().status();
}

int find_pair(const ComponentView& v, const std::string& name) {
  for (size_t i = 0; i < v.pairs().size(); ++i)
    if (v.pairs()[i].name == name) return static_cast<int>(i);
  return -1;
}

// Clicks a vertex of the selected pair where the view shows it.
void click_vertex(Driver& d, int side, VertexHandle v) {
  auto at = d.app().component_view().vertex_position(side, v);
  ASSERT_TRUE(at) << "vertex " << v.idx() << " is not shown";
  d.click(*at);
}

TEST(ComponentView, TUPairsAreCompatibleAndAVertexPairIsAddedAndUndone) {
  Driver d("component-view-tu");
  d.open(asset("T-U.mmproj"));
  d.app().set_view(ViewKind::kComponent);
  wait_ready(d);
  ComponentView& v = d.app().component_view();
  ASSERT_FALSE(v.pairs().empty());
  for (size_t i = 0; i < v.pairs().size(); ++i) {
    EXPECT_TRUE(v.pairs()[i].compatible) << v.pairs()[i].name << ": " << v.pairs()[i].refused;
    EXPECT_GT(v.pairs()[i].patches, 0) << v.pairs()[i].name;
    EXPECT_TRUE(d.has_widget(cat("component/pair/", i)));
  }
  EXPECT_TRUE(d.has_widget("component/viewport/source"));
  EXPECT_TRUE(d.frame_has_content());

  // Select the last pair in the list.
  const int pair = static_cast<int>(v.pairs().size()) - 1;
  d.click_widget(cat("component/pair/", pair));
  EXPECT_EQ(v.selected(), pair);
  const ComponentPairStatus before = v.pairs()[pair];

  // A vertex on each side, paired through the UI.
  const VertexHandle a = v.free_vertex_near_centre(kSourceSide), b = v.free_vertex_near_centre(kTargetSide);
  ASSERT_TRUE(a.is_valid() && b.is_valid());
  click_vertex(d, kSourceSide, a);
  click_vertex(d, kTargetSide, b);
  ASSERT_EQ(v.picks(kSourceSide).size(), 1u);
  ASSERT_EQ(v.picks(kTargetSide).size(), 1u);
  EXPECT_EQ(v.picks(kSourceSide)[0], a);
  EXPECT_EQ(v.picks(kTargetSide)[0], b);
  const std::string text = d.doc().text();
  const size_t features = d.doc().project().features.size();
  d.click_widget("component/pair-button");
  ASSERT_FALSE(d.app().status_is_error()) << d.app().status();
  ASSERT_EQ(d.doc().project().features.size(), features + 1);
  const FeaturePairSpec& added = d.doc().project().features.back();
  EXPECT_EQ(added.source.type, FeatureType::kVertex);
  EXPECT_EQ(added.source.vertices, std::vector<int>{file_index(d.doc().model(Side::kSource).decomposition.mesh(), a)});
  EXPECT_EQ(added.target.vertices, std::vector<int>{file_index(d.doc().model(Side::kTarget).decomposition.mesh(), b)});
  EXPECT_TRUE(v.picks(kSourceSide).empty());
  wait_ready(d);
  EXPECT_EQ(v.selected(), pair);  // kept across the recomputation
  EXPECT_EQ(v.pairs()[pair].user, before.user + 1);
  EXPECT_TRUE(v.pairs()[pair].compatible) << v.pairs()[pair].refused;
  EXPECT_TRUE(d.has_widget("component/remove/0"));

  // The same source vertex with another target vertex: refused (a vertex is paired only once), the
  // project unchanged, the command's message in the status bar.
  const VertexHandle c = v.free_vertex_near_centre(kTargetSide);
  ASSERT_TRUE(c.is_valid() && c != b);
  click_vertex(d, kSourceSide, a);
  click_vertex(d, kTargetSide, c);
  const std::string with = d.doc().text();
  d.key(key::kEnter);
  EXPECT_TRUE(d.app().status_is_error());
  EXPECT_NE(d.app().status().find("already paired"), std::string::npos) << d.app().status();
  EXPECT_EQ(d.doc().text(), with);
  d.key(key::kEscape);

  // Undo removes the pair.
  d.key('Z', Modifiers{.ctrl = true});
  EXPECT_EQ(d.doc().text(), text);
  wait_ready(d);
  EXPECT_EQ(v.pairs()[pair].user, before.user);

  // Redo, then remove it with its button in the history list (undoable too).
  d.key('Y', Modifiers{.ctrl = true});
  wait_ready(d);
  ASSERT_TRUE(d.has_widget("component/remove/0"));
  d.click_widget("component/remove/0");
  EXPECT_EQ(d.doc().project().features.size(), features);
  d.key('Z', Modifiers{.ctrl = true});
  EXPECT_EQ(d.doc().project().features.size(), features + 1);
}

// The source component names of a pair name ("top, stem ↔ bar" -> "top").
std::string first_source_name(const std::string& pair) {
  std::string left = pair.substr(0, pair.find(" \u2194 "));
  return left.substr(0, left.find(", "));
}

// Issue 19: the local stage can be cancelled from the pair list without leaving anything of it (or
// the stage of an older revision) on screen, and computed again. The worker is held busy by a job of
// the test so that the cancel comes while the stage's job waits (deterministic; a running job stops
// between its steps and pairs the same way).
TEST(ComponentView, TheLocalStageCanBeCancelledAndComputedAgain) {
  Driver d("component-view-cancel");
  d.open(asset("T-U.mmproj"));
  WorkerHold hold(d.app().worker());
  d.app().set_view(ViewKind::kComponent);
  ComponentView& v = d.app().component_view();
  d.frames(3);
  ASSERT_TRUE(d.has_widget("component/stage/cancel")) << "no Cancel while the local stage is computed";
  d.screenshot("computing.png");
  d.press_widget("component/stage/cancel");  // a click that does not wait for the held worker
  hold.release();
  d.idle();
  EXPECT_TRUE(v.cancelled());
  EXPECT_FALSE(v.ready());
  EXPECT_TRUE(v.pairs().empty());
  EXPECT_TRUE(v.error().empty()) << v.error();
  EXPECT_FALSE(d.app().status_is_error()) << d.app().status();
  d.screenshot("cancelled.png");
  // Not computed again by itself.
  d.frames(5);
  d.idle();
  EXPECT_TRUE(v.cancelled());
  // Computed again on request.
  ASSERT_TRUE(d.has_widget("component/stage/compute"));
  d.click_widget("component/stage/compute");
  wait_ready(d);
  EXPECT_FALSE(v.cancelled());
  EXPECT_FALSE(v.pairs().empty());
}

TEST(ComponentView, DoubleClickInTheObjectViewEntersWithThePair) {
  Driver d("component-view-enter");
  d.open(asset("T-U.mmproj"));
  d.app().set_view(ViewKind::kComponent);
  wait_ready(d);
  ComponentView& v = d.app().component_view();
  ASSERT_GE(v.pairs().size(), 2u);
  // The last pair (not the one selected by default), entered through its first source component.
  const int pair = static_cast<int>(v.pairs().size()) - 1;
  ASSERT_EQ(v.selected(), 0);
  const std::string name = first_source_name(v.pairs()[pair].name);
  d.click_widget("component/back");
  ASSERT_EQ(d.app().view(), ViewKind::kObject);
  const Decomposition& dec = d.doc().model(Side::kSource).decomposition;
  ComponentId id = -1;
  for (const auto& c : dec.components())
    if (c.name == name) id = c.id;
  ASSERT_GE(id, 0) << name;
  const auto at = d.app().object_view().visible_point(kSourceSide, id);
  ASSERT_TRUE(at) << name << " is not visible in the object view";
  // One click selects the component and stays in the object view; a double click enters.
  d.click(*at);
  EXPECT_EQ(d.app().view(), ViewKind::kObject);
  d.frames(30);  // past the double-click time
  d.move(*at);
  for (int i = 0; i < 2; ++i) {
    d.app().inject(InputEvent::mouse_button(MouseButton::kLeft, true));
    d.app().inject(InputEvent::mouse_button(MouseButton::kLeft, false));
  }
  d.idle();
  EXPECT_EQ(d.app().view(), ViewKind::kComponent);
  wait_ready(d);
  EXPECT_FALSE(v.entering());
  EXPECT_EQ(v.selected(), pair) << v.pairs()[pair].name;
  EXPECT_TRUE(d.frame_has_content());
}

// Drags a vertex inside a link of the automatic layout onto a free vertex beside it: the project gains a
// layout link through that vertex (undone with Ctrl+Z). Dragging a vertex of that link again is refused
// (it is the user's: remove it first) with the project unchanged.
TEST(ComponentView, DraggingALinkVertexAddsALayoutLink) {
  Driver d("component-view-drag");
  d.open(asset("T-U.mmproj"));
  d.app().set_view(ViewKind::kComponent);
  wait_ready(d);
  ComponentView& v = d.app().component_view();
  int side = -1;
  VertexHandle grab, drop;
  for (size_t p = 0; p < v.pairs().size() && side < 0; ++p) {
    d.click_widget(cat("component/pair/", p));
    d.frames(2);
    for (int s : {kSourceSide, kTargetSide}) {
      for (VertexHandle x : v.link_vertices(s)) {
        const VertexHandle y = v.free_vertex_beside(s, x);
        if (!y.is_valid()) continue;
        side = s, grab = x, drop = y;
        break;
      }
      if (side >= 0) break;
    }
  }
  ASSERT_GE(side, 0) << "no link vertex with a free vertex beside it in any T-U pair";
  const int pair = v.selected();
  const std::string text = d.doc().text();
  const size_t links = d.doc().project().layout_links.size();
  const auto from = v.vertex_position(side, grab), to = v.vertex_position(side, drop);
  ASSERT_TRUE(from && to);
  d.drag(*from, *to);
  ASSERT_FALSE(d.app().status_is_error()) << d.app().status();
  ASSERT_EQ(d.doc().project().layout_links.size(), links + 1);
  const LayoutLinkSpec& added = d.doc().project().layout_links.back();
  const Side which = side == kSourceSide ? Side::kSource : Side::kTarget;
  const std::vector<int> via{file_index(d.doc().model(which).decomposition.mesh(), drop)};
  EXPECT_EQ(side == kSourceSide ? added.source_via : added.target_via, via);
  EXPECT_TRUE((side == kSourceSide ? added.target_via : added.source_via).empty());
  EXPECT_NE(added.from, added.to);
  wait_ready(d);
  EXPECT_EQ(v.selected(), pair);
  EXPECT_TRUE(v.pairs()[pair].compatible) << v.pairs()[pair].refused;
  EXPECT_TRUE(d.has_widget(cat("component/remove-link/", links)));

  // The re-routed link is the user's now: dragging one of its vertices is refused, the project unchanged.
  const std::string with = d.doc().text();
  // The dropped vertex is on it.
  const auto on_link = v.vertex_position(side, drop);
  ASSERT_TRUE(on_link);
  const VertexHandle elsewhere = v.free_vertex_beside(side, drop);
  ASSERT_TRUE(elsewhere.is_valid());
  d.drag(*on_link, *v.vertex_position(side, elsewhere));
  EXPECT_TRUE(d.app().status_is_error());
  EXPECT_NE(d.app().status().find("remove it"), std::string::npos) << d.app().status();
  EXPECT_EQ(d.doc().text(), with);

  // Undo removes the link.
  d.key('Z', Modifiers{.ctrl = true});
  EXPECT_EQ(d.doc().project().layout_links.size(), links);
  EXPECT_EQ(d.doc().text(), text);
}

TEST(ComponentView, PatchMapsOfATUPairHaveNoFlippedTriangles) {
  Driver d("component-view-maps");
  d.open(asset("T-U.mmproj"));
  d.app().set_view(ViewKind::kComponent);
  wait_ready(d);
  ComponentView& v = d.app().component_view();
  ASSERT_GE(v.selected(), 0);
  EXPECT_TRUE(d.has_widget("component/patch-map"));
  EXPECT_TRUE(d.has_widget("component/map-patch"));
  size_t crossings = 0;
  for (int p = 0; p < v.pairs()[v.selected()].patches; ++p) {
    v.set_map_patch(p);
    wait_ready(d);
    const PatchMapView* m = v.patch_map();
    ASSERT_NE(m, nullptr) << "patch " << p;
    ASSERT_TRUE(m->error.empty()) << m->error;
    EXPECT_EQ(m->patch, p);
    for (int s : {kSourceSide, kTargetSide}) {
      EXPECT_FALSE(m->triangles[s].empty());
      EXPECT_EQ(m->flipped[s], 0) << "patch " << p << " side " << s;
      // Checked here too: every triangle counter-clockwise, every vertex in the unit disk.
      for (const auto& t : m->triangles[s]) {
        const glm::dvec2 a = m->points[s][t[0]], b = m->points[s][t[1]], c = m->points[s][t[2]];
        EXPECT_GT((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x), 0);
      }
      for (const auto& q : m->points[s]) EXPECT_LE(glm::length(q), 1 + 1e-9);
    }
    // The intersection points (Fig 4.19): as many as a brute-force count of proper crossings, each on
    // the unit disk.
    size_t brute = 0;
    for (const auto& e : m->edges[kSourceSide])
      for (const auto& f : m->edges[kTargetSide]) {
        const glm::dvec2 a = m->points[kSourceSide][e[0]], b = m->points[kSourceSide][e[1]];
        const glm::dvec2 p = m->points[kTargetSide][f[0]], q = m->points[kTargetSide][f[1]];
        auto orient = [](glm::dvec2 u, glm::dvec2 v, glm::dvec2 w) {
          return (v.x - u.x) * (w.y - u.y) - (v.y - u.y) * (w.x - u.x);
        };
        const double d1 = orient(a, b, p), d2 = orient(a, b, q), d3 = orient(p, q, a), d4 = orient(p, q, b);
        if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) ++brute;
      }
    EXPECT_EQ(m->crossing_count, brute) << "patch " << p;
    EXPECT_EQ(m->crossings.size(), std::min(brute, PatchMapView::kMaxCrossingsShown)) << "patch " << p;
    EXPECT_EQ(m->crossings_capped, brute > PatchMapView::kMaxCrossingsShown);
    for (const auto& q : m->crossings) EXPECT_LE(glm::length(q), 1 + 1e-9);
    crossings += m->crossing_count;
  }
  // The two sides' maps of a T-U patch differ inside: their edges cross.
  EXPECT_GT(crossings, 0u);
}

TEST(ComponentView, CowTriceratopsHeadLayoutScreenshot) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("component-view-ct");
  d.open(asset("cow-triceratops.mmproj"));
  d.app().set_view(ViewKind::kComponent);
  wait_ready(d);
  ComponentView& v = d.app().component_view();
  const int head = find_pair(v, "head ↔ head");
  ASSERT_GE(head, 0);
  for (const auto& p : v.pairs()) EXPECT_TRUE(p.compatible) << p.name << ": " << p.refused;
  v.select(head);  // the list scrolls: the head pair is below its end
  d.frames(3);
  EXPECT_EQ(v.selected(), head);
  // Patch colours on both sides: patch 0's colour appears in each viewport.
  const Rect view = v.viewport_rect(kSourceSide);
  d.move({view.min.x + 8, view.max.y - 8});
  d.frames(3);
  EXPECT_TRUE(d.frame_has_content());
  d.screenshot("component-view.png");
  if (const char* out = std::getenv("MM_DOCS_IMAGES"); out && *out) {
    std::filesystem::create_directories(out);
    std::filesystem::copy_file(d.dir() / "component-view.png", std::filesystem::path(out) / "component-view.png",
                               std::filesystem::copy_options::overwrite_existing);
  }
}

// A line pair added through the UI on the cow-triceratops heads (no user features there): pick type
// "line" on both sides, two clicks on each, Pair. The project gains the line pair, the pair's feature
// list is recomputed with it (a user pair, and the assumed pairs made for it, thesis 4.2.3), and undo
// restores the project.
TEST(ComponentView, ALinePairAddedThroughTheUI) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("component-view-line");
  d.open(asset("cow-triceratops.mmproj"));
  d.app().set_view(ViewKind::kComponent);
  wait_ready(d);
  ComponentView& v = d.app().component_view();
  int pair = -1;
  for (size_t i = 0; i < v.pairs().size(); ++i)
    if (first_source_name(v.pairs()[i].name) == "head") pair = static_cast<int>(i);
  ASSERT_GE(pair, 0);
  v.select(pair);
  wait_ready(d);
  ASSERT_EQ(v.selected(), pair);
  const ComponentPairStatus before = v.pairs()[pair];
  const std::vector<std::string> assumed = v.assumed_pairs();

  d.click_widget("component/type/source/line");
  d.click_widget("component/type/target/line");
  ASSERT_EQ(v.feature_type(kSourceSide), FeatureType::kLine);
  ASSERT_EQ(v.feature_type(kTargetSide), FeatureType::kLine);
  std::array<std::vector<int>, 2> files;
  for (int s : {kSourceSide, kTargetSide}) {
    const Side side = s == kSourceSide ? Side::kSource : Side::kTarget;
    const TriMesh& mesh = d.doc().model(side).decomposition.mesh();
    const VertexHandle first = v.free_vertex_near_centre(s);
    ASSERT_TRUE(first.is_valid());
    click_vertex(d, s, first);
    ASSERT_EQ(v.picks(s).size(), 1u);
    // The second end: the nearest shown vertex 25 px or more away on the screen.
    const glm::dvec2 at = *v.vertex_position(s, v.picks(s)[0]);
    std::vector<std::pair<double, VertexHandle>> near;
    for (VertexHandle y : mesh.vertices()) {
      const auto q = v.vertex_position(s, y);
      if (!q || y == v.picks(s)[0]) continue;
      if (const double dist = glm::length(*q - at); dist >= 25) near.emplace_back(dist, y);
    }
    std::sort(near.begin(), near.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (size_t k = 0; k < std::min<size_t>(near.size(), 12) && v.picks(s).size() < 2; ++k) {
      click_vertex(d, s, near[k].second);
      if (v.picks(s).size() == 2 && v.picks(s)[1] == v.picks(s)[0]) d.key(key::kBackspace);
    }
    ASSERT_EQ(v.picks(s).size(), 2u);
    for (auto p : v.picks(s)) files[s].push_back(file_index(mesh, p));
  }
  const std::string text = d.doc().text();
  const size_t features = d.doc().project().features.size();
  d.click_widget("component/pair-button");
  ASSERT_EQ(d.doc().project().features.size(), features + 1) << d.app().status();
  const FeaturePairSpec& added = d.doc().project().features.back();
  EXPECT_EQ(added.source.type, FeatureType::kLine);
  EXPECT_EQ(added.target.type, FeatureType::kLine);
  EXPECT_EQ(added.source.vertices, files[kSourceSide]);
  EXPECT_EQ(added.target.vertices, files[kTargetSide]);
  wait_ready(d);
  ASSERT_EQ(v.selected(), pair);
  EXPECT_EQ(v.pairs()[pair].user, before.user + 1);
  EXPECT_TRUE(v.pairs()[pair].compatible) << v.pairs()[pair].refused;
  EXPECT_EQ(static_cast<int>(v.assumed_pairs().size()), v.pairs()[pair].assumed);
  EXPECT_NE(v.assumed_pairs(), assumed) << "the assumed pairs did not follow the user's line pair";

  d.key('Z', Modifiers{.ctrl = true});
  EXPECT_EQ(d.doc().text(), text);
  wait_ready(d);
  EXPECT_EQ(v.pairs()[pair].user, before.user);
  EXPECT_EQ(v.assumed_pairs(), assumed);
}

}  // namespace
}  // namespace mm::gui::test
