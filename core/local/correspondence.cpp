// Local-level correspondence (thesis 4.2.1-4.2.3). See correspondence.h for the rules and
// docs/local.md for the choices where the thesis is vague.
#include "core/local/correspondence.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <set>

#include "core/base/error.h"

namespace mm::local {

const char* origin_name(Origin origin) {
  switch (origin) {
    case Origin::kUser:
      return "user";
    case Origin::kImplied:
      return "implied";
    case Origin::kAssumed:
      return "assumed";
  }
  return "?";
}

const char* rule_name(Rule rule) {
  switch (rule) {
    case Rule::kUser:
      return "user";
    case Rule::kConnectionPair:
      return "connection-pair";
    case Rule::kCarriedAcross:
      return "carried-across";
    case Rule::kNullComponent:
      return "null-component";
    case Rule::kMergedBoundary:
      return "merged-boundary";
    case Rule::kLoopOpposite:
      return "loop-opposite";
    case Rule::kLoopNearestFeature:
      return "loop-nearest-feature";
    case Rule::kSharedLoop:
      return "shared-loop";
    case Rule::kTip:
      return "tip";
    case Rule::kParallelConnections:
      return "parallel-connections";
    case Rule::kPrincipalAxes:
      return "principal-axes";
  }
  return "?";
}

int PairFeatures::count(Origin origin) const {
  return static_cast<int>(
      std::count_if(pairs.begin(), pairs.end(), [&](const FeaturePair& p) { return p.origin == origin; }));
}

int LocalStage::pair_of_node(int node) const {
  for (size_t i = 0; i < pairs.size(); ++i)
    if (pairs[i].node == node) return static_cast<int>(i);
  return -1;
}

int LocalStage::count(Origin origin) const {
  int n = 0;
  for (const auto& p : pairs) n += p.count(origin);
  return n;
}

std::string node_name(const Document& doc, const global::ComponentPair& node) {
  auto side = [&](Side s) {
    const auto& ids = node_components(node, s);
    if (ids.empty()) return std::string("(none)");
    std::string out;
    for (auto id : ids) out += (out.empty() ? "" : "+") + doc.model(s).decomposition.find(id)->name;
    return out;
  };
  return side(Side::kSource) + " \u2194 " + side(Side::kTarget);
}

namespace {

constexpr double kTie = 1e-9;  // relative tolerance for equal distances

using Key = std::vector<int>;  // a loop's sorted edge indices

struct LoopInfo {
  RegionLoop loop;
  std::set<ComponentId> across;  // components on the other side; -1 for a hole of the mesh
};

struct SideLoops {
  std::vector<LoopInfo> loops;
  std::map<Key, int> by_key;
  const LoopInfo* find(const Key& key) const {
    auto it = by_key.find(key);
    return it == by_key.end() ? nullptr : &loops[it->second];
  }
};

// A loop pair while it is being built.
struct WorkLoopPair {
  Key key[2];
  bool interior = false;  // a user loop pair that is not on boundaries (its own loops, one pair)
  std::vector<VertexHandle> interior_path[2];
  int interior_pair = -1;
  Origin origin = Origin::kImplied;
  Rule rule = Rule::kConnectionPair;
  std::string reason;
  int user_index = -1;
  bool aligned = false;
  std::vector<LoopPair::VertexPair> vertices;
  std::vector<int> pairs;  // final membership
};

// A user pair after its vertices are resolved.
struct UserPair {
  int index = -1;
  FeatureType type[2];
  std::vector<VertexHandle> picks[2];
  // Loop features lying on one boundary loop of a pre-merge region: that loop's key.
  std::optional<Key> boundary[2];
  std::set<ComponentId> boundary_across[2];
  int boundary_pair = -1;  // the pair whose pre-merge region has the boundary loop(s)
  bool mixed = false;
};

std::string user_label(int index) {
  return cat("feature pair ", index + 1);
}

// A user pair that cannot be used; compute_local reports it as inactive, check_feature_pair refuses it.
struct UserPairError : Error {
  UserPairError(int index, const std::string& message) : Error(message), user_index(index) {}
  int user_index;
};

class Builder {
 public:
  // `active[i]` false: user pair i is left out (it was found invalid).
  Builder(const Document& doc, const GlobalStage& global, const std::vector<FeaturePairSpec>& specs,
          const std::vector<char>& active)
      : doc_(doc), global_(global), specs_(specs), active_(active) {
    for (int k = 0; k < 2; ++k) {
      dec_[k] = &doc.model(static_cast<Side>(k)).decomposition;
      mesh_[k] = &dec_[k]->mesh();
    }
  }

  LocalStage run() {
    setup_nodes();
    resolve_user_pairs();
    pre_merge_loops();
    classify_user_loops();
    connection_pairs();
    null_component_pairs();
    merge_back();
    final_loops();
    user_features();
    tips_and_axes();
    align_loops();
    return assemble();
  }

 private:
  // ---- basics ----
  const TriMesh& mesh(int k) const { return *mesh_[k]; }
  const Decomposition& dec(int k) const { return *dec_[k]; }
  std::string comp_name(int k, ComponentId id) const {
    if (id < 0) return "(open boundary)";
    const auto* c = dec(k).find(id);
    return c ? c->name : cat("#", id);
  }
  std::string comp_names(int k, const std::set<ComponentId>& ids) const {
    std::string s;
    for (auto id : ids) s += cat(s.empty() ? "" : ", ", "`", comp_name(k, id), "`");
    return s;
  }
  std::string comp_names(int k, const std::vector<ComponentId>& ids) const {
    return comp_names(k, std::set<ComponentId>(ids.begin(), ids.end()));
  }
  int vid(int k, VertexHandle v) const { return file_index(mesh(k), v); }

  std::vector<FaceHandle> faces_of(int k, const std::vector<ComponentId>& comps) const {
    std::set<ComponentId> s(comps.begin(), comps.end());
    std::vector<FaceHandle> out;
    const auto& labels = dec(k).face_labels();
    for (size_t f = 0; f < labels.size(); ++f)
      if (s.count(labels[f])) out.push_back(mesh(k).face_handle(static_cast<int>(f)));
    return out;
  }

  SideLoops loops_of(int k, const Region& region) const {
    SideLoops out;
    for (auto& loop : region_loops(region)) {
      LoopInfo info;
      for (auto h : loop.halfedges) {
        auto g = mesh(k).opposite_face_handle(h);
        info.across.insert(g.is_valid() ? dec(k).component_of(g) : -1);
      }
      info.loop = std::move(loop);
      out.by_key[info.loop.key] = static_cast<int>(out.loops.size());
      out.loops.push_back(std::move(info));
    }
    return out;
  }

  std::set<ComponentId> touched(int k, VertexHandle v) const {
    std::set<ComponentId> s;
    for (auto f : mesh(k).vf_range(v)) s.insert(dec(k).component_of(f));
    return s;
  }

  // ---- 1. nodes ----
  void setup_nodes() {
    const auto& nodes = global_.common.nodes;
    node_pair_.assign(nodes.size(), -1);
    node_null_.assign(nodes.size(), -1);
    for (size_t n = 0; n < nodes.size(); ++n) {
      const auto& node = nodes[n];
      for (int k = 0; k < 2; ++k)
        for (auto id : node_components(node, static_cast<Side>(k))) comp_node_[k][id] = static_cast<int>(n);
      if (node.null()) {
        NullFeatures nf;
        nf.node = static_cast<int>(n);
        nf.side = node.source.empty() ? Side::kTarget : Side::kSource;
        nf.components = node_components(node, nf.side);
        node_null_[n] = static_cast<int>(out_.nulls.size());
        out_.nulls.push_back(std::move(nf));
      } else {
        PairFeatures pf;
        pf.node = static_cast<int>(n);
        pf.name = node_name(doc_, node);
        pf.source_components = node.source;
        pf.target_components = node.target;
        std::set<ComponentId> adjacent[2];
        for (int k = 0; k < 2; ++k) {
          const auto& comps = pf.components(static_cast<Side>(k));
          for (auto c : comps)
            for (auto nb : dec(k).neighbours(c))
              if (std::find(comps.begin(), comps.end(), nb) == comps.end()) adjacent[k].insert(nb);
        }
        pf.adjacent_components = static_cast<int>(adjacent[0].size() + adjacent[1].size());
        node_pair_[n] = static_cast<int>(out_.pairs.size());
        out_.pairs.push_back(std::move(pf));
      }
    }
  }
  int pair_of_comp(int k, ComponentId c) const {
    auto it = comp_node_[k].find(c);
    return it == comp_node_[k].end() ? -1 : node_pair_[it->second];
  }
  int null_of_comp(int k, ComponentId c) const {
    auto it = comp_node_[k].find(c);
    return it == comp_node_[k].end() ? -1 : node_null_[it->second];
  }

