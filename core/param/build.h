// From component pairs to the meta-mesh: compatible layouts for every pair (4.2.4), patch maps and
// overlays (4.2.5), null components (4.2.6), assembled into M_st.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/base/error.h"
#include "core/base/side.h"
#include "core/param/meta_mesh_builder.h"
#include "core/patches/layout.h"

namespace mm {

// A non-null component pair: its G_st node and what patch partitioning needs.
struct PairJob {
  int node = -1;
  LayoutInput input;
};

// A component without counterpart whose boundaries all have counterparts (4.2.6, first case).
struct NullJob {
  int node = -1;
  Side side = Side::kSource;
  std::vector<FaceHandle> faces;
  std::string name;
};

struct PairReport {
  int node = -1;
  std::string name;
  int patches = 0, source_refinement = 0, target_refinement = 0;
  int first_tree_links = 0, second_tree_links = 0, splitting_links = 0;
  double layout_ms = 0, param_ms = 0;
};

struct MetaMeshResult {
  MetaMesh meta;
  MetaMeshStats stats;
  std::vector<PairReport> pairs;
  // patches_ms sums the pairs' layout times; they run beside the previous pair's maps (param_ms),
  // so the two overlap in wall time.
  double patches_ms = 0, param_ms = 0, merge_ms = 0;
};

// A component pair whose compatible layouts (4.2.4) could not be built: the message names the pair
// and why; `node` is its PairJob::node (compute_morph nulls that pair and builds again, issue 21).
class PairBuildError : public Error {
 public:
  PairBuildError(int node, const std::string& message) : Error(message), node(node) {}
  int node;
};

// Builds the meta-mesh; `keep_charts` keeps the patch maps' domains in it (MetaMesh::charts), for the
// compatible remesh. `progress(done, total)` is called after each pair (may be empty). Throws
// mm::Error naming the component pair that failed and why (PairBuildError when its layouts failed).
MetaMeshResult build_meta_mesh(const TriMesh& source, const TriMesh& target, const std::vector<PairJob>& pairs,
                               const std::vector<NullJob>& nulls, const std::function<void(int, int)>& progress = {},
                               MetaMeshMode mode = MetaMeshMode::kOverlay, bool low_distortion = false,
                               bool keep_charts = false);

}  // namespace mm
