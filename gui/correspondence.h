// The editor's view of the global-level correspondence (thesis 4.1): the constraint tree built from
// the project's constraints, the candidates of a selection (4.1.5), the validity check of a pairing
// (4.1.5) and the complete correspondence G_st (4.1.6), computed by core/global.
//
// The interface uses plain types (component ids and names) so that the views need not know
// core/global's types, and core/global need not know the document: only correspondence.cpp
// includes core/global, and correspondence_input() in object_view.cpp builds the input from the
// document.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace mm::gui {

inline constexpr int kSourceSide = 0, kTargetSide = 1;  // as mm::Side's values

// One mesh's connectivity graph: components (Decomposition ids and names) and connections.
struct GraphInput {
  struct Node {
    int id = 0;
    std::string name;
    std::array<double, 3> position{};  // centroid, in the mesh's normalised frame (tie-breaking only)
  };
  struct Edge {
    std::string id;
    int a = 0, b = 0;
    std::array<double, 3> position{};
  };
  std::vector<Node> components;
  std::vector<Edge> connections;
};

struct PairingInput {
  std::vector<int> source, target;  // component ids
};

struct CorrespondenceInput {
  std::array<GraphInput, 2> graphs;
  std::vector<PairingInput> constraints;  // the project's constraints in order
  std::uint64_t revision = 0;             // of the document the input was taken from
};

// One node of G_st: components paired (either side empty: the null component).
struct DeducedPair {
  std::vector<int> source, target;
  std::string rule;      // which rule of 4.1.6 produced it ("last in leaf", "heuristic 3", ...)
  bool assumed = false;  // a heuristic's assumption, not forced by the constraints
  bool null() const { return source.empty() || target.empty(); }
};

struct PairingCheck {
  bool similar = true;
  std::string warning;  // empty when similar; names the components that are not candidates
};

// An immutable result; queries may run on any thread.
class Correspondence {
 public:
  // Builds the graphs, applies the constraints in order and computes G_st. A constraint that
  // core/global refuses (it names a component twice, say) is skipped and reported in problems().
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