  // ---- 2. user pairs: vertices and types ----
  void resolve_user_pairs() {
    for (size_t i = 0; i < specs_.size(); ++i) {
      if (!active_[i]) continue;
      UserPair u;
      u.index = static_cast<int>(i);
      for (int k = 0; k < 2; ++k) {
        const Side side = static_cast<Side>(k);
        const FeatureSpec& f = k == 0 ? specs_[i].source : specs_[i].target;
        const std::string what = cat(user_label(u.index), ", ", side_name(side));
        u.type[k] = f.type;
        if (f.vertices.empty())
          throw UserPairError(u.index, cat(what, ": the feature has no vertices; pick at least one"));
        if (f.type == FeatureType::kVertex && f.vertices.size() != 1)
          throw UserPairError(u.index, cat(what, ": a feature vertex is one vertex, got ", f.vertices.size(),
                                           "; make it a line or pick one vertex"));
        if (f.type == FeatureType::kLine && f.vertices.size() < 2)
          throw UserPairError(
              u.index, cat(what, ": a feature line needs at least two picked vertices, got ", f.vertices.size()));
        for (int v : f.vertices) {
          try {
            u.picks[k].push_back(doc_.model(side).vertex(v));
          } catch (const Error& e) {
            throw UserPairError(u.index, cat(what, ": ", e.what()));
          }
        }
      }
      users_.push_back(std::move(u));
    }
  }

  // ---- 3. pre-merge regions ----
  void pre_merge_loops() {
    for (auto& pf : out_.pairs) {
      std::array<SideLoops, 2> loops;
      for (int k = 0; k < 2; ++k) {
        Region region(mesh(k), faces_of(k, pf.components(static_cast<Side>(k))));
        loops[k] = loops_of(k, region);
      }
      pre_.push_back(std::move(loops));
    }
    for (auto& nf : out_.nulls) {
      const int k = side_index(nf.side);
      Region region(mesh(k), faces_of(k, nf.components));
      null_loops_.push_back(loops_of(k, region));
    }
  }

  // The null node (index into nulls) all of a loop's `across` components belong to, or -1.
  int null_across(int k, const std::set<ComponentId>& across) const {
    int g = -2;
    for (auto c : across) {
      const int n = c < 0 ? -1 : null_of_comp(k, c);
      if (n < 0 || (g != -2 && g != n)) return -1;
      g = n;
    }
    return g < 0 ? -1 : g;
  }
  // The pair all of a loop's `across` components belong to (final components), or -1.
  int pair_across(int k, const std::set<ComponentId>& across) const {
    int p = -2;
    for (auto c : across) {
      int q = -1;
      for (size_t i = 0; i < out_.pairs.size(); ++i) {
        const auto& comps = out_.pairs[i].components(static_cast<Side>(k));
        if (std::find(comps.begin(), comps.end(), c) != comps.end()) q = static_cast<int>(i);
      }
      if (q < 0 || (p != -2 && p != q)) return -1;
      p = q;
    }
    return p < 0 ? -1 : p;
  }

  // Candidate pairs (by `pairs` index) whose components on each side are touched by all picks.
  std::vector<int> candidate_pairs(const UserPair& u) const {
    std::set<ComponentId> common[2];
    for (int k = 0; k < 2; ++k) {
      common[k] = touched(k, u.picks[k][0]);
      for (auto v : u.picks[k]) {
        const auto t = touched(k, v);
        std::set<ComponentId> both;
        std::set_intersection(common[k].begin(), common[k].end(), t.begin(), t.end(), std::inserter(both, both.end()));
        common[k] = both;
      }
    }
    std::vector<int> out;
    for (size_t p = 0; p < out_.pairs.size(); ++p) {
      bool ok = true;
      for (int k = 0; k < 2 && ok; ++k) {
        const auto& comps = out_.pairs[p].components(static_cast<Side>(k));
        ok = std::any_of(comps.begin(), comps.end(), [&](ComponentId c) { return common[k].count(c) > 0; });
      }
      if (ok) out.push_back(static_cast<int>(p));
    }
    return out;
  }

  // Why no component pair holds a user pair: for the error message.
  [[noreturn]] void refuse_placement(const UserPair& u) const {
    const std::string who = user_label(u.index);
    std::set<ComponentId> common[2];
    for (int k = 0; k < 2; ++k) {
      const Side side = static_cast<Side>(k);
      common[k] = touched(k, u.picks[k][0]);
      for (auto v : u.picks[k]) {
        const auto t = touched(k, v);
        std::set<ComponentId> both;
        std::set_intersection(common[k].begin(), common[k].end(), t.begin(), t.end(), std::inserter(both, both.end()));
        if (both.empty())
          throw UserPairError(
              u.index, cat(who, ": the ", side_name(side), " feature's vertices ", vid(k, u.picks[k][0]), " and ",
                           vid(k, v), " lie in different components (", comp_names(k, common[k]), " and ",
                           comp_names(k, t), "); a feature lies within one component"));
        common[k] = both;
      }
      bool any_paired = false;
      for (auto c : common[k]) any_paired |= pair_of_comp(k, c) >= 0;
      if (!any_paired)
        throw UserPairError(u.index,
                            cat(who, ": the ", side_name(side), " feature lies in ", comp_names(k, common[k]),
                                ", which has no counterpart on the ", side_name(opposite(side)),
                                " mesh; pair features only within corresponding components (to say where a component "
                                "without counterpart grows from, pair its boundary with a line or vertex, Fig 4.22)"));
    }
    std::string counterparts;
    for (auto c : common[0]) {
      const int p = pair_of_comp(0, c);
      if (p >= 0)
        counterparts += cat(counterparts.empty() ? "" : "; ", "`", comp_name(0, c), "` corresponds to ",
                            comp_names(1, out_.pairs[p].target_components));
    }
    throw UserPairError(
        u.index, cat(who, ": it pairs a feature of ", comp_names(0, common[0]), " (source) with one of ",
                     comp_names(1, common[1]), " (target), which are not corresponding components (", counterparts,
                     "); pair features of corresponding components, or add a constraint that pairs them"));
  }

  // ---- 4. user loops on boundaries, mixed pairs ----
  void classify_user_loops() {
    for (auto& u : users_) {
      if (u.type[0] != FeatureType::kLoop && u.type[1] != FeatureType::kLoop) continue;
      const std::string who = user_label(u.index);
      // The pre-merge pair and loop a loop feature's picks all lie on.
      for (const int p : candidate_pairs(u)) {
        bool found_any = false;
        for (int k = 0; k < 2; ++k) {
          if (u.type[k] != FeatureType::kLoop) continue;
          for (const auto& info : pre_[p][k].loops) {
            bool all = true;
            for (auto v : u.picks[k])
              all &= std::find(info.loop.vertices.begin(), info.loop.vertices.end(), v) != info.loop.vertices.end();
            if (all) {
              u.boundary[k] = info.loop.key;
              u.boundary_across[k] = info.across;
              found_any = true;
              break;
            }
          }
        }
        if (found_any) {
          u.boundary_pair = p;
          break;
        }
      }
      const bool b0 = u.boundary[0].has_value(), b1 = u.boundary[1].has_value();
      if (!b0 && !b1) continue;  // interior loops: built after the merges
      if (u.boundary_pair < 0) refuse_placement(u);
      for (int k = 0; k < 2; ++k) {
        const Side side = static_cast<Side>(k);
        if (!u.boundary[k]) continue;
        const int other = 1 - k;
        const bool towards_null = null_across(k, u.boundary_across[k]) >= 0;
        if (u.type[other] == FeatureType::kLoop && !u.boundary[other])
          throw UserPairError(
              u.index,
              cat(who, ": it pairs the ", side_name(side), " boundary between ",
                  comp_names(k, pre_pair_comps(u.boundary_pair, k)), " and ", comp_names(k, u.boundary_across[k]),
                  " with an interior loop of the ", side_name(opposite(side)),
                  " mesh; pair a boundary with a boundary, or (for a component without counterpart) with a "
                  "line or a vertex"));
        if (u.type[other] != FeatureType::kLoop) {
          if (!towards_null)
            throw UserPairError(
                u.index,
                cat(who, ": the ", side_name(side), " loop is the boundary between ",
                    comp_names(k, pre_pair_comps(u.boundary_pair, k)), " and ", comp_names(k, u.boundary_across[k]),
                    ", which both have counterparts; a boundary between corresponding components can only be "
                    "paired with a boundary (mixed pairs are for the boundary of a component without "
                    "counterpart, Fig 4.22)"));
          if (u.mixed)
            throw UserPairError(u.index,
                                cat(who, ": both features are loops on boundaries of components without counterpart"));
          u.mixed = true;
        }
      }
    }
  }
  std::vector<ComponentId> pre_pair_comps(int p, int k) const { return out_.pairs[p].components(static_cast<Side>(k)); }

