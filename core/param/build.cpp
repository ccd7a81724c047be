#include "core/param/build.h"

#include <chrono>

namespace mm {

namespace {
double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

MetaMeshResult build_meta_mesh(const TriMesh& source, const TriMesh& target, const std::vector<PairJob>& pairs,
                               const std::vector<NullJob>& nulls, const std::function<void(int, int)>& progress,
                               MetaMeshMode mode, bool low_distortion) {
  MetaMeshResult out;
  MetaMeshBuilder builder(source, target, mode, low_distortion);
  const int total = static_cast<int>(pairs.size() + nulls.size());
  int done = 0;
  for (const auto& job : pairs) {
    PairReport r;
    r.node = job.node;
    r.name = job.input.name;
    auto t0 = std::chrono::steady_clock::now();
    const auto layouts = [&] {
      try {
        return build_compatible_layouts(job.input);
      } catch (const Error& e) {
        throw PairBuildError(job.node, e.what());
      }
    }();
    r.layout_ms = ms_since(t0);
    r.patches = static_cast<int>(layouts.source.patches.size());
    r.source_refinement = layouts.source.region.added_vertices();
    r.target_refinement = layouts.target.region.added_vertices();
    r.first_tree_links = layouts.first_tree_links;
    r.second_tree_links = layouts.second_tree_links;
    r.splitting_links = layouts.splitting_links;
    t0 = std::chrono::steady_clock::now();
    builder.add_pair(job.node, layouts, job.input.name);
    r.param_ms = ms_since(t0);
    out.patches_ms += r.layout_ms;
    out.param_ms += r.param_ms;
    out.pairs.push_back(r);
    if (progress) progress(++done, total);
  }
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& job : nulls) {
    builder.add_null(job.node, job.side, job.faces, job.name);
    if (progress) progress(++done, total);
  }
  out.meta = builder.finish();
  out.merge_ms = ms_since(t0);
  out.stats = builder.stats();
  return out;
}

}  // namespace mm
