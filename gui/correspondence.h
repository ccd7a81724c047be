// The editor's view of the global-level correspondence (thesis 4.1): the constraint tree built from
// the project's constraints, the candidates of a selection (4.1.5), the validity check of a pairing
// (4.1.5) and the complete correspondence G_st (4.1.6), computed by core/global exactly as
// mm::compute_global (core/project/pipeline.h) does for the CLI.
//
// The input is taken from the document on the UI thread (correspondence_input: the connectivity
// graphs and the constraints as component ids), so that the tree and G_st can be computed on the
// worker while the document changes; the result is immutable.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/global/graph.h"

namespace mm {
class Document;
}

namespace mm::gui {

inline constexpr int kSourceSide = 0, kTargetSide = 1;  // as mm::Side's values

struct PairingInput {
  std::vector<int> source, target;  // component ids
};

struct CorrespondenceInput {
  std::array<global::ConnectivityGraph, 2> graphs;
  std::vector<PairingInput> constraints;  // the project's constraints in order
  std::uint64_t revision = 0;             // of the document the input was taken from
};

// The graphs (mm::connectivity_graph, with the constrained components as anchors, as
// mm::compute_global builds them) and the constraints of a document.
CorrespondenceInput correspondence_input(const Document& doc);

// One node of G_st: components paired (either side empty: the null component).
struct DeducedPair {
  std::vector<int> source, target;
  // Where it comes from: "yours (N)" when it is exactly the user's constraint N (numbered from 1, as
  // in the Constraints list), else the rule of 4.1.6 that produced it ("deduced", "assumed (H3)", ...).
  std::string rule;
  bool assumed = false;     // a heuristic's assumption, not forced by the constraints
  std::string explanation;  // what `rule` means, one or two sentences (the tooltip of the "how" cell)
  int constraint = -1;      // the index of the user's constraint it is, or -1
  bool null() const { return source.empty() || target.empty(); }
};

struct PairingCheck {
  bool similar = true;
  std::string warning;  // empty when similar; names the components that are not candidates
};

// An immutable result; its queries may run on any thread.
class Correspondence {
 public:
  // Applies the constraints in order and computes G_st. A constraint that core/global refuses is
  // skipped and reported in problems().
  static std::shared_ptr<const Correspondence> compute(const CorrespondenceInput& input);
  ~Correspondence();

  std::uint64_t revision() const { return revision_; }
  const std::vector<DeducedPair>& pairs() const { return pairs_; }
  const std::vector<std::string>& problems() const { return problems_; }
  // The candidates on the other side of components `selection` of `side` (4.1.5).
  std::vector<int> candidates(int side, const std::vector<int>& selection) const;
  // The connectivity-similarity check of a pairing about to be made (4.1.5).
  PairingCheck check(const PairingInput& pairing) const;

 private:
  Correspondence();
  struct Tree;
  std::unique_ptr<Tree> tree_;
  std::uint64_t revision_ = 0;
  std::vector<DeducedPair> pairs_;
  std::vector<std::string> problems_;
};

}  // namespace mm::gui