  // ---- loop pair store ----
  int find_loop_pair(const Key& s, const Key& t) const {
    for (size_t i = 0; i < lps_.size(); ++i)
      if (!lps_[i].interior && lps_[i].key[0] == s && lps_[i].key[1] == t) return static_cast<int>(i);
    return -1;
  }
  // Is the side-k loop `key` of pair p already in a loop pair whose other loop is also p's (in the
  // pre-merge or the final loops)?
  bool claimed(const std::vector<std::array<SideLoops, 2>>& table, int p, int k, const Key& key) const {
    for (const auto& lp : lps_)
      if (!lp.interior && lp.key[k] == key && table[p][1 - k].find(lp.key[1 - k])) return true;
    return false;
  }
  int add_loop_pair(const Key& s, const Key& t, Origin origin, Rule rule, std::string reason, int user_index) {
    if (const int i = find_loop_pair(s, t); i >= 0) return i;
    WorkLoopPair lp;
    lp.key[0] = s;
    lp.key[1] = t;
    lp.origin = origin;
    lp.rule = rule;
    lp.reason = std::move(reason);
    lp.user_index = user_index;
    lps_.push_back(std::move(lp));
    return static_cast<int>(lps_.size()) - 1;
  }

  // ---- 5. implied loop pairs from G_st (a), user boundary pairs, parallel connections ----
  void connection_pairs() {
    // User pairs of boundaries come first: they are never overridden.
    std::set<Key> user_keys[2];
    for (const auto& u : users_) {
      if (!u.boundary[0] || !u.boundary[1]) continue;
      add_loop_pair(*u.boundary[0], *u.boundary[1], Origin::kUser, Rule::kUser, "the user's pair of boundaries",
                    u.index);
      user_keys[0].insert(*u.boundary[0]);
      user_keys[1].insert(*u.boundary[1]);
    }
    // Connection pairs grouped by the two correspondence nodes they join.
    struct Edge {
      Key key[2];
      std::string reason;
    };
    std::map<std::pair<int, int>, std::vector<Edge>> groups;
    for (const auto& e : global_.common.edges) {
      if (!e.connections.source || !e.connections.target) continue;
      const int n1 = e.nodes[0], n2 = e.nodes[1];
      if (n1 < 0 || n2 < 0 || node_pair_[n1] < 0 || node_pair_[n2] < 0) continue;
      const int ci[2] = {std::stoi(*e.connections.source), std::stoi(*e.connections.target)};
      Edge edge;
      bool ok = true;
      for (int k = 0; k < 2 && ok; ++k) {
        const Connection& c = dec(k).connections().at(ci[k]);
        const int edge_index = mesh(k).edge_handle(c.halfedges.front()).idx();
        ok = false;
        for (const auto& info : pre_[node_pair_[n1]][k].loops)
          if (std::binary_search(info.loop.key.begin(), info.loop.key.end(), edge_index)) {
            edge.key[k] = info.loop.key;
            ok = true;
          }
      }
      if (!ok) continue;
      const Connection& cs = dec(0).connections().at(ci[0]);
      const Connection& ct = dec(1).connections().at(ci[1]);
      edge.reason = cat("connection pair of G_st: source `", comp_name(0, cs.a), "`\u2013`", comp_name(0, cs.b),
                        "` (connection ", ci[0], ") with target `", comp_name(1, ct.a), "`\u2013`", comp_name(1, ct.b),
                        "` (connection ", ci[1], ")");
      groups[{std::min(n1, n2), std::max(n1, n2)}].push_back(std::move(edge));
    }
    for (auto& [nodes, edges] : groups) {
      // Fig 4.17: once the user pairs some of the boundaries between the same two components, the
      // remaining ones are re-assigned among themselves, keeping G_st's relative order.
      bool user_fixed = false;
      for (const auto& e : edges) user_fixed |= user_keys[0].count(e.key[0]) || user_keys[1].count(e.key[1]);
      if (edges.size() >= 2 && user_fixed) {
        std::vector<Key> free_s, free_t;
        for (const auto& e : edges) {
          if (!user_keys[0].count(e.key[0])) free_s.push_back(e.key[0]);
          if (!user_keys[1].count(e.key[1])) free_t.push_back(e.key[1]);
        }
        for (size_t i = 0; i < std::min(free_s.size(), free_t.size()); ++i)
          add_loop_pair(free_s[i], free_t[i], Origin::kAssumed, Rule::kParallelConnections,
                        cat("the remaining connections between `", comp_name(0, pair_comp(nodes.first, 0)), "` and `",
                            comp_name(0, pair_comp(nodes.second, 0)),
                            "` re-assigned consistently with the user's pair of boundaries (Fig 4.17)"),
                        -1);
        continue;
      }
      for (const auto& e : edges) {
        if (user_keys[0].count(e.key[0]) || user_keys[1].count(e.key[1])) continue;  // the user's pair wins
        add_loop_pair(e.key[0], e.key[1], Origin::kImplied, Rule::kConnectionPair, e.reason, -1);
      }
    }
  }
  ComponentId pair_comp(int node, int k) const {
    const auto& ids = node_components(global_.common.nodes[node], static_cast<Side>(k));
    return ids.empty() ? -1 : ids.front();
  }

  // ---- 6. implied loop pairs for the null-component case (c), Fig 4.14 ----
  void null_component_pairs() {
    struct Proposal {
      Key key[2];
      std::string reason;
    };
    for (size_t p = 0; p < out_.pairs.size(); ++p) {
      std::vector<Proposal> proposals;
      for (int k = 0; k < 2; ++k) {
        const int y = 1 - k;
        for (const auto& info : pre_[p][k].loops) {
          if (claimed(pre_, static_cast<int>(p), k, info.loop.key) || mixed_claimed(k, info.loop.key)) continue;
          const int g = null_across(k, info.across);
          if (g < 0) continue;
          const auto& group = out_.nulls[g].components;
          // The components next to the null group, other than this pair's.
          std::set<ComponentId> beyond;
          for (auto c : group)
            for (auto nb : dec(k).neighbours(c)) {
              if (std::find(group.begin(), group.end(), nb) != group.end()) continue;
              const auto& own = out_.pairs[p].components(static_cast<Side>(k));
              if (std::find(own.begin(), own.end(), nb) != own.end()) continue;
              beyond.insert(nb);
            }
          std::set<Key> found;
          std::string via;
          for (auto c2 : beyond) {
            const int q = pair_of_comp(k, c2);
            if (q < 0 || q == static_cast<int>(p)) continue;
            const auto& counterpart = out_.pairs[q].components(static_cast<Side>(y));
            for (const auto& other : pre_[p][y].loops) {
              if (claimed(pre_, static_cast<int>(p), y, other.loop.key)) continue;
              bool all = !other.across.empty();
              for (auto c : other.across)
                all &= std::find(counterpart.begin(), counterpart.end(), c) != counterpart.end();
              if (all) {
                found.insert(other.loop.key);
                via = cat("`", comp_name(k, c2), "` (", side_name(static_cast<Side>(k)), ") corresponds to ",
                          comp_names(y, counterpart));
              }
            }
          }
          if (found.size() != 1) continue;
          Proposal prop;
          prop.key[k] = info.loop.key;
          prop.key[y] = *found.begin();
          prop.reason =
              cat(comp_names(k, group), " has no counterpart and lies between ",
                  comp_names(k, out_.pairs[p].components(static_cast<Side>(k))), " and the component(s) beyond it; ",
                  via, ", so this boundary pairs with the boundary between ",
                  comp_names(y, out_.pairs[p].components(static_cast<Side>(y))), " and ",
                  comp_names(y, pre_[p][y].find(prop.key[y])->across), " (thesis 4.2.2, Fig 4.14)");
          proposals.push_back(std::move(prop));
        }
      }
      // A loop proposed with two different counterparts is ambiguous: it stays a potential feature.
      for (const auto& prop : proposals) {
        int clashes = 0;
        for (const auto& other : proposals)
          if ((other.key[0] == prop.key[0]) != (other.key[1] == prop.key[1])) ++clashes;
        if (clashes == 0)
          add_loop_pair(prop.key[0], prop.key[1], Origin::kImplied, Rule::kNullComponent, prop.reason, -1);
      }
    }
  }

