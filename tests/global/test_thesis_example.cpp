// The worked example of thesis 4.1 (Figures 4.1, 4.3, 4.5, 4.6, 4.9, Tables 4.1, 4.2) and the
// calf-cow merge of Figure 4.8, asserted exactly.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/base/error.h"
#include "core/global/report.h"
#include "tests/global/helpers.h"

using namespace mm::global;  // NOLINT: the module under test

namespace mm {
namespace {

using test::by_name;
using test::ids_of;
using test::names_of;
using ::testing::ElementsAre;
using ::testing::IsEmpty;
using Names = std::set<std::string>;

// Figure 4.1.
ConstraintTree figure_4_1() {
  return ConstraintTree(
      test::make_graph({"a", "b", "c", "d", "e", "f"},
                       {{"1", "a", "b"}, {"2", "b", "c"}, {"3", "b", "d"}, {"4", "d", "e"}, {"5", "d", "f"}}),
      test::make_graph({"p", "q", "r", "s", "t", "u"},
                       {{"6", "p", "q"}, {"7", "p", "r"}, {"8", "s", "t"}, {"9", "s", "p"}, {"10", "t", "u"}}));
}

struct LeafText {
  Names source, target;
  std::vector<ConnectionId> source_connections, target_connections;
  bool operator==(const LeafText&) const = default;
};

std::vector<LeafText> leaf_texts(const ConstraintTree& tree) {
  std::vector<LeafText> out;
  for (LeafId leaf : tree.leaves()) {
    const LeafContents c = tree.leaf_contents(leaf);
    out.push_back({names_of(tree, Side::kSource, c.components[0]), names_of(tree, Side::kTarget, c.components[1]),
                   c.connections[0], c.connections[1]});
  }
  return out;
}

std::ostream& operator<<(std::ostream& os, const LeafText& l) {
  os << "{";
  for (const auto& n : l.source) os << n << " ";
  os << "| ";
  for (const auto& n : l.target) os << n << " ";
  os << "| ";
  for (const auto& n : l.source_connections) os << n << " ";
  os << "| ";
  for (const auto& n : l.target_connections) os << n << " ";
  return os << "}";
}

// Both constraints of Figure 4.3.
ConstraintTree figure_4_3() {
  ConstraintTree tree = figure_4_1();
  tree.constrain(by_name(tree, {"b", "d"}, {"p", "s"}));
  tree.constrain(by_name(tree, {"a", "b"}, {"s", "t", "u"}));
  return tree;
}

TEST(ThesisExample, InitialCorrespondenceSetIsOneLeaf) {
  const ConstraintTree tree = figure_4_1();
  tree.check_invariants();
  EXPECT_THAT(leaf_texts(tree), ElementsAre(LeafText{{"a", "b", "c", "d", "e", "f"},
                                                     {"p", "q", "r", "s", "t", "u"},
                                                     {"1", "2", "3", "4", "5"},
                                                     {"6", "7", "8", "9", "10"}}));
  EXPECT_TRUE(tree.permissible(test::id_of(tree, Side::kSource, "a"), test::id_of(tree, Side::kTarget, "u")));
}

TEST(ThesisExample, Figure4_3LeavesAfterEachConstraint) {
  ConstraintTree tree = figure_4_1();
  const Constraint first = by_name(tree, {"b", "d"}, {"p", "s"});
  const Constraint second = by_name(tree, {"a", "b"}, {"s", "t", "u"});
  // The deduced connection correspondences of 4.1.3.2.
  const auto e1 = tree.deduced_connections(first);
  EXPECT_THAT(e1.first, ElementsAre("1", "2", "3", "4", "5"));
  EXPECT_THAT(e1.second, ElementsAre("6", "7", "8", "9"));
  const auto e2 = tree.deduced_connections(second);
  EXPECT_THAT(e2.first, ElementsAre("1", "2", "3"));
  EXPECT_THAT(e2.second, ElementsAre("8", "9", "10"));

  EXPECT_EQ(tree.constrain(first), 1);
  tree.check_invariants();
  EXPECT_THAT(leaf_texts(tree),
              ElementsAre(LeafText{{"b", "d"}, {"p", "s"}, {"1", "2", "3", "4", "5"}, {"6", "7", "8", "9"}},
                          LeafText{{"a", "c", "e", "f"}, {"q", "r", "t", "u"}, {}, {"10"}}));

  EXPECT_EQ(tree.constrain(second), 2);
  tree.check_invariants();
  // Depth first, inside before outside: I = (in 1, in 2), III = (in 1, out 2), II = (out 1, in 2),
  // IV = (out 1, out 2), labelled as in Figures 4.9 and 4.11.
  EXPECT_THAT(
      leaf_texts(tree),
      ElementsAre(LeafText{{"b"}, {"s"}, {"1", "2", "3"}, {"8", "9"}}, LeafText{{"d"}, {"p"}, {"4", "5"}, {"6", "7"}},
                  LeafText{{"a"}, {"t", "u"}, {}, {"10"}}, LeafText{{"c", "e", "f"}, {"q", "r"}, {}, {}}));
  EXPECT_EQ(tree.depth(), 2);
  EXPECT_THAT(tree.active_constraints(), ElementsAre(1, 2));

  const ComponentId a = test::id_of(tree, Side::kSource, "a"), b = test::id_of(tree, Side::kSource, "b");
  const ComponentId s = test::id_of(tree, Side::kTarget, "s"), t = test::id_of(tree, Side::kTarget, "t");
  EXPECT_TRUE(tree.permissible(b, s));
  EXPECT_TRUE(tree.permissible(a, t));
  EXPECT_FALSE(tree.permissible(a, s));
  EXPECT_FALSE(tree.permissible(b, t));
  EXPECT_TRUE(tree.permissible_connections("1", "8"));
  EXPECT_FALSE(tree.permissible_connections("1", "10"));
  EXPECT_EQ(tree.leaf_of(Side::kSource, b), tree.leaf_of_connection(Side::kTarget, "9"));
}

TEST(ThesisExample, Figure4_5ConstraintTree) {
  const ConstraintTree tree = figure_4_3();
  EXPECT_EQ(test::canonical(tree), "(({b|s|1,2,3|8,9},{d|p|4,5|6,7}),({a|t,u||10},{c,e,f|q,r||}))");
}

TEST(ThesisExample, Figure4_6UndoingTheFirstConstraint) {
  ConstraintTree tree = figure_4_3();
  tree.undo(1);
  tree.check_invariants();
  ConstraintTree only_second = figure_4_1();
  only_second.constrain(by_name(only_second, {"a", "b"}, {"s", "t", "u"}));
  EXPECT_EQ(test::canonical(tree), test::canonical(only_second));
  EXPECT_EQ(test::canonical(tree), "({a,b|s,t,u|1,2,3|10,8,9},{c,d,e,f|p,q,r|4,5|6,7})");
  EXPECT_THAT(tree.active_constraints(), ElementsAre(2));
  EXPECT_EQ(tree.record(1).state, ConstraintState::kUndone);

  // Redo puts it back at its place: the tree of Figure 4.5 again.
  tree.redo(1);
  tree.check_invariants();
  EXPECT_EQ(test::canonical(tree), test::canonical(figure_4_3()));
  EXPECT_THAT(tree.active_constraints(), ElementsAre(1, 2));

  // Undoing the second leaves the first alone (Figure 4.3(a)).
  tree.undo(2);
  EXPECT_EQ(test::canonical(tree), "({b,d|p,s|1,2,3,4,5|6,7,8,9},{a,c,e,f|q,r,t,u||10})");
  EXPECT_THROW(tree.undo(2), Error);
  EXPECT_THROW(tree.redo(1), Error);
  EXPECT_THROW(tree.undo(3), Error);
}

TEST(ThesisExample, Table4_1NeighbouringLeavesAndComponents) {
  const ConstraintTree tree = figure_4_3();
  const auto leaves = tree.leaves();
  const LeafId I = leaves[0], III = leaves[1], II = leaves[2], IV = leaves[3];
  auto sorted = [](std::vector<LeafId> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  auto nb = [&](Side side, const std::string& name) {
    return neighbourhood(tree, side, test::id_of(tree, side, name));
  };
  EXPECT_EQ(nb(Side::kSource, "b").neighbouring_leaves, sorted({II, III, IV}));
  EXPECT_THAT(nb(Side::kSource, "b").neighbouring_components, IsEmpty());
  EXPECT_EQ(nb(Side::kTarget, "s").neighbouring_leaves, sorted({II, III}));
  EXPECT_THAT(nb(Side::kTarget, "s").neighbouring_components, IsEmpty());
  EXPECT_EQ(nb(Side::kSource, "a").neighbouring_leaves, std::vector<LeafId>{I});
  EXPECT_THAT(nb(Side::kSource, "a").neighbouring_components, IsEmpty());
  EXPECT_EQ(nb(Side::kTarget, "t").neighbouring_leaves, std::vector<LeafId>{I});
  EXPECT_EQ(names_of(tree, Side::kTarget, nb(Side::kTarget, "t").neighbouring_components), Names{"u"});
  EXPECT_THAT(nb(Side::kTarget, "u").neighbouring_leaves, IsEmpty());
  EXPECT_EQ(names_of(tree, Side::kTarget, nb(Side::kTarget, "u").neighbouring_components), Names{"t"});
}

TEST(ThesisExample, Figure4_9Candidates) {
  const ConstraintTree tree = figure_4_3();
  auto cand = [&](Side side, std::vector<std::string> names) {
    return names_of(tree, opposite(side), candidates(tree, side, ids_of(tree, side, names)));
  };
  EXPECT_EQ(cand(Side::kSource, {"e"}), (Names{"q", "r"}));
  EXPECT_EQ(cand(Side::kSource, {"c"}), Names{});
  // The rest of the figure, by the same definitions.
  EXPECT_EQ(cand(Side::kSource, {"f"}), (Names{"q", "r"}));
  EXPECT_EQ(cand(Side::kTarget, {"q"}), (Names{"e", "f"}));
  EXPECT_EQ(cand(Side::kSource, {"a"}), (Names{"t", "u"}));
  EXPECT_EQ(cand(Side::kTarget, {"u"}), (Names{"a"}));
  EXPECT_EQ(cand(Side::kSource, {"d"}), (Names{"p"}));
  EXPECT_EQ(cand(Side::kSource, {"b"}), Names{});  // {b} and {s} differ in neighbouring leaves (4.1.6)
  EXPECT_EQ(cand(Side::kSource, {"c", "e"}), (Names{"q", "r"}));

  // Groups of leaf IV and II.
  const auto leaves = tree.leaves();
  const auto iv = connected_groups(tree, leaves[3]);
  ASSERT_EQ(iv.size(), 5u);                                              // {c}, {e}, {f} | {q}, {r}
  EXPECT_EQ(iv[1].neighbouring_leaves, std::vector<LeafId>{leaves[1]});  // {e}: {III}
  EXPECT_EQ(iv[0].neighbouring_leaves, std::vector<LeafId>{leaves[0]});  // {c}: {I}
  EXPECT_TRUE(similar_in_connectivity(iv[1], iv[3]));
  EXPECT_FALSE(similar_in_connectivity(iv[0], iv[3]));
  const auto ii = connected_groups(tree, leaves[2], Side::kTarget);
  ASSERT_EQ(ii.size(), 1u);
  EXPECT_EQ(names_of(tree, Side::kTarget, ii[0].components), (Names{"t", "u"}));

  // The validity check.
  EXPECT_TRUE(check_constraint(tree, by_name(tree, {"e"}, {"q"})).similar);
  const ConstraintCheck bad = check_constraint(tree, by_name(tree, {"c"}, {"q"}));
  EXPECT_FALSE(bad.similar);
  EXPECT_EQ(names_of(tree, Side::kSource, bad.source_not_candidates), Names{"c"});
  EXPECT_EQ(names_of(tree, Side::kTarget, bad.target_not_candidates), Names{"q"});
  EXPECT_THAT(bad.warning, ::testing::HasSubstr("not similar in connectivity"));
  EXPECT_THAT(bad.warning, ::testing::HasSubstr("'q'"));
  // Both constraints of Figure 4.3 pass the check when they are given.
  ConstraintTree fresh = figure_4_1();
  EXPECT_TRUE(check_constraint(fresh, by_name(fresh, {"b", "d"}, {"p", "s"})).similar);
  fresh.constrain(by_name(fresh, {"b", "d"}, {"p", "s"}));
  EXPECT_TRUE(check_constraint(fresh, by_name(fresh, {"a", "b"}, {"s", "t", "u"})).similar);
}

TEST(ThesisExample, Table4_2CompleteCorrespondence) {
  const ConstraintTree tree = figure_4_3();
  const std::string before = test::canonical(tree);
  const CommonGraph g = complete_correspondence(tree);
  EXPECT_EQ(test::canonical(tree), before) << "the user's tree must not change";
  test::expect_valid_correspondence(tree, g, "Figure 4.3");
  using Pair = std::pair<Names, Names>;
  EXPECT_EQ(
      test::pair_names(tree, g),
      (std::set<Pair>{
          {{"b"}, {"s"}}, {{"a"}, {"t"}}, {{"d"}, {"p"}}, {{"c"}, {}}, {{}, {"u"}}, {{"e"}, {"q"}}, {{"f"}, {"r"}}}));
  // Which heuristic produced each pair, as in Table 4.2.
  std::map<std::string, PairRule> rules;
  for (const ComponentPair& n : g.nodes)
    rules[n.source.empty() ? "-" + test::name_of(tree, Side::kTarget, n.target[0])
                           : test::name_of(tree, Side::kSource, n.source[0])] = n.rule;
  EXPECT_EQ(rules["-u"], PairRule::kHeuristic1);
  EXPECT_EQ(rules["c"], PairRule::kHeuristic1);
  EXPECT_EQ(rules["d"], PairRule::kHeuristic3);
  EXPECT_EQ(rules["e"], PairRule::kHeuristic3);
  EXPECT_EQ(rules["f"], PairRule::kHeuristic3);
  EXPECT_EQ(rules["a"], PairRule::kHeuristic4);
  EXPECT_EQ(rules["b"], PairRule::kHeuristic5);

  // Figure 4.2: the connection pairs and G_st.
  const nlohmann::json j = correspondence_json(tree, g);
  EXPECT_EQ(j["connections"], nlohmann::json::parse(R"([
    {"source": "1", "target": "8"}, {"source": "2", "target": null}, {"source": "3", "target": "9"},
    {"source": "4", "target": "6"}, {"source": "5", "target": "7"}, {"source": null, "target": "10"}])"));
  EXPECT_EQ(j["components"], nlohmann::json::parse(R"([
    {"source": ["a"], "target": ["t"]}, {"source": ["b"], "target": ["s"]}, {"source": ["c"], "target": []},
    {"source": ["d"], "target": ["p"]}, {"source": ["e"], "target": ["q"]}, {"source": ["f"], "target": ["r"]},
    {"source": [], "target": ["u"]}])"));
  ASSERT_EQ(g.edges.size(), 6u);
  EXPECT_EQ(g.edges[0].nodes, (std::array<int, 2>{0, 1}));  // 1: (a,t)-(b,s)
  EXPECT_EQ(g.edges[1].nodes, (std::array<int, 2>{1, 2}));  // 2: (b,s)-(c,null)
  EXPECT_EQ(g.edges[5].nodes, (std::array<int, 2>{0, 6}));  // 10: (a,t)-(null,u)
}

TEST(ThesisExample, GeometryBreaksTiesBeforeNames) {
  ConstraintTree tree = figure_4_3();
  // Place e near r and f near q: Heuristic 3's tie in leaf IV now goes the other way.
  tree.set_position(Side::kSource, test::id_of(tree, Side::kSource, "e"), Eigen::Vector3d(1, 0, 0));
  tree.set_position(Side::kSource, test::id_of(tree, Side::kSource, "f"), Eigen::Vector3d(-1, 0, 0));
  tree.set_position(Side::kTarget, test::id_of(tree, Side::kTarget, "q"), Eigen::Vector3d(-1, 0.1, 0));
  tree.set_position(Side::kTarget, test::id_of(tree, Side::kTarget, "r"), Eigen::Vector3d(1, 0.1, 0));
  const CommonGraph g = complete_correspondence(tree);
  test::expect_valid_correspondence(tree, g, "with positions");
  const auto pairs = test::pair_names(tree, g);
  EXPECT_TRUE(pairs.count({{"e"}, {"r"}}));
  EXPECT_TRUE(pairs.count({{"f"}, {"q"}}));
}

TEST(ThesisExample, Heuristic2MergesAdjacentNullComponents) {
  // Source: a chain x-y-z; target: one component w. <{x}, {w}> leaves y and z without counterpart;
  // they are adjacent, so they form one null node, and the connection between them lies inside it.
  ConstraintTree tree(test::make_graph({"x", "y", "z"}, {{"1", "x", "y"}, {"2", "y", "z"}}),
                      test::make_graph({"w"}, {}));
  tree.constrain(by_name(tree, {"x"}, {"w"}));
  const CommonGraph g = complete_correspondence(tree);
  test::expect_valid_correspondence(tree, g, "chain");
  using Pair = std::pair<Names, Names>;
  EXPECT_EQ(test::pair_names(tree, g), (std::set<Pair>{{{"x"}, {"w"}}, {{"y", "z"}, {}}}));
  ASSERT_EQ(g.nodes.size(), 2u);
  EXPECT_EQ(g.nodes[1].rule, PairRule::kHeuristic2);
  ASSERT_EQ(g.edges.size(), 2u);
  EXPECT_EQ(g.edges[0].nodes, (std::array<int, 2>{0, 1}));
  EXPECT_EQ(g.edges[1].nodes, (std::array<int, 2>{1, 1}));  // inside the merged null node
}

// Figure 4.8: calf and cow, tails paired, heads cut off the bodies and paired, then the cow's head
// merged back into its body.
TEST(ThesisExample, Figure4_8CalfCowMerge) {
  ConstraintTree tree(test::make_graph({"body", "tail"}, {{"tail-body", "tail", "body"}}),
                      test::make_graph({"body", "tail"}, {{"tail-body", "tail", "body"}}));
  // (a) pair the tails; the bodies are then naturally paired.
  tree.constrain(by_name(tree, {"tail"}, {"tail"}));
  EXPECT_EQ(test::canonical(tree), "({tail|tail|tail-body|tail-body},{body|body||})");
  // Cut a head off each body: the structure is unchanged, the head joins the body's leaf.
  for (Side side : {Side::kSource, Side::kTarget}) {
    const ConnectivityGraph& g = tree.graph(side);
    const ComponentId body = *g.find_component("body");
    tree.split(side, body,
               {ConnectivityGraph::SplitPart{g.unused_component_id(), "body", {"tail-body"}, {}},
                ConnectivityGraph::SplitPart{g.unused_component_id() + 1, "head", {}, {}}},
               "neck");
    tree.check_invariants();
  }
  EXPECT_EQ(test::canonical(tree), "({tail|tail|tail-body|tail-body},{body,head|body,head|neck|neck})");
  // (b) pair the heads: three correspondences.
  tree.constrain(by_name(tree, {"head"}, {"head"}));
  EXPECT_EQ(test::canonical(tree), "((-,{tail|tail|tail-body|tail-body}),({head|head|neck|neck},{body|body||}))");
  EXPECT_EQ(test::partition(tree).size(), 3u);
  // (c) merge the cow's head and body: the head constraint separates them and is removed.
  const ConnectivityGraph& cow = tree.graph(Side::kTarget);
  const ComponentId head = *cow.find_component("head"), body = *cow.find_component("body");
  EXPECT_THAT(tree.separating_constraints(Side::kTarget, head, body), ElementsAre(2));
  const MergeReport report = tree.merge(Side::kTarget, body, head, cow.unused_component_id(), "body");
  tree.check_invariants();
  ASSERT_EQ(report.removed.size(), 1u);
  EXPECT_EQ(report.removed[0].id, 2);
  EXPECT_TRUE(report.removed[0].was_active);
  EXPECT_THAT(report.removed[0].reason, ::testing::HasSubstr("'head'"));
  EXPECT_THAT(report.removed[0].reason, ::testing::HasSubstr("'body'"));
  EXPECT_THAT(report.removed_connections, ElementsAre("neck"));
  EXPECT_EQ(tree.record(2).state, ConstraintState::kRemoved);
  EXPECT_THROW(tree.redo(2), Error);
  // Almost Figure 4.8(a) again, with the calf's decomposition kept.
  EXPECT_EQ(test::canonical(tree), "({tail|tail|tail-body|tail-body},{body,head|body|neck|})");
  EXPECT_THAT(tree.active_constraints(), ElementsAre(1));
}

TEST(ThesisExample, ReportJson) {
  const ConstraintTree tree = figure_4_3();
  EXPECT_EQ(nlohmann::json(constraints_json(tree)),
            nlohmann::json::parse(R"([{"source": ["b", "d"], "target": ["p", "s"]},
                                                               {"source": ["a", "b"], "target": ["s", "t", "u"]}])"));
  EXPECT_EQ(nlohmann::json(leaves_json(tree)[2]), nlohmann::json::parse(R"({"source": ["a"], "target": ["t", "u"],
                                                             "source_connections": [], "target_connections": ["10"]})"));
}

}  // namespace
}  // namespace mm

namespace mm {
namespace {

TEST(GlobalEdgeCases, EmptyAndOneSidedProblems) {
  const ConstraintTree empty;
  empty.check_invariants();
  EXPECT_EQ(empty.leaves().size(), 1u);
  const CommonGraph none = complete_correspondence(empty);
  EXPECT_TRUE(none.nodes.empty());
  EXPECT_TRUE(none.edges.empty());

  // Nothing on the target: every source component is null, connected ones in one node.
  const ConstraintTree one_sided(test::make_graph({"a", "b", "c", "d"}, {{"1", "a", "b"}, {"2", "b", "c"}}),
                                 ConnectivityGraph{});
  const CommonGraph g = complete_correspondence(one_sided);
  test::expect_valid_correspondence(one_sided, g, "one-sided");
  using Pair = std::pair<Names, Names>;
  EXPECT_EQ(test::pair_names(one_sided, g), (std::set<Pair>{{{"a", "b", "c"}, {}}, {{"d"}, {}}}));
  EXPECT_THROW(ConstraintTree(one_sided).constrain({{0}, {0}}), Error);
}

TEST(GlobalEdgeCases, ParallelConnectionsArePairedByPosition) {
  // A mug: handle joined to the body twice, on both meshes. With positions the upper joint pairs
  // with the upper joint even though the ids say otherwise.
  ConnectivityGraph gs, gt;
  for (ConnectivityGraph* g : {&gs, &gt}) {
    g->add_component(0, "body");
    g->add_component(1, "handle");
  }
  gs.add_connection("top", 0, 1, Eigen::Vector3d(0, 1, 0));
  gs.add_connection("bottom", 0, 1, Eigen::Vector3d(0, -1, 0));
  gt.add_connection("a", 0, 1, Eigen::Vector3d(0, -1.1, 0));
  gt.add_connection("b", 0, 1, Eigen::Vector3d(0, 0.9, 0));
  ConstraintTree tree(gs, gt);
  const CommonGraph g = complete_correspondence(tree);
  test::expect_valid_correspondence(tree, g, "mug");
  const nlohmann::json j = correspondence_json(tree, g);
  EXPECT_EQ(j["connections"], nlohmann::json::parse(R"([{"source": "top", "target": "b"},
                                                        {"source": "bottom", "target": "a"}])"));
}

}  // namespace
}  // namespace mm
