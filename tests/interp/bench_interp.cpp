// Benchmarks of frame evaluation (issue 7): the skeleton-guided morph of a tube into a bent tube
// (double binding, distance blending; smooth binding at 1 M) on meta-meshes of about 10 k, 100 k and 1 M vertices, on one
// and two threads, with the bytes each frame reads and writes, beside a memory-copy benchmark of the
// same run for the machine's bandwidth. Figures in docs/performance.md.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstring>
#include <map>
#include <memory>
#include <vector>

#include "core/interp/gradient.h"
#include "tests/interp/morphs.h"

using namespace mm;

namespace {

// The tube morph with about `vertices` vertices (stacks x 250 segments), built once per size.
const test::SameConnectivityMorph& morph_of(int vertices) {
  static std::map<int, std::unique_ptr<test::SameConnectivityMorph>> cache;
  auto& slot = cache[vertices];
  if (!slot) {
    const int segments = vertices >= 100000 ? 250 : 100;
    const int stacks = vertices / segments;
    slot = std::make_unique<test::SameConnectivityMorph>(test::bent_tube(0.3, M_PI / 2, 0.5, 1.0, 1.0, stacks, segments));
  }
  return *slot;
}

void run_frames(benchmark::State& state, const InterpolationSettings& settings) {
  const auto& morph = morph_of(static_cast<int>(state.range(0)));
  const int threads = static_cast<int>(state.range(1));
  FrameEvaluator evaluator = morph.evaluator(settings, {}, threads);
  std::vector<Eigen::Vector3d> out(evaluator.n_vertices());
  double t = 0.1;
  for (auto _ : state) {
    evaluator.evaluate(t, out);
    benchmark::DoNotOptimize(out.data());
    t = t > 0.85 ? 0.1 : t + 0.05;
  }
  const double bytes = static_cast<double>(evaluator.bytes_read_per_frame() + evaluator.bytes_written_per_frame());
  state.counters["vertices"] = static_cast<double>(evaluator.n_vertices());
  state.counters["MB_per_frame"] = bytes / 1e6;
  state.counters["bytes_per_second"] = benchmark::Counter(bytes, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_FrameEvaluation(benchmark::State& state) {
  InterpolationSettings settings;  // skeleton-guided, distance blending
  settings.method = InterpolationMethod::kSkeleton;
  settings.binding = BindingKind::kDouble;
  run_frames(state, settings);
}
BENCHMARK(BM_FrameEvaluation)
    ->ArgsProduct({{10000, 100000, 1000000}, {1, 2}})
    ->ArgNames({"vertices", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Smooth binding (ours): one placement per bone with a quaternion blend instead of two.
void BM_FrameEvaluationSmooth(benchmark::State& state) {
  InterpolationSettings settings;
  settings.method = InterpolationMethod::kSkeleton;
  settings.binding = BindingKind::kSmooth;
  run_frames(state, settings);
}
BENCHMARK(BM_FrameEvaluationSmooth)
    ->ArgsProduct({{1000000}, {1, 2}})
    ->ArgNames({"vertices", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The gradient-domain method (issue 17): one right-hand side and three back-substitutions per frame
// after the one-off factorisation, which the `factorise_ms` counter reports.
void BM_FrameEvaluationGradient(benchmark::State& state) {
  const auto& morph = morph_of(static_cast<int>(state.range(0)));
  const auto start = std::chrono::steady_clock::now();
  GradientMorph gradient(morph.mesh);
  const double factorise_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::vector<Eigen::Vector3d> out(gradient.n_vertices());
  double t = 0.1;
  for (auto _ : state) {
    gradient.evaluate(t, out);
    benchmark::DoNotOptimize(out.data());
    t = t > 0.85 ? 0.1 : t + 0.05;
  }
  state.counters["vertices"] = static_cast<double>(gradient.n_vertices());
  state.counters["factorise_ms"] = factorise_ms;
}
BENCHMARK(BM_FrameEvaluationGradient)
    ->ArgsProduct({{10000, 100000}})
    ->ArgNames({"vertices"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The bandwidth reference of the same run: copying 256 MiB (read + write counted).
void BM_MemoryCopy(benchmark::State& state) {
  const size_t n = size_t{256} << 20;
  std::vector<char> a(n, 1), b(n, 0);
  for (auto _ : state) {
    std::memcpy(b.data(), a.data(), n);
    benchmark::DoNotOptimize(b.data());
  }
  state.counters["bytes_per_second"] = benchmark::Counter(2.0 * static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_MemoryCopy)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