  // ---- 7. null components: constructed, or merged back (4.2.6) ----
  void merge_back() {
    for (size_t g = 0; g < out_.nulls.size(); ++g) {
      auto& nf = out_.nulls[g];
      const int k = side_index(nf.side);
      bool all_paired = !null_loops_[g].loops.empty();
      std::map<int, double> shared;  // pair -> boundary length
      for (const auto& info : null_loops_[g].loops) {
        NullFeatures::Boundary b;
        b.loop = info.loop.vertices;
        b.adjacent = info.across.empty() ? -1 : *info.across.begin();
        b.pair = pair_across(k, info.across);
        if (b.pair >= 0) shared[b.pair] += info.loop.length;
        // The same edges as a loop of the adjacent pair: its counterpart there.
        bool paired = false;
        for (const auto& lp : lps_) {
          if (lp.interior || lp.key[k] != info.loop.key) continue;
          paired = true;
          b.reason = lp.reason;
        }
        for (const auto& u : users_)
          if (u.mixed && u.boundary[k] && *u.boundary[k] == info.loop.key) {
            paired = true;
            b.reason = cat("the user's mixed pair (", user_label(u.index), ", Fig 4.22)");
          }
        all_paired &= paired;
        nf.boundaries.push_back(std::move(b));
      }
      if (all_paired || shared.empty()) continue;
      int best = -1;
      for (auto [p, len] : shared)
        if (best < 0 || len > shared[best] * (1 + kTie)) best = p;
      nf.merged_into = best;
      auto& pf = out_.pairs[best];
      auto& comps = nf.side == Side::kSource ? pf.source_components : pf.target_components;
      auto& merged = nf.side == Side::kSource ? pf.merged_source : pf.merged_target;
      for (auto c : nf.components) {
        comps.push_back(c);
        merged.push_back(c);
      }
    }
  }

  // ---- 8. final regions and loops; loop pair membership; potential features ----
  void final_loops() {
    for (auto& pf : out_.pairs) {
      std::array<std::unique_ptr<Region>, 2> regions;
      std::array<SideLoops, 2> loops;
      for (int k = 0; k < 2; ++k) {
        regions[k] = std::make_unique<Region>(mesh(k), faces_of(k, pf.components(static_cast<Side>(k))));
        loops[k] = loops_of(k, *regions[k]);
      }
      regions_.push_back(std::move(regions));
      final_.push_back(std::move(loops));
    }
    // Boundaries between two pairs that only a merge created: paired when unique (docs/local.md).
    for (size_t p = 0; p < out_.pairs.size(); ++p) {
      std::map<int, std::vector<Key>> towards[2];  // other pair -> unclaimed loops towards it
      for (int k = 0; k < 2; ++k)
        for (const auto& info : final_[p][k].loops) {
          if (claimed(final_, static_cast<int>(p), k, info.loop.key)) continue;
          const int q = pair_across(k, info.across);
          if (q >= 0) towards[k][q].push_back(info.loop.key);
        }
      for (auto& [q, keys] : towards[0]) {
        auto it = towards[1].find(q);
        if (keys.size() != 1 || it == towards[1].end() || it->second.size() != 1) continue;
        add_loop_pair(keys[0], it->second[0], Origin::kImplied, Rule::kMergedBoundary,
                      cat("the only boundary between the regions of ", out_.pairs[p].name, " and ", out_.pairs[q].name,
                          " on each mesh, after merging components without counterpart back"),
                      -1);
      }
    }
    for (auto& lp : lps_) {
      lp.pairs.clear();
      for (size_t p = 0; p < out_.pairs.size(); ++p)
        if (final_[p][0].find(lp.key[0]) && final_[p][1].find(lp.key[1])) lp.pairs.push_back(static_cast<int>(p));
    }
    // Potential features: boundaries of the pre-merge regions left unpaired, and unpaired boundaries
    // of the final regions (which block patch partitioning).
    for (size_t p = 0; p < out_.pairs.size(); ++p) {
      auto& pf = out_.pairs[p];
      for (int k = 0; k < 2; ++k) {
        const Side side = static_cast<Side>(k);
        for (const auto& info : pre_[p][k].loops) {
          if (claimed(pre_, static_cast<int>(p), k, info.loop.key) || mixed_claimed(k, info.loop.key) ||
              final_[p][k].find(info.loop.key))
            continue;
          PotentialFeature pot;
          pot.side = side;
          pot.loop = info.loop.vertices;
          pot.across.assign(info.across.begin(), info.across.end());
          pot.note = cat("the boundary with ", comp_names(k, info.across),
                         ", which has no counterpart, is unpaired: ", comp_names(k, info.across),
                         " is merged back into ", pf.name, " (pair this boundary with a line or vertex of the ",
                         side_name(opposite(side)), " mesh to make it grow from there instead, Fig 4.22)");
          pf.potential.push_back(std::move(pot));
        }
        for (const auto& info : final_[p][k].loops) {
          if (claimed(final_, static_cast<int>(p), k, info.loop.key) || mixed_claimed(k, info.loop.key)) continue;
          PotentialFeature pot;
          pot.side = side;
          pot.loop = info.loop.vertices;
          pot.across.assign(info.across.begin(), info.across.end());
          pot.blocks_layout = true;
          pot.note = cat("the ", side_name(side), " boundary with ", comp_names(k, info.across),
                         " has no counterpart that the framework can deduce; pair it with a feature of the ",
                         side_name(opposite(side)), " mesh");
          pf.potential.push_back(std::move(pot));
        }
      }
    }
  }
  bool mixed_claimed(int k, const Key& key) const {
    for (const auto& u : users_)
      if (u.mixed && u.boundary[k] && *u.boundary[k] == key) return true;
    return false;
  }

  // The path of a final loop of pair p, oriented with p's region on its left.
  const std::vector<VertexHandle>& loop_path(int p, int k, const Key& key) const {
    const auto* info = final_[p][k].find(key);
    MM_ASSERT(info, "loop not in the pair's region");
    return info->loop.vertices;
  }

  // ---- 9. user features in their pairs ----
  struct PointPair {
    VertexHandle s, t;
    int user_index;
    std::string what;  // "vertex" or "line end"
  };

