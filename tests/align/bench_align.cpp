// Benchmark of the automatic alignment (issue 18, item 1): the cow-triceratops demo's meshes and the
// shared four-legged pair 381/382 (../shared/peer, read from there), each also subdivided once and
// twice (4x, 16x the triangles) to show that the cost beyond sampling does not grow with the mesh.
// Figures in docs/performance.md.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>

#include "core/align/align.h"
#include "core/mesh/load.h"

using namespace mm;

namespace {

// Each triangle into four (midpoints), shared edges split once.
TriMesh subdivided(const TriMesh& in) {
  TriMesh out;
  std::vector<VertexHandle> v;
  for (auto vh : in.vertices()) v.push_back(out.add_vertex(in.point(vh)));
  std::map<std::pair<int, int>, VertexHandle> mid;
  auto middle = [&](int a, int b) -> VertexHandle {
    const auto key = std::minmax(a, b);
    auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    const auto m = out.add_vertex((in.point(in.vertex_handle(a)) + in.point(in.vertex_handle(b))) * 0.5);
    mid.emplace(key, m);
    return m;
  };
  for (auto f : in.faces()) {
    int c[3], i = 0;
    for (auto vh : in.fv_range(f)) c[i++] = vh.idx();
    const auto ab = middle(c[0], c[1]), bc = middle(c[1], c[2]), ca = middle(c[2], c[0]);
    out.add_face(v[c[0]], ab, ca);
    out.add_face(ab, v[c[1]], bc);
    out.add_face(ca, bc, v[c[2]]);
    out.add_face(ab, bc, ca);
  }
  return out;
}

struct Pair {
  TriMesh source, target;
};

const Pair* pair(int which, int levels) {
  static std::map<std::pair<int, int>, std::unique_ptr<Pair>> cache;
  auto& slot = cache[{which, levels}];
  if (!slot) {
    const std::filesystem::path root = MM_SOURCE_DIR;
    const auto s = which == 0 ? root / "assets" / "cow.obj" : root.parent_path() / "shared/peer/shrec07_fourleg/381.obj";
    const auto t = which == 0 ? root / "assets" / "triceratops.obj" : root.parent_path() / "shared/peer/shrec07_fourleg/382.obj";
    if (!std::filesystem::exists(s) || !std::filesystem::exists(t)) return nullptr;
    slot = std::make_unique<Pair>(Pair{*load_mesh(s).mesh, *load_mesh(t).mesh});
    for (int k = 0; k < levels; ++k) {
      slot->source = subdivided(slot->source);
      slot->target = subdivided(slot->target);
    }
  }
  return slot.get();
}

void BM_Align(benchmark::State& state) {
  const Pair* p = pair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (!p) {
    state.SkipWithError("needs assets/cow.obj and triceratops.obj (0) or ../shared/peer (1)");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(align_meshes(p->source, p->target));
  state.counters["triangles"] = static_cast<double>(p->source.n_faces() + p->target.n_faces());
}
BENCHMARK(BM_Align)->ArgsProduct({{0, 1}, {0, 1, 2}})->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
