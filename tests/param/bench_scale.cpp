// Scale benchmark (issue 19): finer copies of the cow-triceratops demo, made by 1-to-4 midpoint
// subdivision of its decomposed meshes (each triangle's four children keep its component), so the
// shapes and the decomposition stay those of the demo while the triangle counts grow 4 times per
// level. Nothing generated is committed: the meshes are written into a temporary folder (or the
// folder given by --write-projects) from the demo meshes in shared/assets.
//
//   bench_scale                              Google Benchmark: load + validate, the fidelity check
//   bench_scale --write-projects DIR [L...]  writes DIR/ct-L/{source,target}.obj and project.mmproj
//                                            for the levels L (default 1 2 3) and exits; the
//                                            `metamorph-cli morph` timings of docs/performance.md
//                                            are taken on these projects.
#include <benchmark/benchmark.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <chrono>
#include <unordered_map>
#include <utility>

#include "core/mesh/load.h"
#include "core/param/fidelity.h"
#include "core/project/document.h"
#include "core/project/morph.h"
#include "core/project/project.h"

using namespace mm;
namespace fs = std::filesystem;

namespace {

const fs::path kSource = MM_SOURCE_DIR;

// A triangle soup with a component per face, as `metamorph-cli decompose` writes it.
struct GroupedMesh {
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> group;  // per triangle, index into names
  std::vector<std::string> names;
};

// The demo's meshes after its decomposition edits (shared/assets holds the third-party meshes).
std::pair<GroupedMesh, GroupedMesh> decomposed_demo() {
  Project project = read_project_file(kSource / "assets" / "cow-triceratops.mmproj");
  const Document doc = Document::from_project(std::move(project), kSource / ".." / "shared" / "assets", "cow-triceratops.mmproj");
  auto side = [&](Side s) {
    const auto& d = doc.model(s).decomposition;
    const TriMesh& m = d.mesh();
    GroupedMesh g;
    std::map<ComponentId, int> group_of;
    for (const auto& c : d.components()) {
      group_of[c.id] = static_cast<int>(g.names.size());
      g.names.push_back(c.name);
    }
    for (auto v : m.vertices()) g.positions.push_back(to_eigen(m.point(v)));
    for (auto f : m.faces()) {
      std::array<int, 3> t;
      int k = 0;
      for (auto v : m.fv_range(f)) t[k++] = v.idx();
      g.triangles.push_back(t);
      g.group.push_back(group_of.at(d.face_labels()[f.idx()]));
    }
    return g;
  };
  return {side(Side::kSource), side(Side::kTarget)};
}

// 1-to-4 midpoint subdivision: the old vertices keep their indices, each edge's midpoint follows.
GroupedMesh subdivide(const GroupedMesh& in) {
  GroupedMesh out;
  out.names = in.names;
  out.positions = in.positions;
  std::unordered_map<uint64_t, int> midpoint;
  auto mid = [&](int a, int b) {
    const uint64_t key = (static_cast<uint64_t>(std::min(a, b)) << 32) | static_cast<uint32_t>(std::max(a, b));
    auto [it, inserted] = midpoint.emplace(key, static_cast<int>(out.positions.size()));
    if (inserted) out.positions.push_back(0.5 * (in.positions[a] + in.positions[b]));
    return it->second;
  };
  for (size_t t = 0; t < in.triangles.size(); ++t) {
    const auto [a, b, c] = in.triangles[t];
    const int ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
    for (const std::array<int, 3>& child : {std::array<int, 3>{a, ab, ca}, {ab, b, bc}, {ca, bc, c}, {ab, bc, ca}}) {
      out.triangles.push_back(child);
      out.group.push_back(in.group[t]);
    }
  }
  return out;
}

void write_grouped_obj(const fs::path& path, const GroupedMesh& g) {
  std::ofstream out(path, std::ios::binary);
  char line[128];
  for (const auto& p : g.positions) out.write(line, std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z()));
  for (size_t name = 0; name < g.names.size(); ++name) {
    out << "g " << g.names[name] << "\n";
    for (size_t t = 0; t < g.triangles.size(); ++t)
      if (g.group[t] == static_cast<int>(name))
        out.write(line, std::snprintf(line, sizeof line, "f %d %d %d\n", g.triangles[t][0] + 1, g.triangles[t][1] + 1,
                                      g.triangles[t][2] + 1));
  }
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// Writes the project of subdivision level `level` into dir/ct-<level>; returns the project file.
fs::path write_level(const fs::path& dir, int level) {
  static std::map<int, std::pair<GroupedMesh, GroupedMesh>> cache;
  if (cache.empty()) cache[0] = decomposed_demo();
  for (int l = 1; l <= level; ++l)
    if (!cache.count(l)) cache[l] = {subdivide(cache[l - 1].first), subdivide(cache[l - 1].second)};
  const fs::path folder = dir / ("ct-" + std::to_string(level));
  fs::create_directories(folder);
  write_grouped_obj(folder / "source.obj", cache[level].first);
  write_grouped_obj(folder / "target.obj", cache[level].second);
  std::ifstream in(kSource / "assets" / "cow-triceratops.mmproj");
  nlohmann::json project = nlohmann::json::parse(in);
  for (const char* side : {"source", "target"}) {
    project[side]["mesh"] = std::string(side) + ".obj";
    project[side]["decomposition"] = nlohmann::json::array();
  }
  std::ofstream(folder / "project.mmproj") << project.dump(2) << "\n";
  return folder / "project.mmproj";
}

fs::path scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("metamorph-bench-scale-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

// Loading and validating the finer source mesh (`metamorph-cli info` does this and little else).
void BM_LoadValidate(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  const fs::path obj = write_level(scratch(), level).parent_path() / "source.obj";
  size_t faces = 0;
  for (auto _ : state) faces = load_mesh(obj).mesh->n_faces();
  state.counters["triangles"] = static_cast<double>(faces);
  state.counters["s_per_Mtri"] = benchmark::Counter(static_cast<double>(faces) * 1e-6 * state.iterations(),
                                                    benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_LoadValidate)->Arg(1)->Arg(2)->Arg(3)->Arg(4)->Unit(benchmark::kMillisecond)->Iterations(3);

// The whole correspondence pipeline and the fidelity check of its meta-mesh, timed separately; the
// second argument picks the meta-mesh: 0 the default (the compatible remesh), 1 the exact overlay.
void BM_MorphAndCheck(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  const fs::path file = write_level(scratch(), level);
  Project project = read_project_file(file);
  if (state.range(1) == 1) project.meta_mesh.mesh = "exact";
  const Document doc = Document::from_project(std::move(project), file.parent_path(), file.filename().string());
  double check_ms = 0, morph_ms = 0, remesh_ms = 0;
  size_t meta_vertices = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const MorphStage stage = compute_morph(doc);
    const auto t1 = std::chrono::steady_clock::now();
    const auto check = check_meta_mesh(stage.result.meta, doc.model(Side::kSource).decomposition.mesh(),
                                       doc.model(Side::kTarget).decomposition.mesh());
    const auto t2 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(check.source_max_distance);
    morph_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
    check_ms += std::chrono::duration<double, std::milli>(t2 - t1).count();
    meta_vertices = stage.result.meta.n_vertices();
    remesh_ms += stage.timings.remesh;
  }
  state.counters["morph_ms"] = morph_ms / state.iterations();
  state.counters["remesh_ms"] = remesh_ms / state.iterations();
  state.counters["check_ms"] = check_ms / state.iterations();
  state.counters["meta_vertices"] = static_cast<double>(meta_vertices);
  state.counters["source_triangles"] = static_cast<double>(doc.model(Side::kSource).decomposition.mesh().n_faces());
}
BENCHMARK(BM_MorphAndCheck)->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 3 && std::strcmp(argv[1], "--write-projects") == 0) {
    std::vector<int> levels;
    for (int i = 3; i < argc; ++i) levels.push_back(std::atoi(argv[i]));
    if (levels.empty()) levels = {1, 2, 3};
    for (int level : levels) std::cout << write_level(argv[2], level).string() << "\n";
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  fs::remove_all(scratch(), ec);
  return 0;
}