  void user_features() {
    pair_lists_.resize(out_.pairs.size());
    for (auto& u : users_) {
      const std::string who = user_label(u.index);
      if (u.boundary[0] && u.boundary[1]) {
        const int lp = find_loop_pair(*u.boundary[0], *u.boundary[1]);
        MM_ASSERT(lp >= 0, "user boundary pair missing");
        if (lps_[lp].pairs.empty())
          out_.inactive.push_back({u.index, cat(who,
                                                " pairs boundaries that are no longer boundaries of one component "
                                                "pair (a component without counterpart was merged back)")});
        continue;
      }
      if (u.mixed) {
        const int k = u.boundary[0] ? 0 : 1;
        int p = -1;
        for (size_t q = 0; q < out_.pairs.size(); ++q)
          if (final_[q][k].find(*u.boundary[k])) p = static_cast<int>(q);
        if (p < 0) {
          out_.inactive.push_back(
              {u.index, cat(who, " pairs a boundary that vanished (its component was merged back)")});
          continue;
        }
        FeaturePair fp;
        for (int s = 0; s < 2; ++s) {
          Feature& f = s == 0 ? fp.source : fp.target;
          f.type = u.type[s];
          f.picks = u.picks[s];
          if (s == k) {
            f.path = loop_path(p, k, *u.boundary[k]);
            f.boundary = true;
          } else {
            f.path = build_path(p, s, u, who);
          }
        }
        fp.origin = Origin::kUser;
        fp.rule = Rule::kUser;
        fp.reason = "the user's mixed pair: where the component without counterpart grows from (Fig 4.22)";
        fp.user_index = u.index;
        pair_lists_[p].push_back(std::move(fp));
        continue;
      }
      const auto candidates = candidate_pairs(u);
      if (candidates.empty()) refuse_placement(u);
      for (int k = 0; k < 2; ++k)
        if (u.type[k] != u.type[1 - k])
          throw UserPairError(
              u.index, cat(who, ": it pairs a ", type_word(u.type[0]), " with a ", type_word(u.type[1]),
                           "; features of different types can be paired only when one is the boundary of a component "
                           "without counterpart (Fig 4.22)"));
      const int primary = candidates.front();
      FeaturePair fp;
      fp.source.type = u.type[0];
      fp.target.type = u.type[1];
      fp.source.picks = u.picks[0];
      fp.target.picks = u.picks[1];
      fp.source.path = build_path(primary, 0, u, who);
      fp.target.path = build_path(primary, 1, u, who);
      // A line may end on a boundary (its end is then a feature vertex of that loop), but neither a
      // line's inner vertices nor an interior loop may touch one: the features would merge.
      if (u.type[0] != FeatureType::kVertex)
        for (int k = 0; k < 2; ++k) {
          const auto& path = k == 0 ? fp.source.path : fp.target.path;
          const size_t first = u.type[k] == FeatureType::kLine ? 1 : 0;
          const size_t last = u.type[k] == FeatureType::kLine ? path.size() - 1 : path.size();
          for (size_t i = first; i < last; ++i)
            if (regions_[primary][k]->on_boundary(path[i]))
              throw UserPairError(u.index, cat(who, ": the ", side_name(static_cast<Side>(k)), " ",
                                               type_word(u.type[k]), " touches a boundary of its component at vertex ",
                                               vid(k, path[i]), "; a feature ", type_word(u.type[k]),
                                               " inside a component must stay off its boundaries (only a line's ends "
                                               "may lie on one); pick vertices away from the boundary"));
        }
      fp.origin = Origin::kUser;
      fp.rule = Rule::kUser;
      fp.reason = "specified by the user";
      fp.user_index = u.index;
      if (u.type[0] == FeatureType::kLoop) {
        // An interior loop pair: aligned like a boundary loop pair, in its pair only.
        WorkLoopPair lp;
        lp.interior = true;
        lp.interior_path[0] = fp.source.path;
        lp.interior_path[1] = fp.target.path;
        lp.interior_pair = primary;
        lp.pairs = {primary};
        lp.origin = Origin::kUser;
        lp.rule = Rule::kUser;
        lp.reason = fp.reason;
        lp.user_index = u.index;
        fp.loop_pair = static_cast<int>(lps_.size());
        lps_.push_back(std::move(lp));
      }
      pair_lists_[primary].push_back(fp);
      // 4.2.2 (b): a vertex pair on boundaries is also a pair of the component pair across them.
      if (u.type[0] == FeatureType::kVertex)
        for (size_t c = 1; c < candidates.size(); ++c) {
          FeaturePair carried = fp;
          carried.origin = Origin::kImplied;
          carried.rule = Rule::kCarriedAcross;
          carried.reason = cat(who, " lies on the boundary with ", out_.pairs[primary].name,
                               " on both meshes, so it holds here too (thesis 4.2.2)");
          pair_lists_[candidates[c]].push_back(std::move(carried));
        }
    }
    // Vertex pairs and line ends on boundary loops become the loops' feature vertices; a vertex may
    // be paired only once.
    for (size_t p = 0; p < out_.pairs.size(); ++p) {
      std::vector<PointPair> points;
      for (const auto& fp : pair_lists_[p]) {
        if (fp.mixed()) continue;
        if (fp.source.type == FeatureType::kVertex)
          points.push_back({fp.source.path[0], fp.target.path[0], fp.user_index, "vertex"});
        if (fp.source.type == FeatureType::kLine) {
          points.push_back({fp.source.path.front(), fp.target.path.front(), fp.user_index, "first line end"});
          points.push_back({fp.source.path.back(), fp.target.path.back(), fp.user_index, "last line end"});
        }
      }
      std::map<int, const PointPair*> seen[2];
      for (const auto& pt : points) {
        for (int k = 0; k < 2; ++k) {
          const VertexHandle v = k == 0 ? pt.s : pt.t, w = k == 0 ? pt.t : pt.s;
          auto [it, inserted] = seen[k].emplace(v.idx(), &pt);
          if (!inserted) {
            const VertexHandle w0 = k == 0 ? it->second->t : it->second->s;
            if (w0 != w)
              throw UserPairError(pt.user_index,
                                  cat(user_label(pt.user_index), ": ", side_name(static_cast<Side>(k)), " vertex ",
                                      vid(k, v), " is already paired with vertex ", vid(1 - k, w0), " by ",
                                      user_label(it->second->user_index), "; a vertex can be paired only once"));
          }
        }
        place_on_loops(static_cast<int>(p), pt);
      }
    }
  }
  static const char* type_word(FeatureType t) {
    return t == FeatureType::kVertex ? "vertex" : t == FeatureType::kLine ? "line" : "loop";
  }

  std::vector<VertexHandle> build_path(int p, int k, const UserPair& u, const std::string& who) const {
    const std::string what = cat(who, ", ", side_name(static_cast<Side>(k)));
    const Region& region = *regions_[p][k];
    switch (u.type[k]) {
      case FeatureType::kVertex:
        if (!region.contains(u.picks[k][0]))
          throw UserPairError(u.index,
                              cat(what, ": vertex ", vid(k, u.picks[k][0]), " is not on ", out_.pairs[p].name));
        return u.picks[k];
      case FeatureType::kLine:
      case FeatureType::kLoop:
        try {
          return u.type[k] == FeatureType::kLine ? line_through(region, u.picks[k], what)
                                                 : loop_through(region, u.picks[k], what);
        } catch (const UserPairError&) {
          throw;
        } catch (const Error& e) {
          throw UserPairError(u.index, e.what());
        }
    }
    return {};
  }

  // Registers a user vertex pair (or line end) as a feature vertex of the loop pair it lies on.
  void place_on_loops(int p, const PointPair& pt) {
    int on[2] = {-1, -1};  // loop pair whose loop holds the vertex, per side
    for (size_t i = 0; i < lps_.size(); ++i) {
      const auto& lp = lps_[i];
      if (std::find(lp.pairs.begin(), lp.pairs.end(), p) == lp.pairs.end()) continue;
      for (int k = 0; k < 2; ++k) {
        const auto& path = loop_vertices(static_cast<int>(i), k);
        if (std::find(path.begin(), path.end(), k == 0 ? pt.s : pt.t) != path.end() && on[k] < 0)
          on[k] = static_cast<int>(i);
      }
    }
    if (on[0] < 0 && on[1] < 0) return;
    if (on[0] != on[1]) {
      const int k = on[0] >= 0 ? 0 : 1;
      const VertexHandle v = k == 0 ? pt.s : pt.t, w = k == 0 ? pt.t : pt.s;
      // The later of the two user pairs involved is the one refused.
      throw UserPairError(std::max(pt.user_index, lps_[on[k]].user_index),
                          cat(user_label(pt.user_index), ": the ", pt.what, "'s ", side_name(static_cast<Side>(k)),
                              " vertex ", vid(k, v), " lies on a paired feature loop (", lps_[on[k]].reason,
                              ") but its ", side_name(static_cast<Side>(1 - k)), " vertex ", vid(1 - k, w),
                              " does not lie on the corresponding loop; pair a vertex of a loop with a vertex of its "
                              "counterpart"));
    }
    add_vertex(on[0], pt.s, pt.t, Origin::kUser, Rule::kUser, cat(user_label(pt.user_index), " (", pt.what, ")"),
               pt.user_index, false);
  }

  const std::vector<VertexHandle>& loop_vertices(int lp, int k) const {
    const auto& l = lps_[lp];
    if (l.interior) return l.interior_path[k];
    MM_ASSERT(!l.pairs.empty(), "loop pair without a component pair");
    return loop_path(l.pairs.front(), k, l.key[k]);
  }

  // ---- 10. tips (Fig 4.16) and the principal-axes set ----
  int feature_count(int p) const {
    int n = static_cast<int>(pair_lists_[p].size());
    for (const auto& lp : lps_)
      if (!lp.interior && std::find(lp.pairs.begin(), lp.pairs.end(), p) != lp.pairs.end()) ++n;
    return n;
  }

  Eigen::Vector3d centroid(int k, const Region& region) const {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    double area = 0;
    for (auto f : region.faces()) {
      const double a = face_area(mesh(k), f);
      c += a * face_centroid(mesh(k), f);
      area += a;
    }
    return area > 0 ? Eigen::Vector3d(c / area) : c;
  }
  double region_size(int k, const Region& region) const {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (auto f : region.faces())
      for (auto v : mesh(k).fv_range(f)) {
        lo = lo.cwiseMin(to_eigen(mesh(k).point(v)));
        hi = hi.cwiseMax(to_eigen(mesh(k).point(v)));
      }
    return std::max((hi - lo).norm(), 1e-300);
  }

  void tips_and_axes() {
    for (size_t p = 0; p < out_.pairs.size(); ++p) {
      const int count = feature_count(static_cast<int>(p));
      if (count == 1) add_tip(static_cast<int>(p));
      if (count == 0) add_axes(static_cast<int>(p));
    }
  }

