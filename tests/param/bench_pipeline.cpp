// Benchmarks of patch partitioning (issue 5) and of the whole correspondence pipeline (issue 6).
// Figures in docs/performance.md.
#include <benchmark/benchmark.h>

#include <optional>

#include "core/mesh/load.h"
#include "core/mesh/shapes.h"
#include "core/project/morph.h"

using namespace mm;

namespace {

std::vector<FaceHandle> all_faces(const TriMesh& m) {
  std::vector<FaceHandle> f;
  for (auto fh : m.faces()) f.push_back(fh);
  return f;
}

// Vertex pairs by direction from the centre, on a Fibonacci sphere of directions.
std::vector<LayoutFeaturePair> direction_pairs(const TriMesh& a, const TriMesh& b, int n) {
  std::vector<LayoutFeaturePair> pairs;
  for (int i = 0; i < n; ++i) {
    const double z = 1 - 2 * (i + 0.5) / n, r = std::sqrt(1 - z * z), phi = i * M_PI * (3 - std::sqrt(5.0));
    const Eigen::Vector3d d(r * std::cos(phi), r * std::sin(phi), z);
    auto best = [&](const TriMesh& m) {
      VertexHandle bv;
      double bd = -2;
      for (auto v : m.vertices()) {
        const double s = to_eigen(m.point(v)).normalized().dot(d);
        if (s > bd) bd = s, bv = v;
      }
      return bv;
    };
    pairs.push_back({{FeatureType::kVertex, {best(a)}}, {FeatureType::kVertex, {best(b)}}, ""});
  }
  return pairs;
}

void BM_LayoutLargePair(benchmark::State& state) {
  // ~50 000 triangles per side: a UV sphere and a capped cylinder.
  const auto a = load_mesh_from_memory(sphere_obj(125, 201), MeshFormat::kObj, "a.obj");
  const auto b = load_mesh_from_memory(cylinder_obj(120, 208), MeshFormat::kObj, "b.obj");
  LayoutInput in{a.mesh.get(), all_faces(*a.mesh), b.mesh.get(), all_faces(*b.mesh), direction_pairs(*a.mesh, *b.mesh, 20), "large"};
  int patches = 0;
  for (auto _ : state) {
    const auto l = build_compatible_layouts(in);
    patches = static_cast<int>(l.source.patches.size());
  }
  state.counters["source_triangles"] = static_cast<double>(a.mesh->n_faces());
  state.counters["target_triangles"] = static_cast<double>(b.mesh->n_faces());
  state.counters["patches"] = patches;
}
BENCHMARK(BM_LayoutLargePair)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_Pipeline(benchmark::State& state, const char* project) {
  std::optional<Document> opened;
  try {
    opened.emplace(Document::open(std::string(MM_SOURCE_DIR) + "/assets/" + project));
  } catch (const Error& e) {  // cow-triceratops without its third-party meshes (issue 22)
    state.SkipWithError(e.what());
    return;
  }
  const Document& doc = *opened;
  MorphStage stage;
  for (auto _ : state) stage = compute_morph(doc);
  const auto& s = doc.model(Side::kSource).decomposition.mesh();
  const auto& t = doc.model(Side::kTarget).decomposition.mesh();
  state.counters["global_ms"] = stage.timings.global;
  state.counters["local_ms"] = stage.timings.local;
  state.counters["patches_ms"] = stage.timings.patches;
  state.counters["param_ms"] = stage.timings.param;
  state.counters["merge_ms"] = stage.timings.merge;
  state.counters["remesh_ms"] = stage.timings.remesh;  // the default meta-mesh is the remesh
  state.counters["meta_vertices"] = static_cast<double>(stage.result.meta.n_vertices());
  state.counters["size_ratio"] =
      static_cast<double>(stage.result.meta.n_vertices()) / static_cast<double>(s.n_vertices() + t.n_vertices());
}
BENCHMARK_CAPTURE(BM_Pipeline, TU, "T-U.mmproj")->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK_CAPTURE(BM_Pipeline, CowTriceratops, "cow-triceratops.mmproj")->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
