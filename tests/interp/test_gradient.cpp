// The gradient-domain method (core/interp/gradient.h; issue 17): exact ends, a rigid turn stays
// rigid, and on the demos' real meta-meshes it keeps the volume and does not fold where the
// skeleton-guided method does.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/interp/gradient.h"
#include "core/interp/quality.h"
#include "core/interp/stage.h"
#include "core/project/morph.h"
#include "tests/interp/morphs.h"
#include "tests/exact_overlay.h"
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

// A ribbon along x (one meta-component, 80 x 2 quads, each split in two), its target's last quarter
// twisted about the x axis by `degrees` in all, evenly along its length.
MetaMesh twisted_ribbon(double degrees) {
  MetaMesh m;
  const int columns = 80, rows = 2;
  std::vector<TriMesh::VertexHandle> v;
  for (int i = 0; i <= columns; ++i)
    for (int j = 0; j <= rows; ++j) {
      const Vector3d p(10.0 * i / columns, 0.25 * j / rows - 0.125, 0);
      v.push_back(m.mesh.add_vertex(TriMesh::Point(p.x(), p.y(), p.z())));
      m.source_position.push_back(p);
      const double along = std::max(0.0, (i - 0.75 * columns) / (0.25 * columns));
      const Eigen::AngleAxisd twist(degrees * M_PI / 180 * along, Vector3d::UnitX());
      m.target_position.push_back(twist * p);
    }
  for (int i = 0; i < columns; ++i)
    for (int j = 0; j < rows; ++j) {
      const int a = i * (rows + 1) + j, b = a + rows + 1;
      m.mesh.add_face(v[a], v[b], v[b + 1]);
      m.mesh.add_face(v[a], v[b + 1], v[a + 1]);
    }
  m.face_component.assign(m.mesh.n_faces(), 0);
  return m;
}

// A ribbon whose end is twisted by 240 degrees: the ribbon as a whole turns by a little (its best
// rotation follows the untwisted three quarters), so the triangles near the end turn by over 180
// degrees relative to it. Taken the shorter way one by one, the triangles on either side of the
// half turn would turn in opposite directions and the mid-frames would tear into folds there;
// cohered (GradientMorph::cohere_turns) the twist unwinds evenly: every frame is a smooth ribbon
// whose edges keep their lengths.
TEST(GradientMorph, ATwistPastTheHalfTurnUnwindsWithoutFolds) {
  const MetaMesh m = twisted_ribbon(240);
  GradientMorph g(m);
  const QualityMeter meter(m.mesh, m.source_position, m.target_position);
  std::vector<Vector3d> out(g.n_vertices());
  for (double t : {0.25, 0.5, 0.75}) {
    g.evaluate(t, out);
    const FrameQuality q = meter.measure(out, t);
    EXPECT_EQ(q.folds, 0) << "t = " << t;
    // The twisted end shears its triangles (12 degrees of twist per column), so edge lengths stray
    // from the blend of their end lengths by up to 10 % (2026-12-20); torn, they stray by 24-53 %.
    EXPECT_LT(q.max_edge_deviation, 0.15) << "t = " << t;
    // Neighbouring columns of the ribbon stay nearly parallel: the normals of two triangles one
    // column apart differ by at most 240 / 20 = 12 degrees of twist, never by a tear.
    double worst = 0;
    for (size_t f = 0; f + 4 < m.n_faces(); f += 4) {
      auto normal = [&](size_t face) {
        auto fv = m.mesh.cfv_iter(TriMesh::FaceHandle(static_cast<int>(face)));
        const Vector3d a = out[(fv++)->idx()], b = out[(fv++)->idx()], c = out[fv->idx()];
        return Vector3d((b - a).cross(c - a).normalized());
      };
      worst = std::max(worst, std::acos(std::clamp(normal(f).dot(normal(f + 4)), -1.0, 1.0)) * 180 / M_PI);
    }
    EXPECT_LT(worst, 15) << "t = " << t;
  }
}