  void add_tip(int p) {
    // The one feature's vertices on each side.
    std::vector<VertexHandle> feature[2];
    bool mixed = false;
    for (const auto& fp : pair_lists_[p]) {
      feature[0] = fp.source.path;
      feature[1] = fp.target.path;
      mixed = fp.mixed();
    }
    for (size_t i = 0; i < lps_.size(); ++i)
      if (!lps_[i].interior && std::find(lps_[i].pairs.begin(), lps_[i].pairs.end(), p) != lps_[i].pairs.end())
        for (int k = 0; k < 2; ++k) feature[k] = loop_path(p, k, lps_[i].key[k]);
    if (mixed) return;
    VertexHandle tip[2];
    std::vector<VertexHandle> ties[2];
    for (int k = 0; k < 2; ++k) {
      const auto dist = distances_from(*regions_[p][k], feature[k]);
      double best = 0;
      for (auto f : regions_[p][k]->faces())
        for (auto v : mesh(k).fv_range(f))
          if (std::isfinite(dist[v.idx()])) best = std::max(best, dist[v.idx()]);
      if (best <= 0) return;
      std::set<int> tied;
      for (auto f : regions_[p][k]->faces())
        for (auto v : mesh(k).fv_range(f))
          if (std::isfinite(dist[v.idx()]) && dist[v.idx()] >= best * (1 - kTie)) tied.insert(v.idx());
      for (int v : tied) ties[k].push_back(mesh(k).vertex_handle(v));
    }
    // Ties (symmetric shapes): the source's lowest vertex index; the target's candidate whose
    // position relative to its region matches the source tip's best.
    tip[0] = ties[0].front();
    const Eigen::Vector3d offset_s =
        (to_eigen(mesh(0).point(tip[0])) - centroid(0, *regions_[p][0])) / region_size(0, *regions_[p][0]);
    const Eigen::Vector3d c1 = centroid(1, *regions_[p][1]);
    const double size1 = region_size(1, *regions_[p][1]);
    double best_gap = std::numeric_limits<double>::infinity();
    for (auto v : ties[1]) {
      const double gap = ((to_eigen(mesh(1).point(v)) - c1) / size1 - offset_s).norm();
      if (gap < best_gap - kTie) best_gap = gap, tip[1] = v;
    }
    FeaturePair fp;
    fp.source = {FeatureType::kVertex, {tip[0]}, {}, false};
    fp.target = {FeatureType::kVertex, {tip[1]}, {}, false};
    fp.origin = Origin::kAssumed;
    fp.rule = Rule::kTip;
    fp.reason = "each side has exactly one local feature: the vertices farthest from it by path length (Fig 4.16)";
    pair_lists_[p].push_back(std::move(fp));
  }

  void add_axes(int p) {
    Eigen::Matrix3d axes[2];
    Eigen::Vector3d centre[2];
    for (int k = 0; k < 2; ++k) {
      const Region& region = *regions_[p][k];
      centre[k] = centroid(k, region);
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      double area = 0;
      for (auto f : region.faces()) {
        const double a = face_area(mesh(k), f);
        const Eigen::Vector3d d = face_centroid(mesh(k), f) - centre[k];
        cov += a * d * d.transpose();
        area += a;
      }
      if (area > 0) cov /= area;
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
      for (int i = 0; i < 3; ++i) axes[k].col(i) = solver.eigenvectors().col(2 - i);
    }
    // The target's axes point like the source's (the meshes are posed alike, as the pipeline assumes).
    for (int i = 0; i < 3; ++i)
      if (axes[1].col(i).dot(axes[0].col(i)) < 0) axes[1].col(i) *= -1;
    const std::pair<int, double> extremes[3] = {{0, 1.0}, {0, -1.0}, {1, 1.0}};
    const char* names[3] = {"+first", "-first", "+second"};
    std::set<int> used[2];
    for (int e = 0; e < 3; ++e) {
      VertexHandle pick[2];
      for (int k = 0; k < 2; ++k) {
        const Eigen::Vector3d dir = extremes[e].second * axes[k].col(extremes[e].first);
        double best = -std::numeric_limits<double>::infinity();
        for (auto f : regions_[p][k]->faces())
          for (auto v : mesh(k).fv_range(f)) {
            const double d = (to_eigen(mesh(k).point(v)) - centre[k]).dot(dir);
            if (d > best + kTie && !used[k].count(v.idx())) best = d, pick[k] = v;
          }
      }
      if (!pick[0].is_valid() || !pick[1].is_valid()) continue;
      used[0].insert(pick[0].idx());
      used[1].insert(pick[1].idx());
      FeaturePair fp;
      fp.source = {FeatureType::kVertex, {pick[0]}, {}, false};
      fp.target = {FeatureType::kVertex, {pick[1]}, {}, false};
      fp.origin = Origin::kAssumed;
      fp.rule = Rule::kPrincipalAxes;
      fp.reason = cat("the pair has no local feature: extreme vertices along the ", names[e],
                      " principal axis of each side (axes matched by spread, oriented alike)");
      pair_lists_[p].push_back(std::move(fp));
    }
  }

  // ---- 11. loop alignment (4.2.3, Fig 4.15) ----
  // Adds a vertex pair to a loop pair; with `propagate`, loop pairs sharing one of its loops get the
  // same vertex on the shared loop (kSharedLoop). Returns false if either vertex is already on it.
  bool add_vertex(int lp, VertexHandle s, VertexHandle t, Origin origin, Rule rule, const std::string& reason,
                  int user_index, bool propagate = true) {
    auto& l = lps_[lp];
    for (const auto& vp : l.vertices)
      if (vp.source == s || vp.target == t) return false;
    for (int p : l.pairs)
      if (conflicts(p, s, t)) return false;
    l.vertices.push_back({s, t, origin, rule, reason, user_index});
    if (propagate) propagate_vertex(lp, s, t);
    return true;
  }

  // Is s or t already paired, in pair p, with another vertex (a vertex is paired only once)?
  bool conflicts(int p, VertexHandle s, VertexHandle t) const {
    auto clash = [&](VertexHandle a, VertexHandle b) { return (a == s) != (b == t); };
    for (const auto& lq : lps_) {
      if (std::find(lq.pairs.begin(), lq.pairs.end(), p) == lq.pairs.end()) continue;
      for (const auto& vp : lq.vertices)
        if (clash(vp.source, vp.target)) return true;
    }
    for (const auto& fp : pair_lists_[p]) {
      if (fp.mixed() || fp.source.type == FeatureType::kLoop) continue;
      if (clash(fp.source.path.front(), fp.target.path.front()) || clash(fp.source.path.back(), fp.target.path.back()))
        return true;
    }
    return false;
  }

  void propagate_vertex(int lp, VertexHandle s, VertexHandle t) {
    if (lps_[lp].interior) return;
    for (size_t q = 0; q < lps_.size(); ++q) {
      if (static_cast<int>(q) == lp || lps_[q].interior || lps_[q].pairs.empty()) continue;
      for (int k = 0; k < 2; ++k) {
        if (lps_[q].key[k] != lps_[lp].key[k] || lps_[q].key[1 - k] == lps_[lp].key[1 - k]) continue;
        // Shares the side-k loop: carry the side-k vertex, and map the other side's vertex onto
        // q's other loop across what lies between the two loops.
        const int y = 1 - k;
        const VertexHandle shared = k == 0 ? s : t, other = k == 0 ? t : s;
        const auto mapped = map_across(y, other, loop_vertices(static_cast<int>(q), y));
        if (!mapped.is_valid()) continue;
        const std::string reason =
            cat("keeps the boundary shared with ", out_.pairs[lps_[lp].pairs.front()].name,
                " aligned alike: the vertex nearest, across the component without counterpart, to its partner there");
        if (k == 0)
          add_vertex(static_cast<int>(q), shared, mapped, Origin::kAssumed, Rule::kSharedLoop, reason, -1);
        else
          add_vertex(static_cast<int>(q), mapped, shared, Origin::kAssumed, Rule::kSharedLoop, reason, -1);
      }
    }
  }

  // The vertex of `loop` (side k) nearest to v by path length, through the faces of components
  // without counterpart that were not merged back when possible, else through the whole mesh.
  VertexHandle map_across(int k, VertexHandle v, const std::vector<VertexHandle>& loop) const {
    std::vector<FaceHandle> null_faces;
    std::vector<ComponentId> comps;
    for (const auto& nf : out_.nulls)
      if (side_index(nf.side) == k && nf.merged_into < 0)
        comps.insert(comps.end(), nf.components.begin(), nf.components.end());
    const auto cost = edge_length_cost(mesh(k));
    if (!comps.empty()) {
      Region between(mesh(k), faces_of(k, comps));
      const auto path = feature_path(between, {v}, loop, cost);
      if (!path.empty()) return path.back();
    }
    std::vector<FaceHandle> all;
    for (auto f : mesh(k).faces()) all.push_back(f);
    Region whole(mesh(k), all);
    const auto path = feature_path(whole, {v}, loop, cost);
    return path.empty() ? VertexHandle() : path.back();
  }

  // What Fig 4.15's construction can aim at in pair p: every other feature with its feature vertices.
  struct Anchor {
    std::vector<VertexHandle> source;       // feature vertices, or all vertices of a bare loop
    std::vector<VertexHandle> target_bare;  // for a bare loop: all its target vertices
    std::map<int, VertexHandle> partner;    // feature vertex -> its target vertex
    int loop_pair = -1;                     // for a bare loop pair: where the second pair goes
  };

