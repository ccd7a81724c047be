#include "core/global/correspondence.h"

#include <algorithm>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>

#include "core/base/error.h"

namespace mm::global {

const char* rule_name(PairRule rule) {
  switch (rule) {
    case PairRule::kHeuristic1:
      return "heuristic 1";
    case PairRule::kHeuristic2:
      return "heuristic 2";
    case PairRule::kHeuristic3:
      return "heuristic 3";
    case PairRule::kHeuristic4:
      return "heuristic 4";
    case PairRule::kHeuristic5:
      return "heuristic 5";
    case PairRule::kFallback:
      return "step 5";
    case PairRule::kLastInLeaf:
      return "step 8";
    case PairRule::kRefused:
      return "refused by the local stage";
  }
  return "?";
}

namespace {

// Distinct neighbours of every component slot of a graph, ascending (dead slots: empty).
std::vector<std::vector<int>> adjacency(const ConnectivityGraph& g) {
  std::vector<std::vector<int>> adj(g.component_slots());
  for (int s = 0; s < g.component_slots(); ++s) {
    if (!g.component_alive(s)) continue;
    for (int e : g.incident_slots(s)) {
      const auto& ends = g.connection_end_slots(e);
      adj[s].push_back(ends[0] == s ? ends[1] : ends[0]);
    }
    std::sort(adj[s].begin(), adj[s].end());
    adj[s].erase(std::unique(adj[s].begin(), adj[s].end()), adj[s].end());
  }
  return adj;
}

// The tie-break order of candidate pairs (docs/global.md): first the heuristic's own measure,
// then the distance between the two components' positions when both have one (pairs with a
// distance before pairs without), then the source name, then the target name. Names are unique
// per mesh, so this is a strict total order and the result never depends on iteration order.
struct PairKey {
  int measure = 0;
  int no_distance = 1;
  double distance = 0.0;
  const std::string* source_name = nullptr;
  const std::string* target_name = nullptr;
  bool operator<(const PairKey& o) const {
    return std::tie(measure, no_distance, distance, *source_name, *target_name) <
           std::tie(o.measure, o.no_distance, o.distance, *o.source_name, *o.target_name);
  }
};

struct Candidate {
  int source = -1;  // slots
  int target = -1;
  PairRule rule = PairRule::kLastInLeaf;
  PairKey key;
};

constexpr int kUnpaired = 0;
constexpr int kPaired = 1;
constexpr int kNull = 2;

// Algorithm 4.3 on a working copy of the correspondence set: the leaves of the user's tree, each
// refined further by the assumed pairs. Applying an assumed pair <{x}, {y}> (or <{x}, {}> for a
// null pair) as a constraint moves x and y out of their leaf into a new leaf of their own; the
// rest of the leaf keeps its identity. Only component membership matters to the heuristics, so
// connections are not tracked here (they follow from incidence, and their pairs are derived from
// the component pairs afterwards).
class Completion {
 public:
  // `reference`: evaluate the heuristics by trying every pair instead of through indices, and
  // without the per-leaf cache.
  Completion(const ConstraintTree& tree, bool reference) : tree_(tree), reference_(reference) {
    for (Side side : {Side::kSource, Side::kTarget}) {
      const int k = side_index(side);
      const ConnectivityGraph& g = tree.graph(side);
      adj_[k] = adjacency(g);
      leaf_[k].assign(g.component_slots(), -1);
      state_[k].assign(g.component_slots(), kUnpaired);
      partner_[k].assign(g.component_slots(), -1);
      rule_[k].assign(g.component_slots(), PairRule::kLastInLeaf);
      nl_[k].assign(g.component_slots(), {});
      nc_[k].assign(g.component_slots(), 0);
    }
    // The user's leaves in canonical order, so that the result does not depend on the order in
    // which the constraints were given: by smallest source component name, then (leaves without
    // source components) by smallest target component name. Leaves holding only connections do
    // not matter to the heuristics.
    std::vector<std::pair<std::pair<int, std::string>, LeafId>> order;
    for (LeafId leaf : tree.leaves()) {
      std::pair<int, std::string> key{2, ""};
      for (Side side : {Side::kSource, Side::kTarget})
        for (int s : tree.leaf_component_slots(leaf, side)) {
          const std::pair<int, std::string> candidate{side_index(side), tree.graph(side).component_at(s).name};
          if (candidate < key) key = candidate;
        }
      if (key.first < 2) order.emplace_back(std::move(key), leaf);
    }
    std::sort(order.begin(), order.end());
    for (const auto& [leaf_key, leaf] : order) {
      const int w = static_cast<int>(leaves_.size());
      leaves_.emplace_back();
      for (Side side : {Side::kSource, Side::kTarget}) {
        std::vector<int> members = tree.leaf_component_slots(leaf, side);
        std::sort(members.begin(), members.end());
        for (int s : members) leaf_[side_index(side)][s] = w;
        leaves_[w].members[side_index(side)] = std::move(members);
      }
    }
    original_leaves_ = static_cast<int>(leaves_.size());
    for (const Leaf& leaf : leaves_) user_pair_.push_back(leaf.members[0].size() == 1 && leaf.members[1].size() == 1);
    dirty34_.assign(original_leaves_, 1);
    dirty5_.assign(original_leaves_, 1);
    cache34_.assign(original_leaves_, std::nullopt);
    cache5_.assign(original_leaves_, std::nullopt);
    for (Side side : {Side::kSource, Side::kTarget})
      for (int s = 0; s < tree.graph(side).component_slots(); ++s)
        if (leaf_[side_index(side)][s] >= 0) update_neighbourhood(side, s);
  }

