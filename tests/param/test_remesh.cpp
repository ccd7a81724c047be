// The compatible remesh of the meta-mesh (core/param/remesh.h; issue 16): on T-U and cow-triceratops
// it is a closed manifold of the same genus within 1.5 times the vertex budget, every vertex on both
// inputs (an overlay vertex or a point of a patch map moved or added inside its patch), within the
// tolerance of both inputs, with the patch corners (feature vertices) kept, fewer slivers and fewer
// folds mid-morph.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <map>
#include <stdexcept>
#include <thread>
#include <set>
#include <tuple>

#include "core/interp/frames.h"
#include "core/interp/stage.h"
#include "core/param/fidelity.h"
#include "core/mesh/load.h"
#include "core/param/remesh.h"
#include "core/project/document.h"
#include "core/project/morph.h"
#include "tests/demo_meshes.h"
#include "tests/support.h"
#include "tests/exact_overlay.h"

using namespace mm;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

RemeshOptions options(int vertices, double tolerance, int parallel_faces = RemeshOptions{}.parallel_faces) {
  RemeshOptions o;
  o.vertices = vertices;
  o.tolerance = tolerance;
  o.parallel_faces = parallel_faces;
  return o;
}

std::vector<char> null_nodes(const MorphStage& stage) {
  std::vector<char> out;
  for (const auto& n : stage.global.common.nodes) out.push_back(n.null());
  return out;
}

using Key = std::tuple<double, double, double, double, double, double>;
Key key(const MetaMesh& m, size_t v) {
  const auto &s = m.source_position[v], &t = m.target_position[v];
  return {s.x(), s.y(), s.z(), t.x(), t.y(), t.z()};
}

// The invariants every remesh keeps, and its size against the overlay and the budget.
void check_remesh(const Document& doc, const MetaMesh& exact, const MetaMesh& meta, int budget) {
  const auto& source = doc.model(Side::kSource).decomposition.mesh();
  const auto& target = doc.model(Side::kTarget).decomposition.mesh();
  const auto before = check_meta_mesh(exact, source, target);
  const auto after = check_meta_mesh(meta, source, target);
  EXPECT_TRUE(after.closed);
  EXPECT_TRUE(after.manifold);
  EXPECT_EQ(after.genus, before.genus);
  EXPECT_LT(meta.n_vertices(), exact.n_vertices() / 4);
  EXPECT_LE(meta.n_vertices(), budget * 3 / 2);
  // Both inputs within the tolerance (0.002 of the diagonal) of the remesh at their end, and the
  // remesh's vertices on them.
  EXPECT_LE(after.source_coverage_error, 0.002);
  EXPECT_LE(after.target_coverage_error, 0.002);
  EXPECT_LT(after.source_max_distance, 1e-9);
  EXPECT_LT(after.target_max_distance, 1e-9);
  // A vertex that is still an overlay vertex has both its positions and its attributes; one that
  // moved or was added is a refinement vertex of neither input. Every patch corner of the overlay
  // survives, and every feature vertex of the remesh is an overlay vertex (features never move).
  std::map<Key, size_t> exact_vertex;
  for (size_t v = 0; v < exact.n_vertices(); ++v) exact_vertex[key(exact, v)] = v;
  std::set<size_t> kept;
  int moved = 0;
  for (size_t v = 0; v < meta.n_vertices(); ++v) {
    const auto it = exact_vertex.find(key(meta, v));
    if (it == exact_vertex.end()) {
      ++moved;
      EXPECT_EQ(meta.origin[v], MetaVertexOrigin::kRefinement) << v;
      EXPECT_EQ(meta.source_vertex[v], -1) << v;
      EXPECT_EQ(meta.target_vertex[v], -1) << v;
      EXPECT_FALSE(meta.on_feature[v]) << v;
      continue;
    }
    EXPECT_EQ(meta.on_feature[v], exact.on_feature[it->second]);
    EXPECT_EQ(meta.source_vertex[v], exact.source_vertex[it->second]);
    EXPECT_EQ(meta.target_vertex[v], exact.target_vertex[it->second]);
    kept.insert(it->second);
  }
  EXPECT_GT(moved, 0) << "the relaxation moved no vertex";
  for (size_t v = 0; v < exact.n_vertices(); ++v)
    if (exact.on_feature[v] && exact.origin[v] == MetaVertexOrigin::kBothVertices) {
      EXPECT_TRUE(kept.count(v)) << v;
    }
  // Every component keeps faces.
  EXPECT_EQ(std::set<int>(meta.face_component.begin(), meta.face_component.end()),
            std::set<int>(exact.face_component.begin(), exact.face_component.end()));
}

