#include "core/param/build.h"

#include <chrono>
#include <future>

namespace mm {

namespace {
double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

MetaMeshResult build_meta_mesh(const TriMesh& source, const TriMesh& target, const std::vector<PairJob>& pairs,
                               const std::vector<NullJob>& nulls, const std::function<void(int, int)>& progress,
                               MetaMeshMode mode, bool low_distortion, bool keep_charts) {
  MetaMeshResult out;
  MetaMeshBuilder builder(source, target, mode, low_distortion);
  if (keep_charts && mode == MetaMeshMode::kOverlay) builder.keep_charts();
  const int total = static_cast<int>(pairs.size() + nulls.size());
  int done = 0;
  // The compatible layouts of the next pair are built on a thread of their own while this pair's
  // patches are mapped (they read only the pair's input); the pairs are added in order, so the
  // meta-mesh is the one built pair by pair (issue 19).
  struct Layouts {
    CompatibleLayouts layouts;
    double ms = 0;
  };
  auto layouts_of = [&](size_t i) {
    return std::async(std::launch::async, [&pairs, i] {
      const auto t0 = std::chrono::steady_clock::now();
      try {
        Layouts l{build_compatible_layouts(pairs[i].input), 0};
        l.ms = ms_since(t0);
        return l;
      } catch (const Error& e) {
        throw PairBuildError(pairs[i].node, e.what());
      }
    });
  };
  std::future<Layouts> next;
  if (!pairs.empty()) next = layouts_of(0);
  for (size_t i = 0; i < pairs.size(); ++i) {
    const auto& job = pairs[i];
    PairReport r;
    r.node = job.node;
    r.name = job.input.name;
    const Layouts built = next.get();
    if (i + 1 < pairs.size()) next = layouts_of(i + 1);
    const auto& layouts = built.layouts;
    r.layout_ms = built.ms;
    r.patches = static_cast<int>(layouts.source.patches.size());
    r.source_refinement = layouts.source.region.added_vertices();
    r.target_refinement = layouts.target.region.added_vertices();
    r.first_tree_links = layouts.first_tree_links;
    r.second_tree_links = layouts.second_tree_links;
    r.splitting_links = layouts.splitting_links;
    const auto t0 = std::chrono::steady_clock::now();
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