  void run() {
    while (true) {
      // Step 1: Heuristic 1 in every leaf.
      for (int w = 0; w < original_leaves_; ++w) {
        const Leaf& leaf = leaves_[w];
        if (count(w) != 1) continue;
        const Side side = leaf.members[0].empty() ? Side::kTarget : Side::kSource;
        const int c = leaf.members[side_index(side)][0];
        if (state_[side_index(side)][c] == kUnpaired) set_null(side, c, PairRule::kHeuristic1);
      }
      // Step 2: Heuristic 2 merges adjacent null components. Merging does not change any leaf's
      // components, so it is applied once at the end (merge_nulls), where it yields the null nodes.
      // Step 3: Heuristics 3 and 4, leaf by leaf; Step 4: Heuristic 5, leaf by leaf.
      if (apply_first(&Completion::heuristic34, dirty34_, cache34_)) continue;
      if (apply_first(&Completion::heuristic5, dirty5_, cache5_)) continue;
      // Step 7: stop once no leaf holds two unpaired components of one mesh; else Step 5.
      int crowded = -1;
      for (int w = 0; w < original_leaves_ && crowded < 0; ++w)
        if (unpaired(w, Side::kSource).size() > 1 || unpaired(w, Side::kTarget).size() > 1) crowded = w;
      if (crowded < 0) break;
      fallback(crowded);
    }
    // Step 8: the last source and target component of a leaf form a pair; a lone one is null.
    // Ours (issue 21): unless the user's constraint paired exactly these two, only when their
    // neighbours do not contradict the pair, that is when they share a neighbouring leaf (or neither
    // has one, as two one-component meshes): the thesis pairs them
    // regardless, which after the tail of the triceratops was cut in two paired a cow's teat (next to
    // the body) with the tail's tip (next to the rest of the tail). Such a pair is two null
    // components instead.
    for (int w = 0; w < original_leaves_; ++w) {
      const std::vector<int> s = unpaired(w, Side::kSource), t = unpaired(w, Side::kTarget);
      MM_ASSERT(s.size() <= 1 && t.size() <= 1, "Algorithm 4.3 stopped with a crowded leaf");
      if (s.size() == 1 && t.size() == 1 && (user_pair_[w] || neighbours_agree(s[0], t[0]))) {
        set_pair(s[0], t[0], PairRule::kLastInLeaf);
      } else {
        for (int c : s) set_null(Side::kSource, c, PairRule::kLastInLeaf);
        for (int c : t) set_null(Side::kTarget, c, PairRule::kLastInLeaf);
      }
    }
  }

