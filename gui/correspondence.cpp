#include "gui/correspondence.h"

#include <algorithm>

#include "core/base/error.h"
#include "core/global/candidates.h"
#include "core/global/constraint_tree.h"
#include "core/global/correspondence.h"
#include "core/project/document.h"
#include "core/project/pipeline.h"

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
    case PairRule::kRefused:
      return "null (refused)";
  }
  return global::rule_name(rule);
}

std::string rule_explanation(PairRule rule) {
  const std::string fix = " It is an assumption: if it is wrong, pair these components yourself (a constraint).";
  switch (rule) {
    case PairRule::kHeuristic1:
      return "Heuristic 1 of Algorithm 4.3: the only component left in its leaf of the constraint tree, so it has no "
             "counterpart (the null component; drawn striped).";
    case PairRule::kHeuristic2:
      return "Heuristic 2 of Algorithm 4.3: adjacent components without counterpart merged into one null node.";
    case PairRule::kHeuristic3:
      return "Heuristic 3 of Algorithm 4.3: the two components touch the same leaves of the constraint tree and as "
             "many neighbouring components." + fix;
    case PairRule::kHeuristic4:
      return "Heuristic 4 of Algorithm 4.3: the two components touch the same leaves of the constraint tree, with the "
             "closest numbers of neighbouring components." + fix;
    case PairRule::kHeuristic5:
      return "Heuristic 5 of Algorithm 4.3: the two components share a neighbouring leaf, and their other neighbouring "
             "leaves hold one component each." + fix;
    case PairRule::kFallback:
      return "Step 5 of Algorithm 4.3: no heuristic applied, so a component was paired with the null component to "
             "make progress." + fix;
    case PairRule::kLastInLeaf:
      return "Deduced (Step 8 of Algorithm 4.3): the one source and one target component left in a leaf of the "
             "constraint tree; the constraints leave them no other partner.";
    case PairRule::kRefused:
      return "The local stage refused this pair (a boundary without counterpart, see the component view), so for the "
             "morph its components have no counterpart (null components). Pair its unpaired boundaries with "
             "features, or pair the components differently.";
  }
  return {};
}

}  // namespace

CorrespondenceInput correspondence_input(const Document& doc) {
  CorrespondenceInput in;
  in.revision = doc.revision();
  const auto& source = doc.model(Side::kSource).decomposition;
  const auto& target = doc.model(Side::kTarget).decomposition;
  std::vector<ComponentId> anchors[2];
  for (const auto& c : doc.project().constraints) {
    PairingInput p;
    for (const auto& name : c.source)
      if (const auto* x = source.find(name)) p.source.push_back(x->id), anchors[0].push_back(x->id);
    for (const auto& name : c.target)
      if (const auto* x = target.find(name)) p.target.push_back(x->id), anchors[1].push_back(x->id);
    std::sort(p.source.begin(), p.source.end());
    std::sort(p.target.begin(), p.target.end());
    in.constraints.push_back(std::move(p));
  }
  in.graphs[0] = connectivity_graph(source, anchors[0]);
  in.graphs[1] = connectivity_graph(target, anchors[1]);
  return in;
}

std::shared_ptr<const Correspondence> Correspondence::compute(const CorrespondenceInput& input) {
  std::shared_ptr<Correspondence> result(new Correspondence());
  result->revision_ = input.revision;
  // The tree gets copies of the graphs: the input may be shared.
  result->tree_ = std::make_unique<Tree>(Tree{ConstraintTree(input.graphs[0], input.graphs[1])});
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
    // A pair that is exactly one of the user's constraints is the user's, whichever rule of the
    // tree's walk emitted it (a leaf holding two constrained pairs is split by a heuristic).
    std::vector<int> source = p.source, target = p.target;  // sorted, as the constraints' ids are
    std::sort(source.begin(), source.end());
    std::sort(target.begin(), target.end());
    for (size_t i = 0; i < input.constraints.size() && p.constraint < 0; ++i)
      if (!source.empty() && !target.empty() && input.constraints[i].source == source &&
          input.constraints[i].target == target)
        p.constraint = static_cast<int>(i);
    if (p.constraint >= 0) {
      p.rule = cat("yours (", p.constraint + 1, ")");
      p.explanation = cat("You set this pair: constraint ", p.constraint + 1, " of the Constraints list above.");
      p.assumed = false;
    } else {
      p.rule = rule_text(pair.rule);
      p.explanation = rule_explanation(pair.rule);
      // Forced by the constraints: the last pair of a leaf, and a component left alone (H1, H2).
      p.assumed = pair.rule != PairRule::kLastInLeaf && pair.rule != PairRule::kHeuristic1 &&
                  pair.rule != PairRule::kHeuristic2;
    }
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
