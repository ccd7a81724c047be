// Benchmark of the automatic parts and Auto-prepare (issue 18, items 2-4: "auto takes at most 10 s for
// two 10k-triangle meshes on 2 cores"): auto_parts on procedural creatures of 5k, 10k and 20k
// triangles (tests/creatures/creature.h, made here), and auto_prepare on a pair of plain 10k-triangle
// creatures (the target turned by 75 degrees and aligned first) and on the plain cow and triceratops
// (read from the repository's assets, which `metamorph-cli demo-assets` writes). Figures in
// docs/performance.md.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <memory>

#include "core/align/align.h"
#include "core/parts/auto_parts.h"
#include "core/project/auto_prepare.h"
#include "core/project/commands.h"
#include "core/project/document.h"
#include "core/project/project.h"
#include "tests/creatures/creature.h"

using namespace mm;

namespace {

void BM_AutoParts(benchmark::State& state) {
  const test::Creature c = test::make_creature(11, static_cast<int>(state.range(0)));
  const Decomposition whole(c.mesh, std::vector<int>(c.mesh->n_faces(), 0), {"whole"});
  size_t parts = 0;
  for (auto _ : state) {
    const AutoParts p = auto_parts(whole, whole.components().front().id);
    parts = p.parts.size();
    benchmark::DoNotOptimize(parts);
  }
  state.counters["triangles"] = static_cast<double>(c.mesh->n_faces());
  state.counters["parts"] = static_cast<double>(parts);
}
BENCHMARK(BM_AutoParts)->Arg(5000)->Arg(10000)->Arg(20000)->Unit(benchmark::kMillisecond)->Iterations(3);

// A document of two plain meshes with the target aligned, as `metamorph-cli auto` has it before it
// prepares.
std::unique_ptr<Document> aligned(const std::filesystem::path& s, const std::filesystem::path& t) {
  auto doc = std::make_unique<Document>(Document::from_meshes(s, t));
  const Alignment a = align_meshes(*doc->model(Side::kSource).loaded.mesh, *doc->model(Side::kTarget).loaded.mesh);
  doc->execute(std::make_unique<SetPlacementCommand>(Side::kTarget, a.placement, "Align"));
  return doc;
}

void BM_AutoPrepare(benchmark::State& state) {
  const std::filesystem::path root = MM_SOURCE_DIR;
  std::filesystem::path s, t;
  if (state.range(0) == 0) {
    s = root / "assets" / "cow.obj", t = root / "assets" / "triceratops.obj";
    if (!std::filesystem::exists(s) || !std::filesystem::exists(t)) {
      state.SkipWithError("the demo meshes are missing: run metamorph-cli demo-assets --from ../shared/assets --out assets");
      return;
    }
  } else {
    const auto dir = std::filesystem::temp_directory_path() / "metamorph-bench-auto";
    std::filesystem::create_directories(dir);
    s = dir / "creature-11.obj", t = dir / "creature-12-turned.obj";
    write_file_atomically(s, test::creature_obj(test::make_creature(11, 10000), false));
    write_file_atomically(t, test::creature_obj(test::turned(test::make_creature(12, 10000), Eigen::Vector3d(0.3, 1, 0.2), 75), false));
  }
  const auto doc = aligned(s, t);
  size_t pairs = 0;
  for (auto _ : state) {
    const AutoPrepared p = auto_prepare(*doc);
    pairs = p.constraints.size();
    benchmark::DoNotOptimize(pairs);
  }
  state.counters["pairs"] = static_cast<double>(pairs);
}
BENCHMARK(BM_AutoPrepare)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