  // The component pairs, with adjacent null components merged (Heuristic 2).
  std::vector<ComponentPair> result() const {
    struct Keyed {
      std::pair<int, int> key;
      ComponentPair pair;
    };
    std::vector<Keyed> nodes;
    const ConnectivityGraph& gs = tree_.graph(Side::kSource);
    const ConnectivityGraph& gt = tree_.graph(Side::kTarget);
    for (int s = 0; s < gs.component_slots(); ++s)
      if (state_[0][s] == kPaired)
        nodes.push_back(
            {{0, s}, ComponentPair{{gs.component_at(s).id}, {gt.component_at(partner_[0][s]).id}, rule_[0][s]}});
    for (Side side : {Side::kSource, Side::kTarget}) {
      const int k = side_index(side);
      const ConnectivityGraph& g = tree_.graph(side);
      // Union-find over null components joined by a connection.
      std::vector<int> root(g.component_slots());
      std::iota(root.begin(), root.end(), 0);
      auto find = [&](int x) {
        while (root[x] != x) x = root[x] = root[root[x]];
        return x;
      };
      for (int s = 0; s < g.component_slots(); ++s) {
        if (state_[k][s] != kNull) continue;
        for (int y : adj_[k][s])
          if (state_[k][y] == kNull) {
            const int a = find(s), b = find(y);
            if (a != b) root[std::max(a, b)] = std::min(a, b);  // the smallest slot is the root
          }
      }
      std::map<int, ComponentPair> classes;
      for (int s = 0; s < g.component_slots(); ++s) {
        if (state_[k][s] != kNull) continue;
        ComponentPair& node = classes[find(s)];
        (side == Side::kSource ? node.source : node.target).push_back(g.component_at(s).id);
        node.rule = rule_[k][s];
      }
      for (auto& [first, node] : classes) {
        if (node.source.size() + node.target.size() > 1) node.rule = PairRule::kHeuristic2;
        nodes.push_back({{k, first}, std::move(node)});
      }
    }
    for (int k = 0; k < 2; ++k)
      for (std::size_t s = 0; s < state_[k].size(); ++s)
        MM_ASSERT(leaf_[k][s] < 0 || state_[k][s] != kUnpaired, "component slot ", s, " left unpaired");
    std::sort(nodes.begin(), nodes.end(), [](const Keyed& a, const Keyed& b) { return a.key < b.key; });
    std::vector<ComponentPair> pairs;
    pairs.reserve(nodes.size());
    for (Keyed& n : nodes) pairs.push_back(std::move(n.pair));
    return pairs;
  }

 private:
  struct Leaf {
    std::array<std::vector<int>, 2> members;  // every component still in the leaf, paired or not
  };
  using Evaluate = std::optional<Candidate> (Completion::*)(int) const;

  int count(int w) const { return static_cast<int>(leaves_[w].members[0].size() + leaves_[w].members[1].size()); }

  std::vector<int> unpaired(int w, Side side) const {
    std::vector<int> result;
    for (int c : leaves_[w].members[side_index(side)])
      if (state_[side_index(side)][c] == kUnpaired) result.push_back(c);
    return result;
  }

  // Table 4.1 on the working leaves.
  // Whether source x and target y share a neighbouring leaf, or neither has one (Step 8).
  bool neighbours_agree(int x, int y) const {
    const std::vector<int>&a = nl_[0][x], &b = nl_[1][y];
    if (a.empty() && b.empty()) return true;
    std::size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
      if (a[i] == b[j]) return true;
      a[i] < b[j] ? ++i : ++j;
    }
    return false;
  }

  void update_neighbourhood(Side side, int c) {
    const int k = side_index(side);
    std::vector<int>& nl = nl_[k][c];
    nl.clear();
    int nc = 0;
    for (int y : adj_[k][c]) {
      if (leaf_[k][y] == leaf_[k][c])
        ++nc;
      else
        nl.push_back(leaf_[k][y]);
    }
    std::sort(nl.begin(), nl.end());
    nl.erase(std::unique(nl.begin(), nl.end()), nl.end());
    nc_[k][c] = nc;
  }

  PairKey key(int measure, int s, int t) const {
    const Component& cs = tree_.graph(Side::kSource).component_at(s);
    const Component& ct = tree_.graph(Side::kTarget).component_at(t);
    PairKey k;
    k.measure = measure;
    if (cs.position && ct.position) {
      k.no_distance = 0;
      k.distance = (*cs.position - *ct.position).norm();
    }
    k.source_name = &cs.name;
    k.target_name = &ct.name;
    return k;
  }