  std::vector<Anchor> anchors(int p, int except) const {
    std::vector<Anchor> out;
    for (const auto& fp : pair_lists_[p]) {
      if (fp.mixed() || fp.loop_pair >= 0) continue;
      Anchor a;
      if (fp.source.type == FeatureType::kVertex) {
        a.source = fp.source.path;
        a.partner[fp.source.path[0].idx()] = fp.target.path[0];
      } else if (fp.source.type == FeatureType::kLine) {
        a.source = {fp.source.path.front(), fp.source.path.back()};
        a.partner[fp.source.path.front().idx()] = fp.target.path.front();
        a.partner[fp.source.path.back().idx()] = fp.target.path.back();
      }
      if (!a.source.empty()) out.push_back(std::move(a));
    }
    for (size_t i = 0; i < lps_.size(); ++i) {
      const auto& lp = lps_[i];
      if (static_cast<int>(i) == except || std::find(lp.pairs.begin(), lp.pairs.end(), p) == lp.pairs.end()) continue;
      Anchor a;
      if (!lp.vertices.empty()) {
        for (const auto& vp : lp.vertices) {
          a.source.push_back(vp.source);
          a.partner[vp.source.idx()] = vp.target;
        }
      } else {
        a.source = loop_vertices(static_cast<int>(i), 0);
        a.target_bare = loop_vertices(static_cast<int>(i), 1);
        a.loop_pair = static_cast<int>(i);
      }
      out.push_back(std::move(a));
    }
    return out;
  }

  void nearest_feature(int p, int lp) {
    const auto list = anchors(p, lp);
    std::vector<VertexHandle> targets;
    for (const auto& a : list) targets.insert(targets.end(), a.source.begin(), a.source.end());
    const std::string reason_base =
        "the loop pair had no vertex pair: the ends of the shortest paths to the nearest feature";
    if (!targets.empty()) {
      const auto& from_s = loop_vertices(lp, 0);
      const auto path_s = feature_path(*regions_[p][0], from_s, targets, edge_length_cost(mesh(0)));
      if (!path_s.empty()) {
        const VertexHandle vs = path_s.front(), vs2 = path_s.back();
        const Anchor* owner = nullptr;
        for (const auto& a : list)
          if (std::find(a.source.begin(), a.source.end(), vs2) != a.source.end() &&
              (!owner || a.partner.count(vs2.idx())))
            owner = &a;
        MM_ASSERT(owner, "nearest feature not found");
        const auto& from_t = loop_vertices(lp, 1);
        auto it = owner->partner.find(vs2.idx());
        if (it != owner->partner.end()) {
          const auto path_t = feature_path(*regions_[p][1], from_t, {it->second}, edge_length_cost(mesh(1)));
          if (!path_t.empty()) {
            add_vertex(lp, vs, path_t.front(), Origin::kAssumed, Rule::kLoopNearestFeature,
                       cat(reason_base, " (Fig 4.15)"), -1);
            return;
          }
        } else if (owner->loop_pair >= 0) {
          const auto path_t = feature_path(*regions_[p][1], from_t, owner->target_bare, edge_length_cost(mesh(1)));
          if (!path_t.empty()) {
            add_vertex(lp, vs, path_t.front(), Origin::kAssumed, Rule::kLoopNearestFeature,
                       cat(reason_base, ", another loop without vertex pairs (Fig 4.15)"), -1);
            if (vs2 != vs && path_t.back() != path_t.front())
              add_vertex(owner->loop_pair, vs2, path_t.back(), Origin::kAssumed, Rule::kLoopNearestFeature,
                         cat("the other end of the shortest paths from a loop without vertex pairs (Fig 4.15)"), -1);
            return;
          }
        }
      }
    }
    // Nothing to aim at: the loop vertices extreme along the pair's first principal axis.
    Eigen::Vector3d dir[2];
    for (int k = 0; k < 2; ++k) {
      const Region& region = *regions_[p][k];
      const Eigen::Vector3d c = centroid(k, region);
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (auto f : region.faces()) {
        const Eigen::Vector3d d = face_centroid(mesh(k), f) - c;
        cov += face_area(mesh(k), f) * d * d.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
      dir[k] = solver.eigenvectors().col(2);
    }
    if (dir[1].dot(dir[0]) < 0) dir[1] *= -1;
    VertexHandle pick[2];
    for (int k = 0; k < 2; ++k) {
      double best = -std::numeric_limits<double>::infinity();
      for (auto v : loop_vertices(lp, k)) {
        const double d = to_eigen(mesh(k).point(v)).dot(dir[k]);
        if (d > best + kTie) best = d, pick[k] = v;
      }
    }
    add_vertex(lp, pick[0], pick[1], Origin::kAssumed, Rule::kPrincipalAxes,
               "the loop pair had no vertex pair and its component pair no other feature: the loop vertices extreme "
               "along the first principal axis",
               -1);
  }

  void add_opposite(int lp) {
    const auto& l = lps_[lp];
    MM_ASSERT(l.vertices.size() == 1, "opposite needs exactly one vertex pair");
    VertexHandle o[2];
    for (int k = 0; k < 2; ++k) {
      const auto& path = loop_vertices(lp, k);
      const VertexHandle v = k == 0 ? l.vertices[0].source : l.vertices[0].target;
      const int at = static_cast<int>(std::find(path.begin(), path.end(), v) - path.begin());
      MM_ASSERT(at < static_cast<int>(path.size()), "loop vertex pair not on its loop");
      o[k] = path[opposite_on_loop(mesh(k), path, at)];
    }
    add_vertex(lp, o[0], o[1], Origin::kAssumed, Rule::kLoopOpposite,
               "the loop pair had one vertex pair: the vertices opposite it, half the loop's length away (4.2.3)", -1);
  }

  void align_loops() {
    // User vertices on loops are in place (without propagation so far); carry them to loop pairs
    // that share a loop first, then align pair by pair, most adjacent components first (4.2.3).
    const size_t n = lps_.size();
    for (size_t i = 0; i < n; ++i) {
      const auto given = lps_[i].vertices;
      for (const auto& vp : given) propagate_vertex(static_cast<int>(i), vp.source, vp.target);
    }
    std::vector<int> order(out_.pairs.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return out_.pairs[a].adjacent_components > out_.pairs[b].adjacent_components;
    });
    for (int p : order) {
      std::vector<int> loops;
      for (size_t i = 0; i < lps_.size(); ++i)
        if (!lps_[i].aligned && std::find(lps_[i].pairs.begin(), lps_[i].pairs.end(), p) != lps_[i].pairs.end())
          loops.push_back(static_cast<int>(i));
      // The order within a pair (the thesis leaves it open): the longest loop first when nothing is
      // placed yet (the neck before the legs: it has the most to lose from a twist), then always the
      // loop nearest (source path length) to the feature vertices placed so far, so that each loop
      // is aligned from a close, already aligned neighbour rather than from a distant bare loop.
      std::vector<double> length(lps_.size(), 0);
      for (int i : loops)
        length[i] = path_length(mesh(0), loop_vertices(i, 0), true) + path_length(mesh(1), loop_vertices(i, 1), true);
      std::stable_sort(loops.begin(), loops.end(), [&](int a, int b) { return length[a] > length[b] * (1 + kTie); });
      while (!loops.empty()) {
        std::vector<VertexHandle> placed;
        for (const auto& lq : lps_)
          if (std::find(lq.pairs.begin(), lq.pairs.end(), p) != lq.pairs.end())
            for (const auto& vp : lq.vertices) placed.push_back(vp.source);
        for (const auto& fp : pair_lists_[p])
          if (!fp.mixed() && fp.source.type != FeatureType::kLoop) {
            placed.push_back(fp.source.path.front());
            placed.push_back(fp.source.path.back());
          }
        size_t next = 0;
        if (!placed.empty()) {
          const auto dist = distances_from(*regions_[p][0], placed);
          double best = std::numeric_limits<double>::infinity();
          for (size_t j = 0; j < loops.size(); ++j) {
            double d = std::numeric_limits<double>::infinity();
            for (auto v : loop_vertices(loops[j], 0)) d = std::min(d, dist[v.idx()]);
            if (d < best * (1 - kTie)) best = d, next = j;
          }
        }
        const int i = loops[next];
        loops.erase(loops.begin() + static_cast<long>(next));
        if (lps_[i].vertices.empty()) nearest_feature(p, i);
        if (lps_[i].vertices.size() == 1) add_opposite(i);
        lps_[i].aligned = true;
      }
    }
  }