// The stage of a project with the remesh (its meta-mesh the remesh) and without (the overlay).
struct Both {
  MorphStage exact, remeshed;
};
// `maps`: the patch maps, empty for the project's.
Both both_stages(const std::string& asset, int budget, const std::string& maps = {}) {
  auto project = read_project_file(test::asset(asset));
  if (!maps.empty()) project.maps = maps;
  Both b;
  project.meta_mesh.mesh = "exact";
  b.exact = compute_morph(Document::from_project(project, test::asset(""), asset));
  project.meta_mesh = {"remeshed", budget, 0.002};
  b.remeshed = compute_morph(Document::from_project(project, test::asset(""), asset));
  return b;
}

// Folds at t = .25, .5 and .75 of the skeleton-guided method, which folds where the overlay's slivers
// are (the default gradient method folds on neither T-U mesh).
int mid_frame_folds(const Document& doc, const MorphStage& stage, const MetaMesh& meta) {
  auto settings = interpolation_spec(doc).settings;
  settings.method = InterpolationMethod::kSkeleton;
  auto frames = MorphFrames::of(doc, stage.global, meta, settings);
  for (const double t : {0.25, 0.5, 0.75}) frames.positions(t);
  int folds = 0;
  const auto report = frames.report();
  for (const auto& f : report["frames"]) folds += f["folds"].get<int>();
  return folds;
}

}  // namespace

TEST(Remesh, TUKeepsItsShapeAndFeaturesWithinTheBudget) {
  const auto doc = Document::open(test::asset("T-U.mmproj"));
  // On the thesis's harmonic maps: on the default low-distortion maps the remesh of T-U has about
  // as many triangles under 20 degrees as the overlay (60 / 43 % against 59 / 43 %; issue 16).
  const auto b = both_stages("T-U.mmproj", 164, "harmonic");
  EXPECT_GT(b.remeshed.remesh["collapses"].get<int>(), 0);
  EXPECT_GT(b.remeshed.remesh["moves"].get<int>(), 0);
  check_remesh(doc, b.exact.result.meta, b.remeshed.result.meta, 164);
  const auto nulls = null_nodes(b.exact);
  for (int end = 0; end < 2; ++end)
    EXPECT_LT(angle_stats(b.remeshed.result.meta, end, nulls).under_20, angle_stats(b.exact.result.meta, end, nulls).under_20 - 0.05)
        << end;
  // 2026-12-20: 2908 -> 179 vertices; mid-frame folds of the skeleton-guided method 196 -> 2.
  const int fr = mid_frame_folds(doc, b.exact, b.remeshed.result.meta), fe = mid_frame_folds(doc, b.exact, b.exact.result.meta);
  EXPECT_LT(fr, fe / 4);
}