  // Heuristics 3 and 4 in one leaf: among unpaired source/target components with the same
  // neighbouring leaves, the pair with the closest numbers of neighbouring components (equal:
  // Heuristic 3, else Heuristic 4), ties by PairKey. This is the minimum of PairKey over all such
  // pairs, found without trying them all: targets are bucketed by (neighbouring leaves, number of
  // neighbouring components); for each source only the one or two buckets at the smallest
  // difference matter, and in a bucket the best target is the nearest (positions) or the first by
  // name, so a leaf of k components costs O(k log k), not O(k^2).
  std::optional<Candidate> heuristic34(int w) const {
    const std::vector<int> s = unpaired(w, Side::kSource), t = unpaired(w, Side::kTarget);
    if (s.empty() || t.empty()) return std::nullopt;
    if (reference_) return heuristic34_reference(s, t);
    const ConnectivityGraph& gt = tree_.graph(Side::kTarget);
    struct Bucket {
      std::vector<std::pair<double, int>> by_x;  // targets with a position, by x coordinate
      int first_by_name = -1;                    // over all targets of the bucket
    };
    std::map<std::vector<int>, std::map<int, Bucket>> buckets;
    for (int y : t) {
      Bucket& b = buckets[nl_[1][y]][nc_[1][y]];
      const Component& c = gt.component_at(y);
      if (c.position) b.by_x.emplace_back(c.position->x(), y);
      if (b.first_by_name < 0 || c.name < gt.component_at(b.first_by_name).name) b.first_by_name = y;
    }
    for (auto& [leaves, by_nc] : buckets)
      for (auto& [nc, b] : by_nc) std::sort(b.by_x.begin(), b.by_x.end());
    std::optional<Candidate> best;
    auto consider = [&](int x, int y, int measure) {
      const PairKey k = key(measure, x, y);
      if (!best || k < best->key)
        best = Candidate{x, y, measure == 0 ? PairRule::kHeuristic3 : PairRule::kHeuristic4, k};
    };
    for (int x : s) {
      auto group = buckets.find(nl_[0][x]);
      if (group == buckets.end()) continue;
      const std::map<int, Bucket>& by_nc = group->second;
      const int v = nc_[0][x];
      auto above = by_nc.lower_bound(v);
      int delta = std::numeric_limits<int>::max();
      if (above != by_nc.end()) delta = above->first - v;
      if (above != by_nc.begin()) delta = std::min(delta, v - std::prev(above)->first);
      const auto& position = tree_.graph(Side::kSource).component_at(x).position;
      for (auto it : {above, above == by_nc.begin() ? by_nc.end() : std::prev(above)}) {
        if (it == by_nc.end() || std::abs(it->first - v) != delta) continue;
        const Bucket& b = it->second;
        if (!position || b.by_x.empty()) {
          consider(x, b.first_by_name, delta);
          continue;
        }
        // Nearest positioned target, ties by name: sweep outwards from x's coordinate while the
        // coordinate gap alone does not exceed the best distance found.
        const auto start = std::lower_bound(b.by_x.begin(), b.by_x.end(), std::pair{position->x(), -1});
        double best_d = std::numeric_limits<double>::infinity();
        int best_y = -1;
        auto visit = [&](int y) {
          const double d = (*position - *gt.component_at(y).position).norm();
          if (d < best_d || (d == best_d && gt.component_at(y).name < gt.component_at(best_y).name)) {
            best_d = d;
            best_y = y;
          }
        };
        for (auto r = start; r != b.by_x.end() && r->first - position->x() <= best_d; ++r) visit(r->second);
        for (auto l = start; l != b.by_x.begin() && position->x() - std::prev(l)->first <= best_d; --l)
          visit(std::prev(l)->second);
        consider(x, best_y, delta);
      }
    }
    return best;
  }

  // The same by trying every pair (the reference the tests compare with).
  std::optional<Candidate> heuristic34_reference(const std::vector<int>& s, const std::vector<int>& t) const {
    std::optional<Candidate> best;
    for (int x : s)
      for (int y : t) {
        if (nl_[0][x] != nl_[1][y]) continue;
        const PairKey k = key(std::abs(nc_[0][x] - nc_[1][y]), x, y);
        if (!best || k < best->key)
          best = Candidate{x, y, k.measure == 0 ? PairRule::kHeuristic3 : PairRule::kHeuristic4, k};
      }
    return best;
  }

  // Heuristic 5 in one leaf: a source and a target component with at least one common
  // neighbouring leaf, every other neighbouring leaf of either holding exactly one component.
  // Ties: more common neighbouring leaves first, then PairKey. Only targets sharing a neighbouring
  // leaf with the source are tried (through an index), and when the source has a neighbouring leaf
  // that does not hold exactly one component, only targets that have it too.
  std::optional<Candidate> heuristic5(int w) const {
    const std::vector<int> s = unpaired(w, Side::kSource), t = unpaired(w, Side::kTarget);
    if (s.empty() || t.empty()) return std::nullopt;
    std::map<int, std::vector<int>> targets_next_to;  // neighbouring leaf -> targets, ascending slot
    if (!reference_)
      for (int y : t)
        for (int leaf : nl_[1][y]) targets_next_to[leaf].push_back(y);
    std::optional<Candidate> best;
    std::vector<int> tried;
    for (int x : s) {
      const std::vector<int>& a = nl_[0][x];
      if (a.empty()) continue;
      const std::vector<int>* options = &t;
      if (!reference_) {
        tried.clear();
        int crowded = -1;  // a neighbouring leaf of x that every partner must share
        for (int leaf : a)
          if (count(leaf) != 1) {
            crowded = leaf;
            break;
          }
        for (int leaf : a) {
          if (crowded >= 0 && leaf != crowded) continue;
          auto it = targets_next_to.find(leaf);
          if (it != targets_next_to.end()) tried.insert(tried.end(), it->second.begin(), it->second.end());
        }
        std::sort(tried.begin(), tried.end());
        tried.erase(std::unique(tried.begin(), tried.end()), tried.end());
        options = &tried;
      }
      for (int y : *options) {
        const std::vector<int>& b = nl_[1][y];
        int common = 0;
        bool others_single = true;
        std::size_t i = 0, j = 0;
        while ((i < a.size() || j < b.size()) && others_single) {
          if (j == b.size() || (i < a.size() && a[i] < b[j])) {
            others_single = count(a[i++]) == 1;
          } else if (i == a.size() || b[j] < a[i]) {
            others_single = count(b[j++]) == 1;
          } else {
            ++common, ++i, ++j;
          }
        }
        if (!others_single || common == 0) continue;
        const PairKey k = key(-common, x, y);
        if (!best || k < best->key) best = Candidate{x, y, PairRule::kHeuristic5, k};
      }
    }
    return best;
  }