  // ---- 12. output ----
  LocalStage assemble() {
    for (size_t i = 0; i < lps_.size(); ++i) {
      const auto& w = lps_[i];
      LoopPair lp;
      if (!w.pairs.empty()) {
        lp.source = loop_vertices(static_cast<int>(i), 0);
        lp.target = loop_vertices(static_cast<int>(i), 1);
      }
      lp.pairs = w.pairs;
      lp.origin = w.origin;
      lp.rule = w.rule;
      lp.reason = w.reason;
      lp.user_index = w.user_index;
      lp.vertices = w.vertices;
      out_.loop_pairs.push_back(std::move(lp));
    }
    for (size_t p = 0; p < out_.pairs.size(); ++p) {
      auto& list = out_.pairs[p].pairs;
      list = pair_lists_[p];
      // Boundary loop pairs, and every vertex pair on a loop not already listed here.
      for (size_t i = 0; i < lps_.size(); ++i) {
        const auto& w = lps_[i];
        if (std::find(w.pairs.begin(), w.pairs.end(), static_cast<int>(p)) == w.pairs.end()) continue;
        if (!w.interior) {
          FeaturePair fp;
          fp.source = {FeatureType::kLoop, loop_path(static_cast<int>(p), 0, w.key[0]), {}, true};
          fp.target = {FeatureType::kLoop, loop_path(static_cast<int>(p), 1, w.key[1]), {}, true};
          fp.origin = w.origin;
          fp.rule = w.rule;
          fp.reason = w.reason;
          fp.user_index = w.user_index;
          fp.loop_pair = static_cast<int>(i);
          if (w.origin == Origin::kUser && !user_primary(w.user_index, static_cast<int>(p))) {
            fp.origin = Origin::kImplied;
            fp.rule = Rule::kCarriedAcross;
            fp.reason = cat(user_label(w.user_index), " pairs boundaries shared with ",
                            out_.pairs[w.pairs.front()].name, ", so it holds here too (thesis 4.2.2)");
          }
          list.push_back(std::move(fp));
        }
        for (const auto& vp : w.vertices) {
          if (listed(list, vp.source, vp.target)) continue;
          FeaturePair fp;
          fp.source = {FeatureType::kVertex, {vp.source}, {}, false};
          fp.target = {FeatureType::kVertex, {vp.target}, {}, false};
          fp.origin = vp.origin;
          fp.rule = vp.rule;
          fp.reason = vp.reason;
          fp.user_index = vp.user_index;
          fp.loop_pair = static_cast<int>(i);
          if (vp.origin == Origin::kUser) {
            fp.origin = Origin::kImplied;
            fp.rule = Rule::kCarriedAcross;
            fp.reason = cat(vp.reason, " lies on a boundary shared with another component pair; carried across");
          }
          list.push_back(std::move(fp));
        }
      }
      std::stable_sort(list.begin(), list.end(), [](const FeaturePair& a, const FeaturePair& b) {
        return static_cast<int>(a.origin) < static_cast<int>(b.origin);
      });
      // Invariant: no vertex is paired twice (patch partitioning requires it, core/patches/layout.h).
      std::map<int, int> used[2];
      for (const auto& fp : list) {
        if (fp.source.type == FeatureType::kLoop || fp.mixed()) continue;
        const std::pair<VertexHandle, VertexHandle> ends[2] = {{fp.source.path.front(), fp.target.path.front()},
                                                               {fp.source.path.back(), fp.target.path.back()}};
        for (const auto& [s, t] : ends) {
          auto [it, inserted] = used[0].emplace(s.idx(), t.idx());
          MM_ASSERT(inserted || it->second == t.idx(), "source vertex ", vid(0, s), " paired twice in ",
                    out_.pairs[p].name);
          auto [jt, inserted2] = used[1].emplace(t.idx(), s.idx());
          MM_ASSERT(inserted2 || jt->second == s.idx(), "target vertex ", vid(1, t), " paired twice in ",
                    out_.pairs[p].name);
        }
      }
    }
    // Null nodes: the counterparts of their boundaries.
    for (size_t g = 0; g < out_.nulls.size(); ++g) {
      auto& nf = out_.nulls[g];
      const int k = side_index(nf.side);
      for (size_t b = 0; b < nf.boundaries.size(); ++b) {
        auto& boundary = nf.boundaries[b];
        const Key& key = null_loops_[g].loops[b].loop.key;
        for (size_t i = 0; i < lps_.size(); ++i) {
          if (lps_[i].interior || lps_[i].key[k] != key || lps_[i].pairs.empty()) continue;
          boundary.counterpart = Feature{FeatureType::kLoop, loop_vertices(static_cast<int>(i), 1 - k), {}, true};
        }
        for (const auto& fp : boundary.pair < 0 ? std::vector<FeaturePair>{} : out_.pairs[boundary.pair].pairs) {
          if (!fp.mixed()) continue;
          const Feature& mine = k == 0 ? fp.source : fp.target;
          std::vector<int> a, bkey;
          if (mine.type != FeatureType::kLoop) continue;
          for (size_t j = 0; j < mine.path.size(); ++j)
            a.push_back(
                mesh(k).edge_handle(mesh(k).find_halfedge(mine.path[j], mine.path[(j + 1) % mine.path.size()])).idx());
          std::sort(a.begin(), a.end());
          if (a == key) boundary.counterpart = k == 0 ? fp.target : fp.source;
        }
        if (!boundary.counterpart && nf.merged_into >= 0)
          boundary.reason = cat("unpaired; merged back into ", out_.pairs[nf.merged_into].name);
      }
    }
    return std::move(out_);
  }

  bool user_primary(int user_index, int p) const {
    for (const auto& u : users_)
      if (u.index == user_index && u.boundary[0] && u.boundary[1]) {
        const int lp = find_loop_pair(*u.boundary[0], *u.boundary[1]);
        return lp >= 0 && !lps_[lp].pairs.empty() && lps_[lp].pairs.front() == p;
      }
    return true;
  }

  static bool listed(const std::vector<FeaturePair>& list, VertexHandle s, VertexHandle t) {
    for (const auto& fp : list) {
      if (fp.mixed() || fp.source.type == FeatureType::kLoop) continue;
      if (fp.source.path.front() == s && fp.target.path.front() == t) return true;
      if (fp.source.path.back() == s && fp.target.path.back() == t) return true;
    }
    return false;
  }

  const Document& doc_;
  const GlobalStage& global_;
  const std::vector<FeaturePairSpec>& specs_;
  const std::vector<char>& active_;
  const Decomposition* dec_[2];
  const TriMesh* mesh_[2];
  LocalStage out_;
  std::vector<int> node_pair_, node_null_;
  std::map<ComponentId, int> comp_node_[2];
  std::vector<UserPair> users_;
  std::vector<std::array<SideLoops, 2>> pre_, final_;
  std::vector<SideLoops> null_loops_;
  std::vector<std::array<std::unique_ptr<Region>, 2>> regions_;
  std::vector<WorkLoopPair> lps_;
  std::vector<std::vector<FeaturePair>> pair_lists_;
};

}  // namespace

namespace {

// Runs the builder, leaving out user pairs that turn out invalid one at a time (each reported with
// its reason). `refused` receives the errors in the order found.
LocalStage compute_lenient(const Document& doc, const GlobalStage& global, const std::vector<FeaturePairSpec>& features,
                           std::vector<UserPairError>* refused) {
  std::vector<char> active(features.size(), 1);
  std::vector<InactiveUserPair> dropped;
  for (;;) {
    try {
      LocalStage stage = Builder(doc, global, features, active).run();
      stage.inactive.insert(stage.inactive.begin(), dropped.begin(), dropped.end());
      return stage;
    } catch (const UserPairError& e) {
      MM_ASSERT(e.user_index >= 0 && e.user_index < static_cast<int>(features.size()) && active[e.user_index],
                "an error names a user pair that is not in use");
      active[e.user_index] = 0;
      dropped.push_back({e.user_index, e.what()});
      if (refused) refused->push_back(e);
    }
  }
}

}  // namespace

LocalStage compute_local(const Document& doc, const GlobalStage& global, const std::vector<FeaturePairSpec>& features) {
  return compute_lenient(doc, global, features, nullptr);
}

LocalStage compute_local(const Document& doc, const GlobalStage& global) {
  return compute_local(doc, global, doc.project().features);
}

void check_feature_pair(const Document& doc, const FeaturePairSpec& pair) {
  auto features = doc.project().features;
  features.push_back(pair);
  const auto global = compute_global(doc);
  std::vector<UserPairError> refused;
  compute_lenient(doc, global, features, &refused);
  for (const auto& e : refused)
    if (e.user_index + 1 == static_cast<int>(features.size())) throw Error(e.what());
}

}  // namespace mm::local