TEST(Remesh, CowTriceratopsHasFewerSliversAndFolds) {
  MM_REQUIRE_DEMO_MESHES();
  const auto doc = Document::open(test::asset("cow-triceratops.mmproj"));
  const auto b = both_stages("cow-triceratops.mmproj", 2904);
  check_remesh(doc, b.exact.result.meta, b.remeshed.result.meta, 2904);
  const auto nulls = null_nodes(b.exact);
  for (int end = 0; end < 2; ++end)
    EXPECT_LT(angle_stats(b.remeshed.result.meta, end, nulls).under_20, angle_stats(b.exact.result.meta, end, nulls).under_20 - 0.2)
        << end;
  // 2026-12-20: 31795 -> 2673 vertices; folds at t = .25/.5/.75: 278 -> 51.
  const int fr = mid_frame_folds(doc, b.exact, b.remeshed.result.meta), fe = mid_frame_folds(doc, b.exact, b.exact.result.meta);
  EXPECT_LT(fr, fe / 2);
}

namespace {

// The overlay with its patch domains (what compute_morph remeshes) and its null nodes.
struct Overlay {
  Document doc;
  MorphStage stage;
  MetaMesh meta;
};
Overlay overlay_with_charts(const std::string& asset) {
  auto project = read_project_file(test::asset(asset));
  project.meta_mesh.mesh = "exact";
  Overlay o{Document::from_project(project, test::asset(""), asset), {}, {}};
  o.stage = compute_morph(o.doc);
  const auto [pairs, nulls] = meta_mesh_jobs(o.doc, o.stage);
  o.meta = build_meta_mesh(o.doc.model(Side::kSource).decomposition.mesh(), o.doc.model(Side::kTarget).decomposition.mesh(),
                           pairs, nulls, {}, MetaMeshMode::kOverlay, false, true)
               .meta;
  return o;
}

// Large overlays are remeshed as two regions on two threads and then the seam between them (issue
// 19). Forced on the demos, that keeps every invariant of the remesh, and the mesh is about what one
// thread makes of it: its size within a tenth, its shares of small angles within three points.
// 2026-12-22, cow-triceratops: one thread 2757 vertices, 32.5 / 32.9 % under 20 degrees; two
// threads 2846, 31.7 / 32.4 %.
void check_two_threads(const std::string& asset, int budget) {
  const auto o = overlay_with_charts(asset);
  ASSERT_NE(o.meta.charts, nullptr);
  const auto nulls = null_nodes(o.stage);
  const RemeshOptions one = options(budget, 0.002, std::numeric_limits<int>::max()), two = options(budget, 0.002, 0);
  const auto a = remesh_meta_mesh(o.meta, nulls, one), b = remesh_meta_mesh(o.meta, nulls, two);
  EXPECT_EQ(a.regions, 1);
  ASSERT_EQ(b.regions, 2);
  check_remesh(o.doc, o.meta, b.meta, budget);
  EXPECT_GT(b.splits, 0);
  EXPECT_NEAR(static_cast<double>(b.meta.n_vertices()), static_cast<double>(a.meta.n_vertices()), 0.1 * a.meta.n_vertices());
  for (int end = 0; end < 2; ++end) {
    const double one_thread = angle_stats(a.meta, end, nulls).under_20, two_threads = angle_stats(b.meta, end, nulls).under_20;
    EXPECT_LT(two_threads, one_thread + 0.03) << end;
    EXPECT_LT(two_threads, angle_stats(o.meta, end, nulls).under_20 - 0.05) << end;
  }
  // The same every time: each region is remeshed the same way whichever thread finishes first.
  const auto c = remesh_meta_mesh(o.meta, nulls, two);
  ASSERT_EQ(c.meta.n_vertices(), b.meta.n_vertices());
  EXPECT_EQ(c.meta.source_position, b.meta.source_position);
  EXPECT_EQ(c.meta.target_position, b.meta.target_position);
}

}  // namespace

TEST(Remesh, TUOnTwoThreadsIsTheMeshOfOne) { check_two_threads("T-U.mmproj", 164); }