  // Visits the leaves in order and applies the first candidate pair found (Step 3 / Step 4, then
  // Step 6). A leaf's result is cached until something it depends on changes.
  bool apply_first(Evaluate evaluate, std::vector<char>& dirty, std::vector<std::optional<Candidate>>& cache) {
    for (int w = 0; w < original_leaves_; ++w) {
      if (dirty[w] || reference_) {  // the reference re-evaluates every time, checking the cache
        cache[w] = (this->*evaluate)(w);
        dirty[w] = 0;
      }
      if (cache[w]) {
        const Candidate c = *cache[w];
        set_pair(c.source, c.target, c.rule);
        return true;
      }
    }
    return false;
  }

  // Step 5: in the first crowded leaf, the side with more unpaired components (source on a tie)
  // gives up one component to the null component: with positions, the one farthest from its
  // nearest unpaired counterpart in the leaf; then the one with the fewest adjacent components;
  // then the first by name.
  void fallback(int w) {
    const std::vector<int> s = unpaired(w, Side::kSource), t = unpaired(w, Side::kTarget);
    const Side side = s.size() >= t.size() ? Side::kSource : Side::kTarget;
    const std::vector<int>& mine = side == Side::kSource ? s : t;
    const std::vector<int>& theirs = side == Side::kSource ? t : s;
    const ConnectivityGraph& g = tree_.graph(side);
    const ConnectivityGraph& h = tree_.graph(opposite(side));
    // Negated distance to the nearest counterpart; 0 for all when a position is missing. The
    // counterparts are sorted by x so that a sweep finds the nearest without trying them all.
    bool all_positioned = !theirs.empty();
    std::vector<std::pair<double, int>> by_x;
    for (int o : theirs) {
      const auto& q = h.component_at(o).position;
      all_positioned &= q.has_value();
      if (q) by_x.emplace_back(q->x(), o);
    }
    std::sort(by_x.begin(), by_x.end());
    auto nearest = [&](int c) {
      const auto& p = g.component_at(c).position;
      if (!p || !all_positioned) return 0.0;
      double best = std::numeric_limits<double>::infinity();
      const auto start = std::lower_bound(by_x.begin(), by_x.end(), std::pair{p->x(), -1});
      for (auto r = start; r != by_x.end() && r->first - p->x() <= best; ++r)
        best = std::min(best, (*p - *h.component_at(r->second).position).norm());
      for (auto l = start; l != by_x.begin() && p->x() - std::prev(l)->first <= best; --l)
        best = std::min(best, (*p - *h.component_at(std::prev(l)->second).position).norm());
      return -best;
    };
    int chosen = -1;
    double chosen_nearest = 0.0;
    std::size_t chosen_adjacent = 0;
    for (int c : mine) {
      const double near = nearest(c);
      const std::size_t adjacent = adj_[side_index(side)][c].size();
      if (chosen < 0 || std::tie(near, adjacent, g.component_at(c).name) <
                            std::tie(chosen_nearest, chosen_adjacent, g.component_at(chosen).name)) {
        chosen = c;
        chosen_nearest = near;
        chosen_adjacent = adjacent;
      }
    }
    set_null(side, chosen, PairRule::kFallback);
  }

  void set_pair(int s, int t, PairRule rule) {
    state_[0][s] = state_[1][t] = kPaired;
    partner_[0][s] = t;
    partner_[1][t] = s;
    rule_[0][s] = rule_[1][t] = rule;
    isolate({{Side::kSource, s}, {Side::kTarget, t}});
  }

