// The gradient-domain method (core/interp/gradient.h; issue 17): exact ends, a rigid turn stays
// rigid, and on the demos' real meta-meshes it keeps the volume and does not fold where the
// skeleton-guided method does.
#include <gtest/gtest.h>

#include "core/interp/gradient.h"
#include "core/interp/quality.h"
#include "core/interp/stage.h"
#include "core/project/morph.h"
#include "tests/interp/morphs.h"
#include "tests/support.h"

namespace mm {
namespace {

using Eigen::Vector3d;

InterpolationSettings method(InterpolationMethod m) {
  InterpolationSettings s;
  s.method = m;
  return s;
}

// A component turned by 120 degrees: every mid-frame is the same shape turned part of the way,
// each edge keeping its length (the linear blend would shrink it).
TEST(GradientMorph, ARigidTurnStaysRigid) {
  auto m = test::rotated_copy(test::tube(20, 16, 0.4, 2.0), 120);
  GradientMorph g(m.mesh);
  std::vector<Vector3d> out(g.n_vertices());
  for (double t : {0.25, 0.5, 0.75}) {
    g.evaluate(t, out);
    double worst = 0;
    for (auto e : m.mesh.mesh.edges()) {
      auto h = m.mesh.mesh.halfedge_handle(e, 0);
      const int a = m.mesh.mesh.from_vertex_handle(h).idx(), b = m.mesh.mesh.to_vertex_handle(h).idx();
      const double l0 = (m.mesh.source_position[b] - m.mesh.source_position[a]).norm();
      worst = std::max(worst, std::abs((out[b] - out[a]).norm() - l0) / l0);
    }
    EXPECT_LT(worst, 1e-9) << "t = " << t;
    // Turned by t * 120 degrees about y: a vertex off the axis lands where the rotation puts it.
    const Eigen::Matrix3d r = Eigen::AngleAxisd(t * 120 * M_PI / 180, Vector3d::UnitY()).toRotationMatrix();
    Vector3d cs = Vector3d::Zero(), co = Vector3d::Zero();
    for (size_t v = 0; v < out.size(); ++v) cs += m.mesh.source_position[v], co += out[v];
    cs /= static_cast<double>(out.size());
    co /= static_cast<double>(out.size());
    for (size_t v = 0; v < out.size(); v += 37)
      EXPECT_LT((out[v] - co - r * (m.mesh.source_position[v] - cs)).norm(), 1e-8) << "vertex " << v << ", t = " << t;
  }
}

TEST(GradientMorph, ExactAtBothEndsThroughTheEvaluator) {
  auto m = test::bent_tube(0.3, M_PI / 2);
  FrameEvaluator ev = m.evaluator(method(InterpolationMethod::kGradient));
  std::vector<Vector3d> out(ev.n_vertices());
  ev.evaluate(0, out);
  EXPECT_EQ(out, m.mesh.source_position);
  ev.evaluate(1, out);
  EXPECT_EQ(out, m.mesh.target_position);
  // The solve itself reaches the target at t = 1 (up to rounding), not only the evaluator's shortcut.
  GradientMorph g(m.mesh);
  g.evaluate(1, out);
  double worst = 0;
  for (size_t v = 0; v < out.size(); ++v) worst = std::max(worst, (out[v] - m.mesh.target_position[v]).norm());
  EXPECT_LT(worst, 1e-7);
}

struct Figures {
  double volume_kept = 1;
  int folds = 0, flipped = 0;
};

// Mid-frame figures of a document's morph by one method (as report.json measures them).
std::vector<Figures> mid_frames(const Document& doc, InterpolationMethod m) {
  const MorphStage stage = compute_morph(doc);
  const MetaMesh& meta = stage.result.meta;
  FrameEvaluator ev(meta, skeleton_morph(doc, stage.global), method(m));
  const QualityMeter meter(meta.mesh, meta.source_position, meta.target_position);
  std::vector<Vector3d> out(meta.n_vertices());
  std::vector<Figures> figures;
  for (double t : {0.25, 0.5, 0.75}) {
    ev.evaluate(t, out);
    const FrameQuality q = meter.measure(out, t);
    figures.push_back({q.volume / q.volume_blend, q.folds, q.flipped});
  }
  return figures;
}

// T-U (the headline demo): the skeleton-guided method crumples the arms (folds, 73 % of the volume
// at t = 0.5 on 2026-12-18); the gradient method keeps over 90 % and folds nowhere.
TEST(GradientMorph, TUKeepsItsVolumeAndDoesNotFold) {
  const Document doc = Document::open(test::asset("T-U.mmproj"));
  const auto gradient = mid_frames(doc, InterpolationMethod::kGradient);
  const auto skeleton = mid_frames(doc, InterpolationMethod::kSkeleton);
  for (size_t i = 0; i < gradient.size(); ++i) {
    EXPECT_GE(gradient[i].volume_kept, 0.9) << "frame " << i;
    EXPECT_EQ(gradient[i].folds, 0) << "frame " << i;
    EXPECT_LE(gradient[i].flipped, 8) << "frame " << i;
  }
  EXPECT_GT(skeleton[1].folds, 0) << "the comparison no longer shows what the gradient method mends";
}

// cow-triceratops: at least 90 % of the end-volume blend in every mid-frame, and fewer folds than
// the skeleton-guided method (on 2026-12-18: 20 / 95 / 9 against 81 / 114 / 82).
TEST(GradientMorph, CowTriceratopsKeepsItsVolumeWithFewerFolds) {
  MM_REQUIRE_DEMO_MESHES();
  const Document doc = Document::open(test::asset("cow-triceratops.mmproj"));
  const auto gradient = mid_frames(doc, InterpolationMethod::kGradient);
  const auto skeleton = mid_frames(doc, InterpolationMethod::kSkeleton);
  for (size_t i = 0; i < gradient.size(); ++i) {
    EXPECT_GE(gradient[i].volume_kept, 0.9) << "frame " << i;
    EXPECT_LT(gradient[i].folds, skeleton[i].folds) << "frame " << i;
    EXPECT_LT(gradient[i].flipped, skeleton[i].flipped) << "frame " << i;
  }
}

}  // namespace
}  // namespace mm