// The remesh reports its progress on the calling thread, rising to 1, and a callback that throws
// (the editor's cancel) stops it on both threads and leaves with that exception; nothing of it
// stays, so the next remesh of the same overlay is the same as one never cancelled.
TEST(Remesh, ReportsProgressAndStopsOnBothThreadsWhenTheCallbackThrows) {
  MM_REQUIRE_DEMO_MESHES();
  const auto o = overlay_with_charts("cow-triceratops.mmproj");
  const auto nulls = null_nodes(o.stage);
  for (const int parallel_faces : {std::numeric_limits<int>::max(), 0}) {
    SCOPED_TRACE(parallel_faces);
    RemeshOptions options = ::options(2904, 0.002, parallel_faces);
    std::vector<double> seen;
    const auto caller = std::this_thread::get_id();
    bool other_thread = false;
    options.progress = [&](double done) {
      seen.push_back(done);
      other_thread = other_thread || std::this_thread::get_id() != caller;
    };
    const auto plain = remesh_meta_mesh(o.meta, nulls, options);
    EXPECT_EQ(plain.regions, parallel_faces == 0 ? 2 : 1);
    EXPECT_FALSE(other_thread);
    ASSERT_GT(seen.size(), 10u);
    EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
    EXPECT_GE(seen.front(), 0.0);
    EXPECT_DOUBLE_EQ(seen.back(), 1.0);
    for (const size_t stop_at : {size_t{1}, seen.size() / 2, seen.size() - 1}) {
      size_t calls = 0;
      options.progress = [&](double) {
        if (++calls == stop_at) throw std::runtime_error("cancelled");
      };
      EXPECT_THROW(remesh_meta_mesh(o.meta, nulls, options), std::runtime_error) << stop_at;
      EXPECT_EQ(calls, stop_at);
    }
    options.progress = {};
    const auto again = remesh_meta_mesh(o.meta, nulls, options);
    EXPECT_EQ(again.meta.source_position, plain.meta.source_position);
  }
}

TEST(Remesh, CowTriceratopsOnTwoThreadsIsTheMeshOfOne) {
  MM_REQUIRE_DEMO_MESHES();
  check_two_threads("cow-triceratops.mmproj", 2904);
}

// A vertex that carries a vertex keyframe stays a vertex of the remesh, where it was, so the keyframe
// still applies (before, the remesh could remove or move it and the keyframe was ignored).
TEST(Remesh, KeyframedVerticesStay) {
  auto project = read_project_file(test::asset("T-U.mmproj"));
  project.meta_mesh = {"remeshed", 164, 0.002};
  // Source vertices 0..19 of the T, each keyed at t = 0.5 a little above where it is.
  const auto loaded = load_mesh(test::asset("T.obj"));
  const TriMesh& T = *loaded.mesh;
  nlohmann::json vertices = nlohmann::json::array();
  for (int v = 0; v < 20; ++v) {
    const auto p = T.point(T.vertex_handle(v));
    vertices.push_back({{"frame", 0.5}, {"side", "source"}, {"vertex", v}, {"position", {p[0], p[1] + 0.1, p[2]}}});
  }
  project.keyframes = {{"vertices", vertices}};
  const auto doc = Document::from_project(project, test::asset(""), "T-U");
  const auto stage = compute_morph(doc);
  const auto& meta = stage.result.meta;
  for (int v = 0; v < 20; ++v) {
    const auto it = std::find(meta.source_vertex.begin(), meta.source_vertex.end(), v);
    ASSERT_NE(it, meta.source_vertex.end()) << "source vertex " << v << " was removed";
    const auto p = T.point(T.vertex_handle(v));
    EXPECT_EQ(meta.source_position[it - meta.source_vertex.begin()], Eigen::Vector3d(p[0], p[1], p[2])) << v;
  }
  auto frames = MorphFrames::of(doc, stage.global, meta, interpolation_spec(doc).settings);
  const auto report = frames.report();
  for (const auto& w : report["warnings"]) EXPECT_THAT(w.get<std::string>(), Not(HasSubstr("is ignored")));
}