  void set_null(Side side, int c, PairRule rule) {
    state_[side_index(side)][c] = kNull;
    rule_[side_index(side)][c] = rule;
    if (count(leaf_[side_index(side)][c]) > 1) isolate({{side, c}});
  }

  // Step 6: applies an assumed pair as a constraint (the pair's components leave their leaf for a
  // new one) and updates the neighbouring leaves and components that change.
  void isolate(std::initializer_list<std::pair<Side, int>> moved) {
    const int old_leaf = leaf_[side_index(moved.begin()->first)][moved.begin()->second];
    const int new_leaf = static_cast<int>(leaves_.size());
    leaves_.emplace_back();
    for (auto [side, c] : moved) {
      auto& members = leaves_[old_leaf].members[side_index(side)];
      members.erase(std::find(members.begin(), members.end(), c));
      leaves_[new_leaf].members[side_index(side)].push_back(c);
      leaf_[side_index(side)][c] = new_leaf;
    }
    dirty34_[old_leaf] = dirty5_[old_leaf] = 1;
    for (auto [side, c] : moved) {
      update_neighbourhood(side, c);
      for (int y : adj_[side_index(side)][c]) {
        update_neighbourhood(side, y);
        mark_dirty(leaf_[side_index(side)][y]);
      }
    }
    // Heuristic 5 asks whether a leaf holds exactly one component: a leaf left with one component
    // changes that answer for the leaves next to it.
    if (count(old_leaf) == 1)
      for (Side side : {Side::kSource, Side::kTarget})
        for (int m : leaves_[old_leaf].members[side_index(side)])
          for (int y : adj_[side_index(side)][m]) mark_dirty(leaf_[side_index(side)][y]);
  }

  void mark_dirty(int w) {
    if (w < original_leaves_) dirty34_[w] = dirty5_[w] = 1;
  }

  const ConstraintTree& tree_;
  const bool reference_;
  std::vector<char> user_pair_;  // per original leaf: it held one source and one target component
  std::array<std::vector<std::vector<int>>, 2> adj_;
  std::array<std::vector<int>, 2> leaf_;  // working leaf of each component slot, -1 if dead
  std::array<std::vector<int>, 2> state_;
  std::array<std::vector<int>, 2> partner_;
  std::array<std::vector<PairRule>, 2> rule_;
  std::array<std::vector<std::vector<int>>, 2> nl_;  // neighbouring (working) leaves, ascending
  std::array<std::vector<int>, 2> nc_;               // number of neighbouring components
  std::vector<Leaf> leaves_;                         // the user's leaves first, then assumed ones
  int original_leaves_ = 0;
  std::vector<char> dirty34_, dirty5_;
  std::vector<std::optional<Candidate>> cache34_, cache5_;
};

// node index of every component slot of each side, -1 where none.
std::array<std::vector<int>, 2> node_index(const ConstraintTree& tree, const std::vector<ComponentPair>& components) {
  std::array<std::vector<int>, 2> node_of;
  for (Side side : {Side::kSource, Side::kTarget}) {
    const ConnectivityGraph& g = tree.graph(side);
    node_of[side_index(side)].assign(g.component_slots(), -1);
    for (std::size_t n = 0; n < components.size(); ++n)
      for (ComponentId id : side == Side::kSource ? components[n].source : components[n].target) {
        int& slot_node = node_of[side_index(side)][g.component_slot(id)];
        MM_ASSERT(slot_node < 0, side_name(side), " component '", g.component(id).name, "' is in two nodes");
        slot_node = static_cast<int>(n);
      }
    for (int s = 0; s < g.component_slots(); ++s)
      MM_ASSERT(!g.component_alive(s) || node_of[side_index(side)][s] >= 0, side_name(side), " component '",
                g.component_at(s).name, "' is in no node");
  }
  return node_of;
}

}  // namespace

ComponentNeighbourhood neighbourhood(const ConstraintTree& tree, Side side, ComponentId id) {
  const LeafId own = tree.leaf_of(side, id);  // throws mm::Error if unknown
  const ConnectivityGraph& g = tree.graph(side);
  const std::vector<std::vector<int>> adj = adjacency(g);
  ComponentNeighbourhood result;
  for (int y : adj[g.component_slot(id)]) {
    const LeafId leaf = tree.component_leaf(side, y);
    if (leaf == own)
      result.neighbouring_components.push_back(g.component_at(y).id);
    else
      result.neighbouring_leaves.push_back(leaf);
  }
  std::sort(result.neighbouring_leaves.begin(), result.neighbouring_leaves.end());
  result.neighbouring_leaves.erase(std::unique(result.neighbouring_leaves.begin(), result.neighbouring_leaves.end()),
                                   result.neighbouring_leaves.end());
  return result;
}

