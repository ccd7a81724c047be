// Seeded property tests of core/global over hundreds of random graphs and operation sequences,
// against brute-force reference computations. Every failure names its seed; rerun one case with
// --gtest_filter and the seed printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/base/error.h"
#include "core/global/report.h"
#include "tests/global/helpers.h"

using namespace mm::global;  // NOLINT: the module under test

namespace mm {
namespace {

class Random {
 public:
  explicit Random(unsigned seed) : engine_(seed) {}
  int uniform(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(engine_); }  // inclusive
  bool chance(double p) { return std::bernoulli_distribution(p)(engine_); }
  template <typename T>
  const T& pick(const std::vector<T>& v) {
    return v[uniform(0, static_cast<int>(v.size()) - 1)];
  }
  std::mt19937& engine() { return engine_; }

 private:
  std::mt19937 engine_;
};

// A random graph of n components named prefix0, prefix1, ...: mostly a random forest, plus a few
// extra connections (some of them parallel to existing ones).
ConnectivityGraph random_graph(Random& rng, int n, const std::string& prefix, bool positions) {
  ConnectivityGraph g;
  for (int i = 0; i < n; ++i) {
    std::optional<Eigen::Vector3d> p;
    if (positions) p = Eigen::Vector3d(rng.uniform(0, 20), rng.uniform(0, 20), rng.uniform(0, 20));
    g.add_component(i, prefix + std::to_string(i), p);
  }
  int next = 0;
  auto connect = [&](int a, int b) { g.add_connection(prefix + "e" + std::to_string(next++), a, b); };
  for (int i = 1; i < n; ++i)
    if (rng.chance(0.85)) connect(i, rng.uniform(0, i - 1));
  if (n >= 2) {
    const int extra = rng.uniform(0, n / 2);
    for (int k = 0; k < extra; ++k) {
      const int a = rng.uniform(0, n - 1);
      int b = rng.uniform(0, n - 2);
      if (b >= a) ++b;
      connect(a, b);
    }
  }
  return g;
}

// A random non-empty group: half the time a connected region grown from a random component.
std::vector<ComponentId> random_group(Random& rng, const ConnectivityGraph& g) {
  const std::vector<ComponentId> ids = g.component_ids();
  std::vector<ComponentId> group;
  if (rng.chance(0.5)) {
    const int size = rng.uniform(1, std::max(1, static_cast<int>(ids.size()) / 2));
    group.push_back(rng.pick(ids));
    for (int tries = 0; tries < 4 * size && static_cast<int>(group.size()) < size; ++tries) {
      const ComponentId from = rng.pick(group);
      const auto conns = g.connections_of(from);
      if (conns.empty()) continue;
      const Connection& c = g.connection(rng.pick(conns));
      const ComponentId to = c.ends[0] == from ? c.ends[1] : c.ends[0];
      if (std::find(group.begin(), group.end(), to) == group.end()) group.push_back(to);
    }
  } else {
    for (ComponentId id : ids)
      if (rng.chance(0.4)) group.push_back(id);
    if (group.empty()) group.push_back(rng.pick(ids));
  }
  std::shuffle(group.begin(), group.end(), rng.engine());
  return group;
}

Constraint random_constraint(Random& rng, const ConstraintTree& tree) {
  return {random_group(rng, tree.graph(Side::kSource)), random_group(rng, tree.graph(Side::kTarget))};
}

ConstraintTree random_tree(Random& rng, bool positions = false) {
  return ConstraintTree(random_graph(rng, rng.uniform(1, 10), "s", positions),
                        random_graph(rng, rng.uniform(1, 10), "t", positions));
}

// The tree built from scratch on the current graphs with the given constraints in order.
ConstraintTree rebuilt(const ConstraintTree& tree, const std::vector<ConstraintId>& keep) {
  ConstraintTree fresh(tree.graph(Side::kSource), tree.graph(Side::kTarget));
  for (ConstraintId id : keep) fresh.constrain(tree.record(id).constraint);
  return fresh;
}

int counter = 0;  // fresh names and ids for splits and merges

void random_split(Random& rng, ConstraintTree& tree) {
  const Side side = rng.chance(0.5) ? Side::kSource : Side::kTarget;
  const ConnectivityGraph& g = tree.graph(side);
  const ComponentId c = rng.pick(g.component_ids());
  std::array<ConnectivityGraph::SplitPart, 2> parts;
  const int n = ++counter;
  parts[0].id = rng.chance(0.3) ? c : g.unused_component_id();
  parts[0].name = rng.chance(0.3) ? g.component(c).name : "p" + std::to_string(n) + "a";
  parts[1].id = g.unused_component_id() + 1;
  parts[1].name = "p" + std::to_string(n) + "b";
  for (const ConnectionId& e : g.connections_of(c)) parts[rng.uniform(0, 1)].connections.push_back(e);
  tree.split(side, c, parts, "n" + std::to_string(n));
}

// Merges the two ends of a random connection; returns false if the graph has none.
bool random_merge(Random& rng, ConstraintTree& tree, Side side, MergeReport* report = nullptr,
                  std::pair<ComponentId, ComponentId>* merged = nullptr) {
  const ConnectivityGraph& g = tree.graph(side);
  const auto conns = g.connection_ids();
  if (conns.empty()) return false;
  const Connection& c = g.connection(rng.pick(conns));
  const ComponentId a = c.ends[0], b = c.ends[1];
  const ComponentId id = rng.chance(0.3) ? a : g.unused_component_id();
  const std::string name = rng.chance(0.3) ? g.component(b).name : "m" + std::to_string(++counter);
  if (merged) *merged = {a, b};
  MergeReport r = tree.merge(side, a, b, id, name);
  if (report) *report = std::move(r);
  return true;
}

// One random editing operation.
void random_operation(Random& rng, ConstraintTree& tree) {
  const int op = rng.uniform(0, 99);
  const auto active = tree.active_constraints();
  std::vector<ConstraintId> undone;
  for (const auto& r : tree.history())
    if (r.state == ConstraintState::kUndone) undone.push_back(r.id);
  if (op < 50) {
    tree.constrain(random_constraint(rng, tree));
  } else if (op < 65 && !active.empty()) {
    tree.undo(rng.pick(active));
  } else if (op < 75 && !undone.empty()) {
    tree.redo(rng.pick(undone));
  } else if (op < 87) {
    random_split(rng, tree);
  } else {
    random_merge(rng, tree, rng.chance(0.5) ? Side::kSource : Side::kTarget);
  }
}

TEST(GlobalProperties, LeavesEqualBruteForceClasses) {
  for (unsigned seed = 1; seed <= 400; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Random rng(seed);
    ConstraintTree tree = random_tree(rng);
    const int ops = rng.uniform(0, 14);
    for (int k = 0; k < ops; ++k) {
      random_operation(rng, tree);
      SCOPED_TRACE("after operation " + std::to_string(k));
      tree.check_invariants();
      ASSERT_EQ(test::partition(tree), test::brute_force_partition(tree));
      // The leaf queries agree with the partition.
      for (ComponentId x : tree.graph(Side::kSource).component_ids())
        for (ComponentId y : tree.graph(Side::kTarget).component_ids())
          ASSERT_EQ(tree.permissible(x, y), tree.leaf_of(Side::kSource, x) == tree.leaf_of(Side::kTarget, y));
    }
  }
}

TEST(GlobalProperties, UndoEqualsBuildingWithout) {
  for (unsigned seed = 1; seed <= 300; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Random rng(seed);
    ConstraintTree tree = random_tree(rng);
    const int ops = rng.uniform(1, 12);
    for (int k = 0; k < ops; ++k) random_operation(rng, tree);
    if (tree.active_constraints().empty()) tree.constrain(random_constraint(rng, tree));
    const std::vector<ConstraintId> active = tree.active_constraints();
    for (ConstraintId i : active) {
      SCOPED_TRACE("undo " + std::to_string(i));
      ConstraintTree undone = tree;
      undone.undo(i);
      undone.check_invariants();
      std::vector<ConstraintId> keep;
      for (ConstraintId j : active)
        if (j != i) keep.push_back(j);
      ASSERT_EQ(test::canonical(undone), test::canonical(rebuilt(tree, keep)));
      undone.redo(i);
      undone.check_invariants();
      ASSERT_EQ(test::canonical(undone), test::canonical(tree));
    }
  }
}

TEST(GlobalProperties, MergeRemovesExactlyTheSeparatingConstraints) {
  int merges_that_removed = 0;
  for (unsigned seed = 1; seed <= 300; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Random rng(seed);
    ConstraintTree tree = random_tree(rng);
    const int constraints = rng.uniform(1, 8);
    for (int k = 0; k < constraints; ++k) tree.constrain(random_constraint(rng, tree));
    for (ConstraintId id : tree.active_constraints())
      if (rng.chance(0.2)) tree.undo(id);
    const ConstraintTree before = tree;
    const Side side = rng.chance(0.5) ? Side::kSource : Side::kTarget;
    MergeReport report;
    std::pair<ComponentId, ComponentId> merged;
    if (!random_merge(rng, tree, side, &report, &merged)) continue;
    tree.check_invariants();
    // Brute force: the constraints holding exactly one of the two components.
    std::vector<ConstraintId> expected_active, expected_undone, got_active, got_undone;
    for (const ConstraintRecord& r : before.history()) {
      const auto& g = side == Side::kSource ? r.constraint.source : r.constraint.target;
      const bool has_a = std::count(g.begin(), g.end(), merged.first) > 0;
      const bool has_b = std::count(g.begin(), g.end(), merged.second) > 0;
      if (has_a == has_b) continue;
      if (r.state == ConstraintState::kActive) expected_active.push_back(r.id);
      if (r.state == ConstraintState::kUndone) expected_undone.push_back(r.id);
    }
    for (const RemovedConstraint& r : report.removed) {
      (r.was_active ? got_active : got_undone).push_back(r.id);
      EXPECT_NE(r.reason.find(before.graph(side).component(merged.first).name), std::string::npos) << r.reason;
      EXPECT_NE(r.reason.find(before.graph(side).component(merged.second).name), std::string::npos) << r.reason;
      EXPECT_EQ(tree.record(r.id).state, ConstraintState::kRemoved);
    }
    ASSERT_EQ(got_active, expected_active);  // in level order, as Algorithm 4.2 removes them
    ASSERT_EQ(got_undone, expected_undone);
    EXPECT_EQ(before.separating_constraints(side, merged.first, merged.second), expected_active);
    merges_that_removed += !expected_active.empty();
    // What remains is the tree of the surviving constraints on the merged graphs.
    ASSERT_EQ(test::canonical(tree), test::canonical(rebuilt(tree, tree.active_constraints())));
    ASSERT_EQ(test::partition(tree), test::brute_force_partition(tree));
  }
  EXPECT_GT(merges_that_removed, 50) << "the generator rarely exercises Algorithm 4.2";
}

TEST(GlobalProperties, CandidatesMatchBruteForce) {
  for (unsigned seed = 1; seed <= 300; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Random rng(seed);
    ConstraintTree tree = random_tree(rng);
    const int ops = rng.uniform(0, 10);
    for (int k = 0; k < ops; ++k) random_operation(rng, tree);
    for (int q = 0; q < 4; ++q) {
      const Side side = rng.chance(0.5) ? Side::kSource : Side::kTarget;
      std::vector<ComponentId> selection = random_group(rng, tree.graph(side));
      ASSERT_EQ(candidates(tree, side, selection), test::brute_force_candidates(tree, side, selection));
    }
    // The validity check agrees with the candidates.
    const Constraint c = random_constraint(rng, tree);
    const ConstraintCheck check = check_constraint(tree, c);
    const auto of_x = candidates(tree, Side::kSource, c.source);
    const auto of_y = candidates(tree, Side::kTarget, c.target);
    bool similar = true;
    for (ComponentId y : c.target) similar &= std::count(of_x.begin(), of_x.end(), y) > 0;
    for (ComponentId x : c.source) similar &= std::count(of_y.begin(), of_y.end(), x) > 0;
    ASSERT_EQ(check.similar, similar);
    ASSERT_EQ(check.warning.empty(), similar);
  }
}

TEST(GlobalProperties, CompleteCorrespondenceMeetsEveryRequirement) {
  int with_nulls = 0, with_merged_nulls = 0;
  for (unsigned seed = 1; seed <= 400; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Random rng(seed);
    ConstraintTree tree = random_tree(rng, /*positions=*/seed % 3 == 0);
    const int ops = rng.uniform(0, 10);
    for (int k = 0; k < ops; ++k) random_operation(rng, tree);
    const std::string before = test::canonical(tree);
    const CommonGraph g = complete_correspondence(tree);
    ASSERT_EQ(test::canonical(tree), before) << "completion changed the user's tree";
    test::expect_valid_correspondence(tree, g, "seed " + std::to_string(seed));
    if (HasFailure()) return;
    for (const ComponentPair& n : g.nodes) {
      with_nulls += n.null();
      with_merged_nulls += n.source.size() + n.target.size() > 1 && n.null();
    }
    // The indexed heuristics choose exactly what trying every pair chooses.
    const auto reference = detail::compute_complete_component_correspondence_by_brute_force(tree);
    ASSERT_EQ(reference.size(), g.nodes.size());
    for (std::size_t n = 0; n < reference.size(); ++n) {
      ASSERT_EQ(reference[n].source, g.nodes[n].source) << "node " << n;
      ASSERT_EQ(reference[n].target, g.nodes[n].target) << "node " << n;
      ASSERT_EQ(reference[n].rule, g.nodes[n].rule) << "node " << n;
    }
    // The result depends on the correspondence set only, not on the order of the constraints.
    std::vector<ConstraintId> order = tree.active_constraints();
    std::shuffle(order.begin(), order.end(), rng.engine());
    const ConstraintTree shuffled = rebuilt(tree, order);
    ASSERT_EQ(correspondence_json(tree, complete_correspondence(shuffled)), correspondence_json(tree, g));
  }
  EXPECT_GT(with_nulls, 100);
  EXPECT_GT(with_merged_nulls, 10) << "the generator rarely exercises Heuristic 2";
}

TEST(GlobalProperties, InvalidRequestsLeaveTheTreeUnchanged) {
  for (unsigned seed = 1; seed <= 200; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Random rng(seed);
    ConstraintTree tree = random_tree(rng);
    for (int k = 0; k < 4; ++k) random_operation(rng, tree);
    const std::string before = test::canonical(tree);
    const std::size_t history = tree.history().size();
    const ConnectivityGraph& gs = tree.graph(Side::kSource);
    const ComponentId x = rng.pick(gs.component_ids());
    const ComponentId y = rng.pick(tree.graph(Side::kTarget).component_ids());
    EXPECT_THROW(tree.constrain({{}, {y}}), Error);
    EXPECT_THROW(tree.constrain({{x}, {}}), Error);
    EXPECT_THROW(tree.constrain({{x, x}, {y}}), Error);
    EXPECT_THROW(tree.constrain({{x}, {tree.graph(Side::kTarget).unused_component_id()}}), Error);
    EXPECT_THROW(tree.undo(static_cast<ConstraintId>(history) + 1), Error);
    EXPECT_THROW(tree.merge(Side::kSource, x, x, x, "self"), Error);
    // A non-adjacent pair, if any.
    for (ComponentId z : gs.component_ids())
      if (z != x && !gs.adjacent(x, z)) {
        EXPECT_THROW(tree.merge(Side::kSource, x, z, gs.unused_component_id(), "xz"), Error);
        break;
      }
    // A split that forgets a connection, or gives one to both parts.
    const auto conns = gs.connections_of(x);
    if (!conns.empty()) {
      std::array<ConnectivityGraph::SplitPart, 2> parts{
          ConnectivityGraph::SplitPart{gs.unused_component_id(), "q1", {}, {}},
          ConnectivityGraph::SplitPart{gs.unused_component_id() + 1, "q2", {}, {}}};
      EXPECT_THROW(tree.split(Side::kSource, x, parts, "new"), Error);
      parts[0].connections = conns;
      parts[1].connections = {conns[0]};
      EXPECT_THROW(tree.split(Side::kSource, x, parts, "new"), Error);
    }
    EXPECT_THROW(candidates(tree, Side::kSource, {}), Error);
    EXPECT_EQ(test::canonical(tree), before);
    EXPECT_EQ(tree.history().size(), history);
    tree.check_invariants();
  }
}

}  // namespace
}  // namespace mm
