// The peer benchmark (issue 15): every pair of ../shared/peer/PAIRS.tsv (read from there, skipped
// when absent; the meshes are never copied into the repository) morphed as a project with one
// component per mesh and one feature-vertex pair per landmark pair. Per pair and patch-map setting
// it prints: success, the peer's distortion figure (mean, 95th percentile, maximum; core/param/
// distortion.h, the same figure as peer_metric.py), flipped map triangles, near-degenerate faces,
// the meta-mesh size and the seconds from loading to the meta-mesh. With `remeshed`, each pair is
// morphed with the compatible remesh (issue 16) instead, and the table gives the remesh's figures:
// vertices against the budget (the larger input's count), the share of triangles with an angle under
// 20 degrees and the smallest angle at each end, and the remesh's time against the overlay's.
// With `frames`, each pair is morphed with the default meta-mesh and every interpolation method, and
// the table gives the mid-frame self-checks of report.json (issue 17) at t = .25, .5 and .75: the
// volume kept against the blend of the end volumes, folds and triangles facing away from both ends.
// With `aligned`, the target is first placed onto the source by the automatic alignment (issue 18,
// core/align/align.h), as `metamorph-cli align` does.
// Figures: docs/performance.md.
//
//   build/tests/param/bench_peer [harmonic|low-distortion ...] [remeshed|frames] [aligned]
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "core/align/align.h"
#include "core/base/error.h"
#include "core/interp/evaluator.h"
#include "core/interp/quality.h"
#include "core/interp/stage.h"
#include "core/param/distortion.h"
#include "core/project/commands.h"
#include "core/project/document.h"
#include "core/project/morph.h"
#include "peer_pairs.h"

int main(int argc, char** argv) {
  std::vector<std::string> settings;
  bool remeshed = false, frames = false, aligned = false;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "remeshed")
      remeshed = true;
    else if (std::string(argv[i]) == "aligned")
      aligned = true;
    else if (std::string(argv[i]) == "frames")
      frames = true;
    else
      settings.emplace_back(argv[i]);
  }
  if (settings.empty()) settings = frames ? std::vector<std::string>{"low-distortion"} : std::vector<std::string>{"harmonic", "low-distortion"};
  const auto pairs = mm::test_peer::peer_pairs();
  if (pairs.empty()) {
    std::printf("skipped: %s/PAIRS.tsv does not exist\n", mm::test_peer::peer_folder().string().c_str());
    return 0;
  }
  if (frames)
    std::printf("%-22s %-15s %-9s %-17s %-17s %-17s\n", "pair", "maps", "method", "t=.25 vol/fold/fl", "t=.5 vol/fold/fl",
                "t=.75 vol/fold/fl");
  else if (remeshed)
    std::printf("%-22s %-15s %-4s %8s %7s %9s %9s %9s %9s %9s %9s\n", "pair", "maps", "ok", "vertices", "budget",
                "under20_s", "under20_t", "min_s", "min_t", "remesh_ms", "overlay_ms");
  else
    std::printf("%-22s %-15s %-4s %9s %9s %10s %6s %6s %9s %7s\n", "pair", "maps", "ok", "distort", "p95", "max",
                "flips", "degen", "vertices", "seconds");
  for (const auto& setting : settings) {
    for (const auto& pair : pairs) {
      const auto t0 = std::chrono::steady_clock::now();
      try {
        mm::Project project = pair.project;
        project.maps = setting;
        if (remeshed) project.meta_mesh.mesh = "remeshed";
        auto doc = mm::Document::from_project(project, mm::test_peer::peer_folder(), pair.name);
        if (aligned)
          doc.execute(std::make_unique<mm::SetPlacementCommand>(
              mm::Side::kTarget,
              mm::align_meshes(*doc.model(mm::Side::kSource).loaded.mesh, *doc.model(mm::Side::kTarget).loaded.mesh)
                  .placement));
        const auto stage = mm::compute_morph(doc);
        if (frames) {
          const mm::MetaMesh& meta = stage.result.meta;
          const mm::QualityMeter meter(meta.mesh, meta.source_position, meta.target_position);
          std::vector<Eigen::Vector3d> out(meta.n_vertices());
          for (auto m : {mm::InterpolationMethod::kSkeleton, mm::InterpolationMethod::kGradient}) {
            mm::InterpolationSettings interpolation = mm::interpolation_settings(project);
            interpolation.method = m;
            mm::FrameEvaluator ev(meta, mm::skeleton_morph(doc, stage.global), interpolation);
            std::printf("%-22s %-15s %-9s", pair.name.c_str(), setting.c_str(), mm::method_name(m));
            for (double t : {0.25, 0.5, 0.75}) {
              ev.evaluate(t, out);
              const mm::FrameQuality q = meter.measure(out, t);
              std::printf(" %5.2f/%4d/%4d    ", q.volume / q.volume_blend, q.folds, q.flipped);
            }
            std::printf("\n");
          }
          std::fflush(stdout);
          continue;
        }
        if (remeshed) {
          const auto& r = stage.remesh["remeshed"];
          std::printf("%-22s %-15s %-4s %8d %7d %9.3f %9.3f %9.2f %9.2f %9.0f %9.0f\n", pair.name.c_str(), setting.c_str(),
                      "yes", r["vertices"].get<int>(), stage.remesh["budget"].get<int>(),
                      r["source"]["under_20_degrees"].get<double>(), r["target"]["under_20_degrees"].get<double>(),
                      r["source"]["smallest_angle"].get<double>(), r["target"]["smallest_angle"].get<double>(),
                      stage.timings.remesh, stage.timings.param + stage.timings.merge);
          std::fflush(stdout);
          continue;
        }
        std::vector<char> judged;
        for (const auto& n : stage.global.common.nodes) judged.push_back(!n.null());
        const auto d = mm::map_distortion(stage.result.meta, judged);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("%-22s %-15s %-4s %9.3f %9.2f %10.1f %6d %6d %9zu %7.1f\n", pair.name.c_str(), setting.c_str(),
                    "yes", d.mean, d.p95, d.max, stage.result.stats.flipped_triangles, d.near_degenerate,
                    stage.result.meta.n_vertices(), s);
      } catch (const mm::Error& e) {
        std::printf("%-22s %-15s %-4s %s\n", pair.name.c_str(), setting.c_str(), "no", e.what());
      }
      std::fflush(stdout);
    }
  }
  return 0;
}