// Algorithm 4.3 (Compute_Complete_Component_Correspondence).
std::vector<ComponentPair> compute_complete_component_correspondence(const ConstraintTree& tree) {
  Completion completion(tree, /*reference=*/false);
  completion.run();
  return completion.result();
}

namespace detail {
std::vector<ComponentPair> compute_complete_component_correspondence_by_brute_force(const ConstraintTree& tree) {
  Completion completion(tree, /*reference=*/true);
  completion.run();
  return completion.result();
}
}  // namespace detail

std::vector<ConnectionPair> compute_connection_correspondence(const ConstraintTree& tree,
                                                              const std::vector<ComponentPair>& components) {
  const std::array<std::vector<int>, 2> node_of = node_index(tree, components);
  const ConnectivityGraph& gs = tree.graph(Side::kSource);
  const ConnectivityGraph& gt = tree.graph(Side::kTarget);
  // Connections joining two non-null nodes, grouped by the (unordered) pair of nodes.
  std::map<std::pair<int, int>, std::array<std::vector<int>, 2>> between;
  for (Side side : {Side::kSource, Side::kTarget}) {
    const ConnectivityGraph& g = tree.graph(side);
    for (int e = 0; e < g.connection_slots(); ++e) {
      if (!g.connection_alive(e)) continue;
      const auto& ends = g.connection_end_slots(e);
      const int a = node_of[side_index(side)][ends[0]], b = node_of[side_index(side)][ends[1]];
      if (components[a].null() || components[b].null()) continue;
      between[{std::min(a, b), std::max(a, b)}][side_index(side)].push_back(e);
    }
  }
  std::vector<int> partner(gs.connection_slots(), -1);
  std::vector<char> target_used(gt.connection_slots(), 0);
  for (auto& [nodes, lists] : between) {
    const std::vector<int>& es = lists[0];
    const std::vector<int>& fs = lists[1];
    if (es.empty() || fs.empty()) continue;
    bool positions = true;
    for (int e : es) positions &= gs.connection_at(e).position.has_value();
    for (int f : fs) positions &= gt.connection_at(f).position.has_value();
    if (!positions) {
      for (std::size_t i = 0; i < std::min(es.size(), fs.size()); ++i) {
        partner[es[i]] = fs[i];
        target_used[fs[i]] = 1;
      }
      continue;
    }
    // Nearest first: greedy over all pairs by (distance, source slot, target slot).
    std::vector<std::tuple<double, int, int>> options;
    for (int e : es)
      for (int f : fs)
        options.emplace_back((*gs.connection_at(e).position - *gt.connection_at(f).position).norm(), e, f);
    std::sort(options.begin(), options.end());
    for (const auto& [d, e, f] : options)
      if (partner[e] < 0 && !target_used[f]) {
        partner[e] = f;
        target_used[f] = 1;
      }
  }
  std::vector<ConnectionPair> pairs;
  for (int e = 0; e < gs.connection_slots(); ++e) {
    if (!gs.connection_alive(e)) continue;
    ConnectionPair p;
    p.source = gs.connection_at(e).id;
    if (partner[e] >= 0) p.target = gt.connection_at(partner[e]).id;
    pairs.push_back(std::move(p));
  }
  for (int f = 0; f < gt.connection_slots(); ++f)
    if (gt.connection_alive(f) && !target_used[f])
      pairs.push_back(ConnectionPair{std::nullopt, gt.connection_at(f).id});
  return pairs;
}

// Algorithm 4.4 (Calculate_Common_Connectivity_Graph).
CommonGraph calculate_common_connectivity_graph(const ConstraintTree& tree,
                                                const std::vector<ComponentPair>& components,
                                                const std::vector<ConnectionPair>& connections) {
  const std::array<std::vector<int>, 2> node_of = node_index(tree, components);
  CommonGraph graph;
  // Step 1: a correspondence node per component pair, a correspondence edge per connection pair.
  graph.nodes = components;
  // Step 2: each edge is incident to the nodes holding the end components of its connections (a
  // null connection contributes nothing).
  for (const ConnectionPair& pair : connections) {
    CommonGraph::Edge edge;
    edge.connections = pair;
    bool placed = false;
    for (Side side : {Side::kSource, Side::kTarget}) {
      const std::optional<ConnectionId>& id = side == Side::kSource ? pair.source : pair.target;
      if (!id) continue;
      const ConnectivityGraph& g = tree.graph(side);
      const auto& ends = g.connection_end_slots(g.connection_slot(*id));
      const std::array<int, 2> nodes{node_of[side_index(side)][ends[0]], node_of[side_index(side)][ends[1]]};
      if (!placed) {
        edge.nodes = nodes;
        placed = true;
      } else {
        MM_ASSERT((nodes == edge.nodes) || (nodes[0] == edge.nodes[1] && nodes[1] == edge.nodes[0]),
                  "connection pair (", *pair.source, ", ", *pair.target, ") joins different correspondence nodes");
      }
    }
    MM_ASSERT(placed, "a connection pair of two null connections");
    graph.edges.push_back(std::move(edge));
  }
  return graph;
}