struct Figures {
  double volume_kept = 1;
  int folds = 0, flipped = 0;
};

// Mid-frame figures of a document's morph by the gradient and the skeleton-guided method (as
// report.json measures them), on one computed morph.
struct MidFrames {
  std::vector<Figures> gradient, skeleton;
};
MidFrames mid_frames(const Document& doc) {
  const MorphStage stage = compute_morph(doc);
  const MetaMesh& meta = stage.result.meta;
  const QualityMeter meter(meta.mesh, meta.source_position, meta.target_position);
  std::vector<Vector3d> out(meta.n_vertices());
  const SkeletonMorph morph = skeleton_morph(doc, stage.global);
  MidFrames figures;
  for (auto m : {InterpolationMethod::kGradient, InterpolationMethod::kSkeleton}) {
    FrameEvaluator ev(meta, morph, method(m));
    auto& of_method = m == InterpolationMethod::kGradient ? figures.gradient : figures.skeleton;
    for (double t : {0.25, 0.5, 0.75}) {
      ev.evaluate(t, out);
      const FrameQuality q = meter.measure(out, t);
      of_method.push_back({q.volume / q.volume_blend, q.folds, q.flipped});
    }
  }
  return figures;
}

// Every mid-frame keeps at least `volume` of the end-volume blend, folds nowhere and has at most 8
// triangles facing away from both ends.
void expect_calm(const std::vector<Figures>& frames, double volume) {
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_GE(frames[i].volume_kept, volume) << "frame " << i;
    EXPECT_EQ(frames[i].folds, 0) << "frame " << i;
    EXPECT_LE(frames[i].flipped, 8) << "frame " << i;
  }
}

// T-U (the headline demo) on the thesis's harmonic maps: the skeleton-guided method crumples the arms
// (folds, 73 % of the volume at t = 0.5 on 2026-12-18); the gradient method keeps over 90 % and folds
// nowhere. (With the default low-distortion maps neither method folds; the gradient method keeps
// 91 / 88 / 93 %: TUOnTheDefaultMapsDoesNotFold.)
TEST(GradientMorph, TUKeepsItsVolumeAndDoesNotFold) {
  const auto figures = mid_frames(test::open_harmonic(test::asset("T-U.mmproj")));
  expect_calm(figures.gradient, 0.9);
  EXPECT_GT(figures.skeleton[1].folds, 0) << "the comparison no longer shows what the gradient method mends";
}

// T-U on the default maps (low-distortion, issue 15) and meta-mesh: neither method folds, and the
// gradient method keeps at least 85 % of the end-volume blend (91 / 88 / 93 % on 2026-12-22).
TEST(GradientMorph, TUOnTheDefaultMapsDoesNotFold) {
  const Document doc = Document::open(test::asset("T-U.mmproj"));
  ASSERT_EQ(doc.project().maps, "low-distortion");
  const auto figures = mid_frames(doc);
  expect_calm(figures.gradient, 0.85);
  for (size_t i = 0; i < figures.skeleton.size(); ++i) EXPECT_EQ(figures.skeleton[i].folds, 0) << "frame " << i;
}

// cow-triceratops: at least 90 % of the end-volume blend in every mid-frame, and fewer folds than
// the skeleton-guided method (on 2026-12-18: 20 / 95 / 9 against 81 / 114 / 82).
TEST(GradientMorph, CowTriceratopsKeepsItsVolumeWithFewerFolds) {
  MM_REQUIRE_DEMO_MESHES();
  const Document doc = Document::open(test::asset("cow-triceratops.mmproj"));
  const auto [gradient, skeleton] = mid_frames(doc);
  for (size_t i = 0; i < gradient.size(); ++i) {
    EXPECT_GE(gradient[i].volume_kept, 0.9) << "frame " << i;
    EXPECT_LT(gradient[i].folds, skeleton[i].folds) << "frame " << i;
    EXPECT_LT(gradient[i].flipped, skeleton[i].flipped) << "frame " << i;
  }
}

}  // namespace
}  // namespace mm