// Without the patch domains (a meta-mesh built without keep_charts) only collapses and flips run:
// every vertex stays an overlay vertex.
TEST(Remesh, WithoutChartsEveryVertexStaysAnOverlayVertex) {
  const auto doc = test::open_exact(test::asset("T-U.mmproj"));
  const auto stage = compute_morph(doc);
  ASSERT_EQ(stage.result.meta.charts, nullptr);
  const auto r = remesh_meta_mesh(stage.result.meta, null_nodes(stage), options(164, 0.002));
  EXPECT_EQ(r.relaxed, 0);
  EXPECT_EQ(r.splits, 0);
  std::set<Key> exact;
  for (size_t v = 0; v < stage.result.meta.n_vertices(); ++v) exact.insert(key(stage.result.meta, v));
  for (size_t v = 0; v < r.meta.n_vertices(); ++v) EXPECT_TRUE(exact.count(key(r.meta, v))) << v;
  EXPECT_LE(r.meta.n_vertices(), 164u * 3 / 2);
}

TEST(Remesh, RefusesABudgetOrToleranceThatIsNotPositive) {
  const auto doc = test::open_exact(test::asset("T-U.mmproj"));
  const auto stage = compute_morph(doc);
  EXPECT_THROW(remesh_meta_mesh(stage.result.meta, null_nodes(stage), options(0, 0.002)), Error);
  EXPECT_THROW(remesh_meta_mesh(stage.result.meta, null_nodes(stage), options(100, 0.0)), Error);
}

TEST(Remesh, TheProjectSettingRoundTripsAndBadValuesAreRefused) {
  Project p;
  p.source.mesh = "a.obj";
  p.target.mesh = "b.obj";
  EXPECT_FALSE(project_to_json(p).contains("meta_mesh"));  // the default is not written
  p.meta_mesh = {"remeshed", 5000, 0.001};
  EXPECT_EQ(project_from_json(project_to_json(p), "x.mmproj").meta_mesh, p.meta_mesh);
  for (const auto& [key, value, message] : std::vector<std::tuple<std::string, nlohmann::json, std::string>>{
           {"mesh", "smooth", "x.mmproj: meta_mesh.mesh: unknown mesh \"smooth\""},
           {"vertices", -3, "x.mmproj: meta_mesh.vertices: the vertex budget is positive"},
           {"tolerance", 0.5, "x.mmproj: meta_mesh.tolerance: the tolerance is a fraction"}}) {
    auto j = project_to_json(p);
    j["meta_mesh"][key] = value;
    try {
      project_from_json(j, "x.mmproj");
      ADD_FAILURE() << key << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

// The remesh is the default (issue 16): a project that says nothing about its meta-mesh gets it.
TEST(Remesh, IsTheDefault) {
  EXPECT_EQ(Project{}.meta_mesh.mesh, "remeshed");
  const auto stage = compute_morph(Document::open(test::asset("T-U.mmproj")));
  EXPECT_EQ(stage.remesh["mesh"], "remeshed");
  EXPECT_LE(stage.result.meta.n_vertices(), 164u * 3 / 2);
  EXPECT_GT(stage.remesh["moves"].get<int>(), 0);
}

// The project's setting reaches compute_morph (and so the frame view and every export).
TEST(Remesh, ComputeMorphRemeshesWhenTheProjectSaysSo) {
  auto project = read_project_file(test::asset("T-U.mmproj"));
  project.meta_mesh.mesh = "remeshed";
  const auto stage = compute_morph(Document::from_project(project, test::asset(""), "T-U"));
  EXPECT_EQ(stage.remesh["mesh"], "remeshed");
  EXPECT_EQ(stage.remesh["budget"], 164);
  EXPECT_EQ(stage.remesh["remeshed"]["vertices"].get<size_t>(), stage.result.meta.n_vertices());
  EXPECT_LT(stage.result.meta.n_vertices(), stage.remesh["exact"]["vertices"].get<size_t>());
}