CommonGraph with_pairs_nulled(const ConstraintTree& tree, const CommonGraph& common, const std::vector<int>& nodes) {
  struct Keyed {
    std::pair<int, int> key;
    ComponentPair pair;
  };
  std::vector<Keyed> out;
  // Per side and component slot: the node it was in (-1: none) and whether it is null now.
  std::array<std::vector<int>, 2> node_of;
  std::array<std::vector<char>, 2> null_now, refused;
  for (Side side : {Side::kSource, Side::kTarget}) {
    const int k = side_index(side);
    node_of[k].assign(tree.graph(side).component_slots(), -1);
    null_now[k].assign(tree.graph(side).component_slots(), 0);
    refused[k].assign(tree.graph(side).component_slots(), 0);
  }
  for (size_t n = 0; n < common.nodes.size(); ++n) {
    const ComponentPair& node = common.nodes[n];
    const bool nulled = std::find(nodes.begin(), nodes.end(), static_cast<int>(n)) != nodes.end();
    MM_ASSERT(!nulled || !node.null(), "node ", n, " is null already");
    for (Side side : {Side::kSource, Side::kTarget}) {
      const int k = side_index(side);
      for (ComponentId c : side == Side::kSource ? node.source : node.target) {
        const int slot = tree.graph(side).component_slot(c);
        node_of[k][slot] = static_cast<int>(n);
        null_now[k][slot] = node.null() || nulled;
        refused[k][slot] = nulled;
      }
    }
    if (!node.null() && !nulled) {
      const int first = tree.graph(Side::kSource).component_slot(node.source.front());
      out.push_back({{0, first}, node});
    }
  }
  for (Side side : {Side::kSource, Side::kTarget}) {
    const int k = side_index(side);
    const ConnectivityGraph& g = tree.graph(side);
    const auto adj = adjacency(g);
    std::vector<int> root(g.component_slots());
    std::iota(root.begin(), root.end(), 0);
    auto find = [&](int x) {
      while (root[x] != x) x = root[x] = root[root[x]];
      return x;
    };
    for (int s = 0; s < g.component_slots(); ++s)
      if (null_now[k][s])
        for (int y : adj[s])
          if (null_now[k][y]) {
            const int a = find(s), b = find(y);
            if (a != b) root[std::max(a, b)] = std::min(a, b);
          }
    std::map<int, ComponentPair> classes;
    std::map<int, bool> any_refused;
    for (int s = 0; s < g.component_slots(); ++s) {
      if (!null_now[k][s]) continue;
      ComponentPair& node = classes[find(s)];
      (side == Side::kSource ? node.source : node.target).push_back(g.component_at(s).id);
      node.rule = common.nodes[node_of[k][s]].rule;
      any_refused[find(s)] = any_refused[find(s)] || refused[k][s];
    }
    for (auto& [first, node] : classes) {
      if (any_refused[first])
        node.rule = PairRule::kRefused;
      else if (node.source.size() + node.target.size() > 1)
        node.rule = PairRule::kHeuristic2;
      out.push_back({{k, first}, std::move(node)});
    }
  }
  std::sort(out.begin(), out.end(), [](const Keyed& a, const Keyed& b) { return a.key < b.key; });
  std::vector<ComponentPair> components;
  for (Keyed& n : out) components.push_back(std::move(n.pair));
  const std::vector<ConnectionPair> connections = compute_connection_correspondence(tree, components);
  return calculate_common_connectivity_graph(tree, components, connections);
}

CommonGraph complete_correspondence(const ConstraintTree& tree) {
  const std::vector<ComponentPair> components = compute_complete_component_correspondence(tree);
  const std::vector<ConnectionPair> connections = compute_connection_correspondence(tree, components);
  return calculate_common_connectivity_graph(tree, components, connections);
}

}  // namespace mm::global
