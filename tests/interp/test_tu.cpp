// The T-U demo through the real meta-mesh (core/param): the skeleton-guided morph against the
// linear one, single against double binding (Fig 5.9), and boundary blending (5.4.4).
#include <gtest/gtest.h>

#include <numeric>
#include <optional>

#include "core/interp/quality.h"
#include "core/interp/stage.h"
#include "core/project/morph.h"
#include "tests/support.h"
#include "tests/exact_overlay.h"

namespace mm {
namespace {

using Eigen::Vector3d;
using Positions = std::vector<Vector3d>;

struct TU {
  Document doc = test::open_exact(test::asset("T-U.mmproj"));
  MorphStage stage = compute_morph(doc);
  const MetaMesh& meta = stage.result.meta;
  SkeletonMorph morph = skeleton_morph(doc, stage.global);

  FrameEvaluator evaluator(InterpolationSettings s) const { return FrameEvaluator(meta, morph, s); }
  double area(FaceHandle f, const Positions& p) const {
    int t[3], k = 0;
    for (auto v : meta.mesh.fv_range(f)) t[k++] = v.idx();
    return 0.5 * (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).norm();
  }
  // The share of the surface (by mean end area) turned over at frame f: an odd number of flips
  // between consecutive frames on the way there.
  double inverted_share(FrameEvaluator& ev, double f, int steps) const {
    Positions prev = meta.source_position, cur(meta.n_vertices());
    std::vector<char> parity(meta.n_faces(), 0);
    for (int i = 1; i <= steps; ++i) {
      ev.evaluate(f * i / steps, cur);
      for (auto face : meta.mesh.faces()) {
        int t[3], k = 0;
        for (auto v : meta.mesh.fv_range(face)) t[k++] = v.idx();
        const Vector3d a = (prev[t[1]] - prev[t[0]]).cross(prev[t[2]] - prev[t[0]]);
        const Vector3d b = (cur[t[1]] - cur[t[0]]).cross(cur[t[2]] - cur[t[0]]);
        if (a.dot(b) < 0) parity[face.idx()] ^= 1;
      }
      prev = cur;
    }
    double inverted = 0, total = 0;
    for (auto face : meta.mesh.faces()) {
      const double a = area(face, meta.source_position) + area(face, meta.target_position);
      total += a;
      if (parity[face.idx()]) inverted += a;
    }
    return inverted / total;
  }
};

TU& tu() {
  static TU instance;
  return instance;
}

TEST(TU, EndFramesAreTheTAndTheU) {
  for (auto binding : {BindingKind::kSingle, BindingKind::kDouble, BindingKind::kSmooth}) {
    InterpolationSettings s;
    s.binding = binding;
    auto ev = tu().evaluator(s);
    Positions out(ev.n_vertices());
    ev.evaluate(0, out);
    EXPECT_EQ(out, tu().meta.source_position);
    ev.evaluate(1, out);
    EXPECT_EQ(out, tu().meta.target_position);
  }
}

// The skeleton-guided morph keeps the T's arms thick while they swing into the U's; the linear one
// squashes them (measured: linear keeps 28 % of the ends' mean volume at f = 0.5, skeleton-guided
// about 63 %, the rest lost to the quarter-turn twist the demo's line pairs give each arm, which the
// fitted roll turns rigidly but the coarse T's faces do not follow exactly).
TEST(TU, SkeletonGuidedKeepsVolumeBetterThanLinear) {
  QualityMeter meter(tu().meta.mesh, tu().meta.source_position, tu().meta.target_position);
  const double ends = (meter.measure(tu().meta.source_position, 0).volume + meter.measure(tu().meta.target_position, 1).volume) / 2;
  InterpolationSettings linear;
  linear.method = InterpolationMethod::kLinear;
  auto lin = tu().evaluator(linear), skel = tu().evaluator({});
  Positions a(lin.n_vertices()), b(skel.n_vertices());
  lin.evaluate(0.5, a);
  skel.evaluate(0.5, b);
  const double kept_linear = meter.measure(a, 0.5).volume / ends, kept_skeleton = meter.measure(b, 0.5).volume / ends;
  EXPECT_LT(kept_linear, 0.4);
  EXPECT_GT(kept_skeleton, 0.55);
  EXPECT_GT(kept_skeleton, 1.8 * kept_linear);
}

// Fig 5.9: double binding halves what single binding folds over near the bends at f = 0.5 (measured:
// 2.1 % and 1.0 % of the surface; on this meta-mesh it does not remove it all, most of what remains
// being slivers of the overlay).
TEST(TU, DoubleBindingFoldsLessThanSingle) {
  InterpolationSettings single, twice;
  single.method = twice.method = InterpolationMethod::kSkeleton;
  single.binding = BindingKind::kSingle;
  twice.binding = BindingKind::kDouble;
  single.blend = twice.blend = BlendMode::kNone;
  auto s = tu().evaluator(single), d = tu().evaluator(twice);
  const double folded_single = tu().inverted_share(s, 0.5, 50), folded_double = tu().inverted_share(d, 0.5, 50);
  EXPECT_GT(folded_single, 0.01);
  EXPECT_LT(folded_double, 0.7 * folded_single);
}

// Smooth binding (binding.h) on T-U with the project's blending: fewer triangles flip between
// frames than with double binding, and no edge is stretched as far beyond the blend of its end
// lengths (measured over 10 steps: 650 flips against 1025; greatest deviation 10.0 against 17.2).
TEST(TU, SmoothBindingFlipsAndStretchesLessThanDouble) {
  InterpolationSettings twice, smooth;
  twice.method = smooth.method = InterpolationMethod::kSkeleton;
  twice.binding = BindingKind::kDouble;
  smooth.binding = BindingKind::kSmooth;
  auto d = tu().evaluator(twice), s = tu().evaluator(smooth);
  const auto& meta = tu().meta;
  QualityMeter meter(meta.mesh, meta.source_position, meta.target_position);
  int flips_double = 0, flips_smooth = 0;
  double max_double = 0, max_smooth = 0;
  Positions pd = meta.source_position, ps = pd, out(meta.n_vertices());
  for (int i = 1; i <= 10; ++i) {
    const double f = i / 10.0;
    d.evaluate(f, out);
    const FrameQuality qd = meter.measure(out, f, pd);
    pd = out;
    s.evaluate(f, out);
    const FrameQuality qs = meter.measure(out, f, ps);
    ps = out;
    flips_double += qd.normal_flips;
    flips_smooth += qs.normal_flips;
    max_double = std::max(max_double, qd.max_edge_deviation);
    max_smooth = std::max(max_smooth, qs.max_edge_deviation);
  }
  EXPECT_LT(flips_smooth, 0.7 * flips_double);
  EXPECT_LT(max_smooth, 0.7 * max_double);
}

// 5.4.4 on T-U, whose only boundaries are those of central-T shrinking away between the arms: within
// two edges of a boundary, the blended morph bends edges less, beyond what the T or the U bends
// them, than the morph without blending, at every frame (length-weighted mean excess).
TEST(TU, BlendingBoundsTheCreaseAtTheBoundaries) {
  const auto& meta = tu().meta;
  const auto& mesh = meta.mesh;
  std::vector<int> hops(meta.n_vertices(), 99);
  std::vector<int> queue;
  for (auto v : mesh.vertices()) {
    int first = -1;
    for (auto f : mesh.vf_range(v))
      if (first < 0) first = meta.face_component[f.idx()];
      else if (meta.face_component[f.idx()] != first) hops[v.idx()] = 0;
    if (hops[v.idx()] == 0) queue.push_back(v.idx());
  }
  for (size_t i = 0; i < queue.size(); ++i)
    for (auto w : mesh.vv_range(mesh.vertex_handle(queue[i])))
      if (hops[w.idx()] > hops[queue[i]] + 1) {
        hops[w.idx()] = hops[queue[i]] + 1;
        queue.push_back(w.idx());
      }
  auto bend = [&](const Positions& p, EdgeHandle e) -> std::optional<double> {
    auto h = mesh.halfedge_handle(e, 0);
    auto normal = [&](FaceHandle f) {
      int t[3], k = 0;
      for (auto v : mesh.fv_range(f)) t[k++] = v.idx();
      return Vector3d((p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]));
    };
    const Vector3d a = normal(mesh.face_handle(h)), b = normal(mesh.opposite_face_handle(h));
    if (a.norm() < 1e-12 || b.norm() < 1e-12) return std::nullopt;
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
  };
  auto crease = [&](BlendMode blend) {
    InterpolationSettings s;
    s.method = InterpolationMethod::kSkeleton;
    s.blend = blend;
    auto ev = tu().evaluator(s);
    double worst = 0;
    Positions p(ev.n_vertices());
    for (int i = 1; i < 10; ++i) {
      ev.evaluate(i / 10.0, p);
      double sum = 0, weight = 0;
      for (auto e : mesh.edges()) {
        auto h = mesh.halfedge_handle(e, 0);
        const int a = mesh.from_vertex_handle(h).idx(), b = mesh.to_vertex_handle(h).idx();
        if (hops[a] > 2 || hops[b] > 2) continue;
        const auto now = bend(p, e), b0 = bend(meta.source_position, e), b1 = bend(meta.target_position, e);
        if (!now || !b0 || !b1) continue;  // central-T's triangles lie flat at frame 1
        const double len = (meta.source_position[a] - meta.source_position[b]).norm();
        sum += len * std::max(0.0, *now - std::max(*b0, *b1));
        weight += len;
      }
      if (weight > 0) worst = std::max(worst, sum / weight);
    }
    return worst * 180 / M_PI;
  };
  const double none = crease(BlendMode::kNone), distance = crease(BlendMode::kDistance), topology = crease(BlendMode::kTopology);
  EXPECT_LT(distance, none);
  EXPECT_LT(topology, none);
  EXPECT_LT(distance, 15.0);  // degrees
  std::printf("T-U crease near boundaries (deg): none %.2f, topology %.2f, distance %.2f\n", none, topology, distance);
}

}  // namespace
}  // namespace mm
