// Benchmarks of core/global (docs/performance.md, "Global correspondence (issue 3)"): constrain,
// undo, redo, merge, candidates, the validity check and the complete correspondence on random
// graphs of 10, 100 and 1000 components per mesh carrying 50 constraints.
//
// Operations that modify the tree run on a copy per iteration; only the operation itself is timed
// (manual timing), so the figures are the latency a user would see.
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>

#include "core/global/candidates.h"
#include "core/global/constraint_tree.h"
#include "core/global/correspondence.h"

using namespace mm::global;  // NOLINT: the module under test

namespace mm {
namespace {

constexpr int kConstraints = 50;

// A connected random graph of n components: a random tree plus n/4 extra connections; positions
// are random points in a 10-unit cube.
ConnectivityGraph random_graph(std::mt19937& rng, int n, const std::string& prefix) {
  ConnectivityGraph g;
  std::uniform_real_distribution<double> coord(0.0, 10.0);
  for (int i = 0; i < n; ++i)
    g.add_component(i, prefix + std::to_string(i), Eigen::Vector3d(coord(rng), coord(rng), coord(rng)));
  int next = 0;
  for (int i = 1; i < n; ++i)
    g.add_connection(prefix + "e" + std::to_string(next++), i, std::uniform_int_distribution<int>(0, i - 1)(rng));
  for (int k = 0; k < n / 4; ++k) {
    const int a = std::uniform_int_distribution<int>(0, n - 1)(rng);
    const int b = std::uniform_int_distribution<int>(0, n - 1)(rng);
    if (a != b) g.add_connection(prefix + "e" + std::to_string(next++), a, b);
  }
  return g;
}

// A connected group grown from a random component, of 1 to max(1, n/8) components: what a user
// selects with a few clicks.
std::vector<ComponentId> random_group(std::mt19937& rng, const ConnectivityGraph& g) {
  const int n = g.component_count();
  const int size = std::uniform_int_distribution<int>(1, std::max(1, n / 8))(rng);
  std::vector<ComponentId> group{std::uniform_int_distribution<int>(0, n - 1)(rng)};
  for (int tries = 0; tries < 8 * size && static_cast<int>(group.size()) < size; ++tries) {
    const ComponentId from = group[std::uniform_int_distribution<std::size_t>(0, group.size() - 1)(rng)];
    const auto conns = g.connections_of(from);
    const Connection& c = g.connection(conns[std::uniform_int_distribution<std::size_t>(0, conns.size() - 1)(rng)]);
    const ComponentId to = c.ends[0] == from ? c.ends[1] : c.ends[0];
    if (std::find(group.begin(), group.end(), to) == group.end()) group.push_back(to);
  }
  return group;
}

struct Problem {
  ConstraintTree tree;  // with kConstraints - 1 constraints
  Constraint last;      // the kConstraints-th
  ConstraintTree full;  // with all kConstraints
};

Problem make_problem(int n, bool positions = true) {
  std::mt19937 rng(12345u + static_cast<unsigned>(n));
  ConnectivityGraph gs = random_graph(rng, n, "s"), gt = random_graph(rng, n, "t");
  if (!positions)
    for (ConnectivityGraph* g : {&gs, &gt})
      for (ComponentId id : g->component_ids()) g->set_position(id, std::nullopt);
  Problem p{ConstraintTree(gs, gt), {}, ConstraintTree(gs, gt)};
  for (int k = 0; k < kConstraints; ++k) {
    Constraint c{random_group(rng, gs), random_group(rng, gt)};
    if (k + 1 < kConstraints) p.tree.constrain(c);
    p.full.constrain(c);
    p.last = c;
  }
  return p;
}

// Runs `operation` on a copy of `tree` per iteration, timing only the operation. The copy is
// assigned into the same object every time, so its buffers keep the capacity earlier iterations
// gave them, as a long-lived tree in the editor does (a fresh copy would make every operation pay
// for first-touch page faults: MEASURED.md).
template <typename Operation>
void timed_on_copy(benchmark::State& state, const ConstraintTree& tree, Operation operation) {
  ConstraintTree copy = tree;
  for (auto _ : state) {
    copy = tree;
    const auto start = std::chrono::steady_clock::now();
    operation(copy);
    const auto stop = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(copy);
    state.SetIterationTime(std::chrono::duration<double>(stop - start).count());
  }
}

void report_size(benchmark::State& state, const ConstraintTree& tree) {
  state.counters["leaves"] = static_cast<double>(tree.leaves().size());
}

void BM_Constrain(benchmark::State& state) {
  const Problem p = make_problem(static_cast<int>(state.range(0)));
  timed_on_copy(state, p.tree, [&](ConstraintTree& t) { t.constrain(p.last); });
  report_size(state, p.full);
}

// Undoing the first constraint merges the largest subtrees: the worst case of Algorithm 4.1.
void BM_UndoFirst(benchmark::State& state) {
  const Problem p = make_problem(static_cast<int>(state.range(0)));
  timed_on_copy(state, p.full, [](ConstraintTree& t) { t.undo(1); });
}

void BM_UndoLast(benchmark::State& state) {
  const Problem p = make_problem(static_cast<int>(state.range(0)));
  timed_on_copy(state, p.full, [](ConstraintTree& t) { t.undo(kConstraints); });
}

void BM_RedoFirst(benchmark::State& state) {
  const Problem p = make_problem(static_cast<int>(state.range(0)));
  ConstraintTree undone = p.full;
  undone.undo(1);
  timed_on_copy(state, undone, [](ConstraintTree& t) { t.redo(1); });
}

// Merging the two ends of the first connection (Algorithm 4.2), whatever it removes.
void BM_Merge(benchmark::State& state) {
  const Problem p = make_problem(static_cast<int>(state.range(0)));
  const Connection c = p.full.graph(Side::kSource).connection("se0");
  const ComponentId id = p.full.graph(Side::kSource).unused_component_id();
  timed_on_copy(state, p.full, [&](ConstraintTree& t) { t.merge(Side::kSource, c.ends[0], c.ends[1], id, "merged"); });
}

void BM_Candidates(benchmark::State& state) {
  const Problem p = make_problem(static_cast<int>(state.range(0)));
  const std::vector<ComponentId> ids = p.full.graph(Side::kSource).component_ids();
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(candidates(p.full, Side::kSource, {ids[k++ % ids.size()]}));
  }
}

void BM_CheckConstraint(benchmark::State& state) {
  const Problem p = make_problem(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(check_constraint(p.tree, p.last));
}

void BM_CompleteCorrespondence(benchmark::State& state) {
  const Problem p = make_problem(static_cast<int>(state.range(0)), /*positions=*/state.range(1) != 0);
  for (auto _ : state) benchmark::DoNotOptimize(complete_correspondence(p.full));
  report_size(state, p.full);
}

// Fully automatic: no constraint at all, one leaf holding everything.
void BM_CompleteCorrespondenceUnconstrained(benchmark::State& state) {
  std::mt19937 rng(777u);
  const int n = static_cast<int>(state.range(0));
  const ConstraintTree tree(random_graph(rng, n, "s"), random_graph(rng, n, "t"));
  for (auto _ : state) benchmark::DoNotOptimize(complete_correspondence(tree));
}

BENCHMARK(BM_Constrain)->Arg(10)->Arg(100)->Arg(1000)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_UndoFirst)->Arg(10)->Arg(100)->Arg(1000)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_UndoLast)->Arg(10)->Arg(100)->Arg(1000)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RedoFirst)->Arg(10)->Arg(100)->Arg(1000)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Merge)->Arg(10)->Arg(100)->Arg(1000)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Candidates)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CheckConstraint)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CompleteCorrespondence)
    ->ArgsProduct({{10, 100, 1000}, {0, 1}})
    ->ArgNames({"n", "positions"})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CompleteCorrespondenceUnconstrained)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mm

BENCHMARK_MAIN();
