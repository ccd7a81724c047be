// The only file of the editor that includes core/global (see correspondence.h for why).
#include "gui/correspondence.h"

#include "core/base/error.h"
#include "core/global/candidates.h"
#include "core/global/constraint_tree.h"
#include "core/global/correspondence.h"

namespace mm::gui {

using global::ConnectivityGraph;
using global::ConstraintCheck;
using global::ConstraintTree;
using global::PairRule;

static_assert(static_cast<int>(mm::Side::kSource) == kSourceSide && static_cast<int>(mm::Side::kTarget) == kTargetSide);

struct Correspondence::Tree {
  ConstraintTree tree;
};

Correspondence::Correspondence() = default;
Correspondence::~Correspondence() = default;

namespace {

Side side_of(int side) {
  return side == kSourceSide ? Side::kSource : Side::kTarget;
}

ConnectivityGraph make_graph(const GraphInput& input) {
  ConnectivityGraph graph;
  for (const auto& c : input.components)
    graph.add_component(c.id, c.name, Eigen::Vector3d(c.position[0], c.position[1], c.position[2]));
  for (const auto& e : input.connections)
    graph.add_connection(e.id, e.a, e.b, Eigen::Vector3d(e.position[0], e.position[1], e.position[2]));
  return graph;
}

std::string rule_text(PairRule rule) {
  switch (rule) {
    case PairRule::kHeuristic1:
      return "null (H1)";
    case PairRule::kHeuristic2:
      return "nulls merged (H2)";
    case PairRule::kHeuristic3:
      return "assumed (H3)";
    case PairRule::kHeuristic4:
      return "assumed (H4)";
    case PairRule::kHeuristic5:
      return "assumed (H5)";
    case PairRule::kFallback:
      return "fallback";
    case PairRule::kLastInLeaf:
      return "deduced";
  }
  return global::rule_name(rule);
}

}  // namespace

std::shared_ptr<const Correspondence> Correspondence::compute(const CorrespondenceInput& input) {
  std::shared_ptr<Correspondence> result(new Correspondence());
  result->revision_ = input.revision;
  // The graphs move into the tree (never copied).
  result->tree_ =
      std::make_unique<Tree>(Tree{ConstraintTree(make_graph(input.graphs[0]), make_graph(input.graphs[1]))});
  ConstraintTree& tree = result->tree_->tree;
  for (size_t i = 0; i < input.constraints.size(); ++i) {
    try {
      tree.constrain({input.constraints[i].source, input.constraints[i].target});
    } catch (const Error& e) {
      result->problems_.push_back(cat("constraint ", i + 1, " is ignored: ", e.what()));
    }
  }
  for (const auto& pair : global::compute_complete_component_correspondence(tree)) {
    DeducedPair p;
    p.source = pair.source;
    p.target = pair.target;
    p.rule = rule_text(pair.rule);
    // Forced by the constraints: the last pair of a leaf, and a component left alone (H1, H2).
    p.assumed =
        pair.rule != PairRule::kLastInLeaf && pair.rule != PairRule::kHeuristic1 && pair.rule != PairRule::kHeuristic2;
    result->pairs_.push_back(std::move(p));
  }
  return result;
}

std::vector<int> Correspondence::candidates(int side, const std::vector<int>& selection) const {
  if (selection.empty()) return {};
  try {
    return global::candidates(tree_->tree, side_of(side), selection);
  } catch (const Error&) {
    return {};  // a stale selection (a component that no longer exists): no candidates
  }
}

PairingCheck Correspondence::check(const PairingInput& pairing) const {
  PairingCheck out;
  try {
    const ConstraintCheck c = global::check_constraint(tree_->tree, {pairing.source, pairing.target});
    out.similar = c.similar;
    out.warning = c.warning;
  } catch (const Error& e) {
    out.similar = false;
    out.warning = e.what();
  }
  return out;
}

}  // namespace mm::gui
