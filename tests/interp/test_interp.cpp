// Skeleton-guided interpolation (thesis 5.4), trajectory editing (5.5) and the linear baseline.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>

#include <random>

#include "core/base/error.h"
#include "core/interp/evaluator.h"
#include "core/interp/fit.h"
#include "core/interp/quality.h"
#include "core/project/document.h"
#include "core/interp/stage.h"
#include "core/project/morph.h"
#include "tests/interp/morphs.h"
#include "tests/support.h"

namespace mm {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;
using Positions = std::vector<Vector3d>;

Positions evaluate(FrameEvaluator& ev, double t) {
  Positions out(ev.n_vertices());
  ev.evaluate(t, out);
  return out;
}

double max_distance(const Positions& a, const Positions& b) {
  double d = 0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

std::vector<InterpolationSettings> every_setting() {
  std::vector<InterpolationSettings> all;
  InterpolationSettings linear;
  linear.method = InterpolationMethod::kLinear;
  all.push_back(linear);
  for (auto binding : {BindingKind::kSingle, BindingKind::kDouble, BindingKind::kSmooth})
    for (auto blend : {BlendMode::kNone, BlendMode::kTopology, BlendMode::kDistance}) {
      InterpolationSettings s;
      s.method = InterpolationMethod::kSkeleton;
      s.binding = binding;
      s.blend = blend;
      all.push_back(s);
    }
  return all;
}

// The skeleton-guided method's default settings (the default method is the gradient one).
InterpolationSettings skeleton_method() {
  InterpolationSettings s;
  s.method = InterpolationMethod::kSkeleton;
  return s;
}

// The settings and the gradient method (which has no binding or blending of its own).
std::vector<InterpolationSettings> with_gradient(std::vector<InterpolationSettings> all) {
  InterpolationSettings gradient;
  gradient.method = InterpolationMethod::kGradient;
  all.push_back(gradient);
  return all;
}

std::string name(const InterpolationSettings& s) {
  return cat(method_name(s.method), "/", binding_name(s.binding), "/", blend_name(s.blend));
}

// Issue 7: frames 0 and 1 reproduce the source and the target exactly, with or without keyframes
// and time warps.
TEST(FrameEvaluator, EndFramesAreTheSourceAndTargetExactly) {
  const auto m = test::bent_tube(0.2, M_PI / 2);
  const auto plain = m.morph();
  KeyframeSpec keys;
  keys.bones.push_back(plain.rotate_key(m.skeleton.traversal.anchor, 0.5, Quaterniond(Eigen::AngleAxisd(1, Vector3d::UnitY()))));
  keys.vertices.push_back({0.4, Side::kSource, 100, Vector3d(1, 2, 3)});
  for (auto s : with_gradient(every_setting())) {
    for (bool extras : {false, true}) {
      SCOPED_TRACE(name(s) + (extras ? " with keyframes and warps" : ""));
      if (extras) {
        s.time_warp = {0.5, 0.5, {}};
        s.component_time_warps.push_back({BoneRef{{"top"}, {"top"}}, TimeWarp{1, 0, {}}});
      }
      auto ev = m.evaluator(s, extras ? keys : KeyframeSpec{});
      EXPECT_EQ(evaluate(ev, 0), m.mesh.source_position);
      EXPECT_EQ(evaluate(ev, 1), m.mesh.target_position);
      // No jump next to the ends (the exact copies are not hiding a discontinuity).
      EXPECT_LT(max_distance(evaluate(ev, 1e-7), m.mesh.source_position), 1e-5);
      EXPECT_LT(max_distance(evaluate(ev, 1 - 1e-7), m.mesh.target_position), 1e-5);
    }
  }
}

TEST(FrameEvaluator, LinearIsTheLinearBlend) {
  const auto m = test::bent_tube(0.2, 1.0);
  InterpolationSettings s;
  s.method = InterpolationMethod::kLinear;
  auto ev = m.evaluator(s);
  const auto out = evaluate(ev, 0.3);
  for (size_t v = 0; v < out.size(); ++v)
    EXPECT_EQ(out[v], 0.7 * m.mesh.source_position[v] + 0.3 * m.mesh.target_position[v]);
}

TEST(Binding, PlacementInvertsBindingOnEveryFrame) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  const auto m = test::bent_tube(0.2, M_PI / 2);
  const auto morph = m.morph();
  SkeletonPose pose;
  std::vector<SegmentRow> rows;
  for (double f : {0.0, 0.37, 1.0}) {
    morph.pose(f, pose);
    const int top = m.bone("top");
    const BoneRows bone = bone_rows(pose.bones[top], m.skeleton.bones[top].ratios, rows);
    for (int i = 0; i < 500; ++i) {
      const Vector3d x = pose.bones[top].points[i % pose.bones[top].points.size()] + 0.4 * Vector3d(g(rng), g(rng), g(rng));
      EXPECT_NEAR((place_single(bone, bind_single(bone, x)) - x).norm(), 0, 1e-12);
      EXPECT_NEAR((place_double(bone, bind_double(bone, x)) - x).norm(), 0, 1e-12);
      EXPECT_NEAR((place_smooth(bone, bind_smooth(bone, x)) - x).norm(), 0, 1e-12);
    }
  }
}

// Smooth binding's frame field turns continuously along the bone: the placement of fixed local
// coordinates moves by no more than the ratio step times a bound, across joints too (single
// binding's jumps there by the bend angle), and is the segment's own frame at its middle.
TEST(Binding, SmoothFramesAreContinuousAcrossJoints) {
  const auto m = test::bent_tube(0.2, M_PI / 2);
  const auto morph = m.morph();
  SkeletonPose pose;
  std::vector<SegmentRow> rows;
  morph.pose(1.0, pose);
  const int top = m.bone("top");
  const BoneRows bone = bone_rows(pose.bones[top], m.skeleton.bones[top].ratios, rows);
  ASSERT_GE(bone.count, 3);
  const Vector3d local(0.05, 0.3, -0.2);
  double smooth_jump = 0, single_jump = 0;
  const double step = 1e-6;
  for (int j = 1; j < bone.count; ++j) {
    const double joint = bone.rows[j].start / bone.length;
    auto at = [&](double r, bool smooth) {
      const BindingParameters p{r, local};
      return smooth ? place_smooth(bone, p) : place_single(bone, p);
    };
    smooth_jump = std::max(smooth_jump, (at(joint + step, true) - at(joint - step, true)).norm());
    single_jump = std::max(single_jump, (at(joint + step, false) - at(joint - step, false)).norm());
    const SegmentLocation middle{j, 0.5 * bone.rows[j].length, 0.5};
    EXPECT_LT((smooth_frame(bone, middle) - bone.rows[j].frame).norm(), 1e-12);
  }
  // Within a few steps of bone length (the field turns by at most a bend angle over half a segment).
  EXPECT_LT(smooth_jump, 1e-4);
  EXPECT_GT(single_jump, 1e-2);
}

// Fig 5.11: a mesh morphed into a copy of itself turned by 75 degrees about the vertical axis. The
// skeleton-guided morph turns it (volume kept), the linear one squashes it (cos^2 37.5 = 0.63).
TEST(FrameEvaluator, OrientationExperimentOfFig511) {
  MM_REQUIRE_DEMO_MESHES();
  const Document doc = Document::open(test::asset("cow-triceratops.mmproj"));
  const auto m = test::rotated_copy(doc.model(Side::kSource).decomposition, 75);
  ASSERT_EQ(m.skeleton.bones.size(), 15u);
  QualityMeter meter(m.mesh.mesh, m.mesh.source_position, m.mesh.target_position);
  const double v0 = meter.measure(m.mesh.source_position, 0).volume, v1 = meter.measure(m.mesh.target_position, 1).volume;
  const double ends = (v0 + v1) / 2;
  InterpolationSettings linear;
  linear.method = InterpolationMethod::kLinear;
  auto lin = m.evaluator(linear);
  const double linear_loss = std::abs(meter.measure(evaluate(lin, 0.5), 0.5).volume - ends) / ends;
  EXPECT_GT(linear_loss, 0.3);
  for (auto s : every_setting()) {
    if (s.method == InterpolationMethod::kLinear) continue;
    SCOPED_TRACE(name(s));
    auto ev = m.evaluator(s);
    const auto q = meter.measure(evaluate(ev, 0.5), 0.5);
    const double loss = std::abs(q.volume - ends) / ends;
    EXPECT_LT(loss, 0.10);
    EXPECT_GT(linear_loss / std::max(loss, 1e-12), 5.0);  // the ratio between the two methods
    EXPECT_LT(q.max_edge_deviation, 0.01);                // and it is a rigid turn
  }
}

// Fig 6.15: a keyframe of the meta-skeleton at f = 0.5 turning the anchor (and everything hanging from
// it) is met exactly there, and changes the morph in between; also by the gradient method, which
// turns each component's triangles with its keyed bone and places the frame by the keyed joints.
TEST(FrameEvaluator, SkeletonKeyframeAtHalfIsMetExactly) {
  const auto m = test::bent_tube(0.2, M_PI / 2);
  const int anchor = m.skeleton.traversal.anchor;
  const Quaterniond turn(Eigen::AngleAxisd(2.2, Vector3d::UnitY()));
  KeyframeSpec keys;
  keys.bones.push_back(m.morph().rotate_key(anchor, 0.5, turn));
  for (auto s : with_gradient(every_setting())) {
    if (s.method == InterpolationMethod::kLinear) continue;
    for (CurveKind kind : {CurveKind::kLinear, CurveKind::kSpline}) {
      SCOPED_TRACE(name(s));
      s.rotation = s.translation = kind;
      auto plain = m.evaluator(s), keyed = m.evaluator(s, keys);
      const auto a = evaluate(plain, 0.5), b = evaluate(keyed, 0.5);
      const Vector3d pivot = keyed.pose().bones[anchor].points.front();
      double err = 0;
      for (size_t v = 0; v < a.size(); ++v) err = std::max(err, (b[v] - (pivot + turn * (a[v] - pivot))).norm());
      EXPECT_LT(err, 1e-9);
      EXPECT_GT(max_distance(evaluate(plain, 0.25), evaluate(keyed, 0.25)), 0.3);
    }
  }
}

// The gradient method and a keyframe turning one limb: the top of the bent tube, turned by 60
// degrees about its joint at f = 0.5, turns there nearly rigidly by that much (the solve stitches it
// to the middle, which gives a little), while the bottom stays where it was. A key that moves a bone
// is named in a warning: the gradient method turns the mesh with its bones but does not move it.
TEST(FrameEvaluator, GradientMethodTurnsALimbWithItsKeyframe) {
  const auto m = test::bent_tube(0.2, M_PI / 2);
  const int top = m.bone("top"), bottom = m.bone("bottom");
  const Quaterniond turn(Eigen::AngleAxisd(M_PI / 3, Vector3d::UnitX()));
  KeyframeSpec keys;
  keys.bones.push_back(m.morph().rotate_key(top, 0.5, turn));
  InterpolationSettings s;
  s.method = InterpolationMethod::kGradient;
  auto plain = m.evaluator(s), keyed = m.evaluator(s, keys);
  EXPECT_THAT(keyed.warnings(), testing::Not(testing::Contains(testing::HasSubstr("does not move"))));
  const auto a = evaluate(plain, 0.5), b = evaluate(keyed, 0.5);
  std::vector<Vector3d> pa, pb;
  double bottom_moved = 0;
  for (size_t v = 0; v < a.size(); ++v) {
    if (keyed.blend().home[v] == top) pa.push_back(a[v]), pb.push_back(b[v]);
    if (keyed.blend().home[v] == bottom) bottom_moved = std::max(bottom_moved, (a[v] - b[v]).norm());
  }
  const Similarity fit = best_similarity(pa, pb);
  const double degrees = Eigen::AngleAxisd(fit.rotation).angle() * 180 / M_PI;
  EXPECT_NEAR(degrees, 60, 6);
  double off_rigid = 0;
  for (size_t i = 0; i < pa.size(); ++i)
    off_rigid = std::max(off_rigid, (fit.target_centroid + fit.rotation * (pa[i] - fit.source_centroid) - pb[i]).norm());
  EXPECT_LT(off_rigid, 0.1);     // 0.085 on 2026-12-20, near the joint; the tube is 3 long
  EXPECT_LT(bottom_moved, 0.1);  // and the bottom its place

  KeyframeSpec moved;
  moved.bones.push_back(m.morph().move_key(top, 0.5, Vector3d(0.5, 0, 0)));
  EXPECT_THAT(m.evaluator(s, moved).warnings(), testing::Contains(testing::HasSubstr("does not move")));
}

// The editor's preview of a keyframe being dragged: evaluating with the morph through the new
// keyframe (posed_by) gives the frames of an evaluator made with it, without rebuilding the bindings.
TEST(FrameEvaluator, PosedByAnotherKeyframeIsTheEvaluatorWithIt) {
  const auto m = test::bent_tube(0.2, M_PI / 2);
  const int anchor = m.skeleton.traversal.anchor;
  KeyframeSpec keys;
  keys.bones.push_back(m.morph().rotate_key(anchor, 0.5, Quaterniond(Eigen::AngleAxisd(0.8, Vector3d::UnitY()))));
  for (auto s : with_gradient(every_setting())) {
    if (s.method == InterpolationMethod::kLinear) continue;
    SCOPED_TRACE(name(s));
    auto plain = m.evaluator(s), keyed = m.evaluator(s, keys);
    const SkeletonMorph preview = plain.morph().with_keyframes(keys);
    for (double t : {0.0, 0.3, 0.5, 0.8, 1.0}) {
      Positions a(plain.n_vertices());
      plain.evaluate(t, a, &preview);
      EXPECT_LT(max_distance(a, evaluate(keyed, t)), 1e-9) << t;
    }
    EXPECT_GT(max_distance(evaluate(plain, 0.5), evaluate(keyed, 0.5)), 0.1);
  }
}

// 5.5: an edited vertex position at frame f becomes binding parameters; the morph meets it there and
// leaves every other vertex as it was.
TEST(FrameEvaluator, VertexKeyframeIsMetExactly) {
  const auto m = test::bent_tube(0.2, M_PI / 2);
  int vertex = 0;  // a vertex of the top, in the bend
  while (m.mesh.source_position[vertex].z() < 1.0) ++vertex;
  KeyframeSpec keys;
  keys.vertices.push_back({0.4, Side::kSource, vertex, Vector3d(0.3, -0.2, 1.1)});
  keys.vertices.push_back({0.7, Side::kTarget, vertex, Vector3d(0.1, -0.6, 1.0)});
  for (auto s : with_gradient(every_setting())) {
    SCOPED_TRACE(name(s));
    auto plain = m.evaluator(s), keyed = m.evaluator(s, keys);
    EXPECT_TRUE(keyed.warnings().empty());
    for (const auto& k : keys.vertices) {
      const auto a = evaluate(plain, k.frame), b = evaluate(keyed, k.frame);
      EXPECT_NEAR((b[vertex] - k.position).norm(), 0, 1e-9);
      for (size_t v = 0; v < a.size(); ++v)
        if (static_cast<int>(v) != vertex) ASSERT_EQ(a[v], b[v]) << v;
    }
  }
  KeyframeSpec stale;
  stale.vertices.push_back({0.5, Side::kTarget, 999999, Vector3d::Zero()});
  auto ev = m.evaluator({}, stale);
  ASSERT_EQ(ev.warnings().size(), 1u);
  EXPECT_THAT(ev.warnings()[0], testing::HasSubstr("target vertex 999999"));
}

TEST(TimeWarp, EaseAndCurve) {
  const TimeWarp none;
  EXPECT_TRUE(none.identity());
  EXPECT_EQ(none(0.3), 0.3);
  const TimeWarp ease{1, 1, {}};
  EXPECT_EQ(ease(0), 0);
  EXPECT_EQ(ease(1), 1);
  EXPECT_NEAR(ease(0.5), 0.5, 1e-15);
  EXPECT_LT(ease(0.1), 0.1);  // starts slowly
  double last = 0;
  for (int i = 1; i <= 100; ++i) {
    EXPECT_GE(ease(i / 100.0), last);
    last = ease(i / 100.0);
  }
  const TimeWarp curve{0, 0, {{0, 0}, {0.5, 0.8}, {1, 1}}};
  EXPECT_NEAR(curve(0.5), 0.8, 1e-15);
  EXPECT_THROW(check_time_warp({0, 0, {{0, 0}, {1, 0.9}}}), Error);
  EXPECT_THROW(check_time_warp({1.5, 0, {}}), Error);
  EXPECT_THROW(check_time_warp({0, 0, {{0, 0}, {0.5, 0.2}, {0.5, 0.3}, {1, 1}}}), Error);
}

TEST(FrameEvaluator, TimeWarpsReparameteriseTheMorph) {
  const auto m = test::bent_tube(0.2, M_PI / 2);
  InterpolationSettings s = skeleton_method();
  auto plain = m.evaluator(s);
  s.time_warp = {0.8, 0.3, {}};
  auto warped = m.evaluator(s);
  for (double t : {0.2, 0.5, 0.9}) EXPECT_EQ(evaluate(warped, t), evaluate(plain, s.time_warp(t)));
  // A warp on the top alone leaves the bottom (away from its boundary) as it was.
  InterpolationSettings c = skeleton_method();
  c.component_time_warps.push_back({BoneRef{{"top"}, {"top"}}, TimeWarp{1, 0, {}}});
  auto per = m.evaluator(c);
  const auto a = evaluate(plain, 0.4), b = evaluate(per, 0.4);
  double bottom = 0, top = 0;
  for (size_t v = 0; v < a.size(); ++v) {
    const double z = m.mesh.source_position[v].z();
    if (z < -0.8) bottom = std::max(bottom, (a[v] - b[v]).norm());
    if (z > 0.8) top = std::max(top, (a[v] - b[v]).norm());
  }
  EXPECT_EQ(bottom, 0);
  EXPECT_GT(top, 0.05);
}

// Triangles turned over at frame f: an odd number of normal flips between consecutive frames on the
// way from frame 0 (so a triangle that only turns with its component does not count).
int inverted_at(FrameEvaluator& ev, const MetaMesh& mesh, double f, int steps) {
  Positions prev = mesh.source_position, cur(mesh.n_vertices());
  std::vector<int> parity(mesh.n_faces(), 0);
  for (int i = 1; i <= steps; ++i) {
    ev.evaluate(f * i / steps, cur);
    for (auto face : mesh.mesh.faces()) {
      int t[3], k = 0;
      for (auto v : mesh.mesh.fv_range(face)) t[k++] = v.idx();
      const Vector3d a = (prev[t[1]] - prev[t[0]]).cross(prev[t[2]] - prev[t[0]]);
      const Vector3d b = (cur[t[1]] - cur[t[0]]).cross(cur[t[2]] - cur[t[0]]);
      if (a.dot(b) < 0) parity[face.idx()] ^= 1;
    }
    prev = cur;
  }
  return std::accumulate(parity.begin(), parity.end(), 0);
}

// Fig 5.9 on a tube bent by a quarter turn whose top's vertices also slide along the bone (Fig 5.8),
// as right-T's do into right-U (the T-U version is below): single binding folds triangles over at the
// bends of the meta-bone at f = 0.5, double binding does not, and over the whole morph it flips far
// fewer triangles.
TEST(FrameEvaluator, DoubleBindingRemovesTheFoldOverOfSingleBinding) {
  const auto m = test::bent_tube(0.15, M_PI / 2, 0.5, 1.0, 1.5);
  ASSERT_GE(m.skeleton.bones[m.bone("top")].segments(), 3u);
  InterpolationSettings single = skeleton_method(), twice = skeleton_method();  // binding alone: no blending
  single.binding = BindingKind::kSingle;
  twice.binding = BindingKind::kDouble;
  single.blend = twice.blend = BlendMode::kNone;
  auto s = m.evaluator(single), d = m.evaluator(twice);
  EXPECT_GT(inverted_at(s, m.mesh, 0.5, 50), 0);
  EXPECT_EQ(inverted_at(d, m.mesh, 0.5, 50), 0);
  QualityMeter meter(m.mesh.mesh, m.mesh.source_position, m.mesh.target_position);
  int flips_single = 0, flips_double = 0;
  Positions ps = m.mesh.source_position, pd = ps;
  for (int i = 1; i <= 100; ++i) {
    const auto a = evaluate(s, i / 100.0), b = evaluate(d, i / 100.0);
    flips_single += meter.measure(a, i / 100.0, ps).normal_flips;
    flips_double += meter.measure(b, i / 100.0, pd).normal_flips;
    ps = a;
    pd = b;
  }
  EXPECT_LT(4 * flips_double, flips_single);
  // Smooth binding: no fold either, and no more flips than double binding.
  InterpolationSettings smooth = twice;
  smooth.binding = BindingKind::kSmooth;
  auto sm = m.evaluator(smooth);
  EXPECT_EQ(inverted_at(sm, m.mesh, 0.5, 50), 0);
  int flips_smooth = 0;
  Positions pm = m.mesh.source_position;
  for (int i = 1; i <= 100; ++i) {
    const auto c = evaluate(sm, i / 100.0);
    flips_smooth += meter.measure(c, i / 100.0, pm).normal_flips;
    pm = c;
  }
  EXPECT_LE(flips_smooth, flips_double);
  // Without sliding, the bone follows the bend closely enough that no vertex crosses a joint: no
  // fold with either binding.
  const auto plain = test::bent_tube(0.2, M_PI / 2);
  auto ps1 = plain.evaluator(single), pd1 = plain.evaluator(twice);
  EXPECT_EQ(inverted_at(ps1, plain.mesh, 0.5, 50), 0);
  EXPECT_EQ(inverted_at(pd1, plain.mesh, 0.5, 50), 0);
}

double bend_angle(const TriMesh& mesh, const Positions& p, EdgeHandle e) {
  auto h = mesh.halfedge_handle(e, 0);
  auto normal = [&](FaceHandle f) {
    int t[3], k = 0;
    for (auto v : mesh.fv_range(f)) t[k++] = v.idx();
    return Vector3d((p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).normalized());
  };
  return std::acos(std::clamp(normal(mesh.face_handle(h)).dot(normal(mesh.opposite_face_handle(h))), -1.0, 1.0));
}

// 5.4.4: across component boundaries the blended morph bends no edge (much) more than the source or
// the target does; without blending the boundary creases.
TEST(FrameEvaluator, BoundaryBlendingLeavesNoCrease) {
  const auto m = test::bent_tube(0.15, M_PI / 2, 0.3, 0.4, 1.0, 60, 16);
  auto worst_excess = [&](BlendMode blend) {
    InterpolationSettings s = skeleton_method();
    s.blend = blend;
    auto ev = m.evaluator(s);
    double worst = 0;
    for (int i = 1; i < 20; ++i) {
      const auto p = evaluate(ev, i / 20.0);
      for (auto e : m.mesh.mesh.edges()) {
        const double z = m.mesh.source_position[m.mesh.mesh.from_vertex_handle(m.mesh.mesh.halfedge_handle(e, 0)).idx()].z();
        if (std::abs(std::abs(z) - 0.5) > 0.2) continue;  // edges near the two boundaries
        const double excess = bend_angle(m.mesh.mesh, p, e) -
                              std::max(bend_angle(m.mesh.mesh, m.mesh.source_position, e), bend_angle(m.mesh.mesh, m.mesh.target_position, e));
        worst = std::max(worst, excess);
      }
    }
    return worst * 180 / M_PI;
  };
  const double none = worst_excess(BlendMode::kNone), topology = worst_excess(BlendMode::kTopology),
               distance = worst_excess(BlendMode::kDistance);
  EXPECT_LT(topology, 5.0);
  EXPECT_LT(distance, 5.0);
  EXPECT_LT(topology, none);
  EXPECT_LT(distance, none);
}

TEST(FrameEvaluator, ThreadsDoNotChangeTheResult) {
  const auto m = test::bent_tube(0.2, M_PI / 2);
  for (auto s : every_setting()) {
    auto one = m.evaluator(s, {}, 1), two = m.evaluator(s, {}, 2);
    EXPECT_EQ(evaluate(one, 0.37), evaluate(two, 0.37)) << name(s);
  }
}

TEST(FrameEvaluator, RefusesMismatchedInput) {
  auto m = test::bent_tube(0.2, 1.0);
  auto bad = m.mesh;
  bad.face_component[0] = 17;
  EXPECT_THAT([&] { FrameEvaluator(bad, m.morph(), {}); }, testing::ThrowsMessage<Error>(testing::HasSubstr("meta-component 17")));
  bad = m.mesh;
  bad.target_position.pop_back();
  EXPECT_THROW(FrameEvaluator(bad, m.morph(), {}), Error);
  auto ev = m.evaluator({});
  Positions small(3);
  EXPECT_THROW(ev.evaluate(0.5, small), Error);
}

TEST(BlendWeights, BoundaryVerticesAreHalfAndWeightsGrowInward) {
  const auto m = test::bent_tube(0.2, 1.0, 0.5, 1.0, 1.0, 30, 16);
  const auto w = blend_weights(m.mesh, BlendMode::kTopology, 3, 0.25);
  for (size_t v = 0; v < m.mesh.n_vertices(); ++v) {
    const double z = m.mesh.source_position[v].z();
    if (std::abs(z - 0.5) < 1e-9) {
      EXPECT_EQ(w.weight(v, 0.3), 0.5);
      EXPECT_GE(w.partner[v], 0);
    }
    if (std::abs(z - 0.6) < 1e-9) EXPECT_NEAR(w.weight(v, 0.3), 0.5 + 0.5 / 3, 1e-12);  // one edge in
    if (std::abs(z - 1.0) < 1e-9) EXPECT_EQ(w.partner[v], -1);                          // far from boundaries
  }
  const auto d = blend_weights(m.mesh, BlendMode::kDistance, 3, 0.25);
  for (size_t v = 0; v < m.mesh.n_vertices(); ++v)
    if (d.partner[v] >= 0) {
      EXPECT_GE(d.weight(v, 0.5), 0.5);
      EXPECT_LT(d.weight(v, 0.5), 1.0);
    }
}

TEST(Quality, FiguresOfKnownShapes) {
  const auto m = test::bent_tube(0.2, 1.0, 0.5, 1.0, 1.0, 30, 16);
  QualityMeter meter(m.mesh.mesh, m.mesh.source_position, m.mesh.source_position);
  const auto q = meter.measure(m.mesh.source_position, 0.5);
  const double n = 16;
  EXPECT_NEAR(q.volume, 0.5 * n * std::sin(2 * M_PI / n) * 0.04 * 3, 1e-9);  // the inscribed prism
  EXPECT_EQ(q.mean_edge_deviation, 0);
  Positions scaled = m.mesh.source_position;
  for (auto& p : scaled) p *= 2;
  const auto s = meter.measure(scaled, 0.5);
  EXPECT_NEAR(s.volume, 8 * q.volume, 1e-9);
  EXPECT_NEAR(s.area, 4 * q.area, 1e-9);
  EXPECT_NEAR(s.mean_edge_deviation, 1, 1e-12);
  EXPECT_NEAR(s.max_edge_deviation, 1, 1e-12);
  // Mirrored in x, a triangle turns over unless its normal is mostly along x.
  Positions mirrored = m.mesh.source_position;
  for (auto& p : mirrored) p.x() = -p.x();
  int expected = 0;
  for (auto f : m.mesh.mesh.faces()) {
    const Vector3d nf = face_normal(m.mesh.mesh, f);
    expected += nf.x() * nf.x() < nf.y() * nf.y() + nf.z() * nf.z();  // mirrored normal: (x, -y, -z)
  }
  EXPECT_GT(expected, 0);
  EXPECT_EQ(meter.measure(mirrored, 0.5, m.mesh.source_position).normal_flips, expected);
  EXPECT_EQ(meter.measure(scaled, 0.5, m.mesh.source_position).normal_flips, 0);
}

// Issue 17: a frame that goes wrong names the meta-component where it does. On the tube (bottom,
// middle, top), one vertex of the side well inside each component is pushed along the tube past
// the next ring (the triangles between turn over: they face away from both ends), then only slid a
// little (no fold, but its edges stray from their lengths): each time the meter names that vertex's
// component.
TEST(Quality, NamesTheComponentWhereTheFrameGoesWrong) {
  const auto m = test::bent_tube(0.2, 1.0, 0.5, 1.0, 1.0, 30, 16);
  const TriMesh& mesh = m.mesh.mesh;
  const auto& labels = m.mesh.face_component;
  const Positions& source = m.mesh.source_position;
  ASSERT_EQ(labels.size(), mesh.n_faces());
  const QualityMeter meter(mesh, source, source, labels);
  EXPECT_EQ(QualityMeter(mesh, source, source).measure(source, 0.5).worst_component, -1);  // no labels
  std::set<int> seen;
  for (auto v : mesh.vertices()) {
    // A vertex of the side (not a cap) whose neighbours' rings are all of one component.
    const Vector3d p = source[v.idx()];
    if (Vector3d(p.x(), p.y(), 0).norm() < 0.1) continue;
    std::set<int> around;
    for (auto w : mesh.vv_range(v))
      for (auto f : mesh.vf_range(w)) around.insert(labels[f.idx()]);
    if (around.size() != 1 || seen.count(*around.begin())) continue;
    const int label = *around.begin();
    seen.insert(label);
    Positions dented = source;
    dented[v.idx()] = p + Vector3d(0, 0, 0.25);  // rings are 0.1 apart
    const FrameQuality d = meter.measure(dented, 0.5);
    EXPECT_GT(d.flipped + d.folds, 0) << "component " << label;
    EXPECT_EQ(d.worst_component, label);
    Positions slid = source;
    slid[v.idx()] = p + Vector3d(0, 0, 0.04);
    const FrameQuality s = meter.measure(slid, 0.5);
    EXPECT_EQ(s.flipped + s.folds, 0) << "component " << label;
    EXPECT_EQ(s.worst_component, label);
  }
  EXPECT_EQ(seen.size(), 3u) << "bottom, middle and top";
  EXPECT_THROW(QualityMeter(mesh, source, source, std::vector<int>(3, 0)), Error);
}

// Issue 17, item 1: a meta-bone that turns by more than 120 degrees between the ends is named in
// the morph's warnings (the shorter way round may swing it through the body); 90 degrees is not.
TEST(SkeletonMorph, ATurnOfMoreThan120DegreesIsNamed) {
  for (const double degrees : {90.0, 150.0}) {
    const auto m = test::rotated_copy(test::tube(20, 16, 0.4, 2.0), degrees);
    std::vector<std::string> turns;
    const SkeletonMorph morph = m.morph();
    for (const auto& w : morph.warnings())
      if (w.find(" turns by ") != std::string::npos) turns.push_back(w);
    if (degrees < kLargeTurnDegrees) {
      EXPECT_TRUE(turns.empty()) << turns.front();
    } else {
      ASSERT_FALSE(turns.empty());
      EXPECT_NE(turns.front().find(" turns by 150 degrees between the source and the target"), std::string::npos)
          << turns.front();
      EXPECT_NE(turns.front().find("meta-bone "), std::string::npos);
    }
    // The gradient method names the components that turn as a whole (their best rotation).
    InterpolationSettings gradient;
    gradient.method = InterpolationMethod::kGradient;
    int whole = 0;
    const FrameEvaluator evaluator = m.evaluator(gradient);
    for (const auto& w : evaluator.warnings())
      if (w.find(" turns as a whole by 150 degrees") != std::string::npos) ++whole;
    EXPECT_EQ(whole, degrees < kLargeTurnDegrees ? 0 : 3) << "the tube's three components";
  }
}

// Issue 21, item 5: with the meta-mesh, a null-bone sits where the meta-mesh carries its component
// on the null side. cow-triceratops: the cow's horns and teats have no counterpart (merged into the
// head's and body's pairs by the local stage). From the head bones alone, which point 100 degrees
// apart, the horns' null-bones were put below the triceratops's beak and floated in front of the
// head mid-morph; now each sits among the images of its component's own vertices.
TEST(NullBones, SitWhereTheMetaMeshCarriesTheirComponent) {
  MM_REQUIRE_DEMO_MESHES();
  const Document doc = Document::open(test::asset("cow-triceratops.mmproj"));
  const MorphStage stage = compute_morph(doc);
  const MetaMesh& meta = stage.result.meta;
  MetaSkeleton skeleton = meta_skeleton(doc, stage.global, interpolation_spec(doc).skeleton);
  const MetaSkeleton before = skeleton;
  place_null_bones(skeleton, meta, doc, stage.global);
  const Decomposition& cow = doc.model(Side::kSource).decomposition;
  int null_bones = 0;
  for (size_t b = 0; b < skeleton.bones.size(); ++b) {
    const MetaBone& mb = skeleton.bones[b];
    EXPECT_EQ(mb.bones[0].points, before.bones[b].bones[0].points) << "the cow has every component";
    if (!mb.null[1]) {
      EXPECT_EQ(mb.bones[1].points, before.bones[b].bones[1].points) << "only null-bones move";
      continue;
    }
    ++null_bones;
    const auto& points = mb.bones[1].points;
    for (const auto& q : points) EXPECT_EQ(q, points[0]) << "a null-bone has zero length";
    // The images on the triceratops of the cow component's vertices: the bone is within their spread.
    const auto& components = stage.global.common.nodes[mb.node].source;
    std::vector<Vector3d> images;
    for (size_t v = 0; v < meta.n_vertices(); ++v) {
      const int o = meta.source_vertex[v];
      if (o < 0) continue;
      for (auto f : cow.mesh().vf_range(cow.mesh().vertex_handle(o)))
        if (std::find(components.begin(), components.end(), cow.face_labels()[f.idx()]) != components.end()) {
          images.push_back(meta.target_position[v]);
          break;
        }
    }
    ASSERT_FALSE(images.empty()) << describe(mb.ref);
    double spread = 0, near_now = 1e300, near_before = 1e300;
    for (const auto& p : images) {
      spread = std::max(spread, (p - images[0]).norm());
      near_now = std::min(near_now, (p - points[0]).norm());
      near_before = std::min(near_before, (p - before.bones[b].bones[1].points[0]).norm());
    }
    EXPECT_LE(near_now, spread + 1e-9) << describe(mb.ref);
    if (describe(mb.ref).find("horn") != std::string::npos)
      EXPECT_GT(near_before, 2 * near_now + 0.5) << describe(mb.ref) << ": " << near_before << " -> " << near_now;
  }
  EXPECT_EQ(null_bones, 6) << "four teats and two horns";
}

TEST(InterpolationSettings, RoundTripAndErrors) {
  InterpolationSettings s;
  s.method = InterpolationMethod::kLinear;
  s.binding = BindingKind::kSingle;
  s.blend = BlendMode::kDistance;
  s.blend_hops = 5;
  s.blend_distance = 0.4;
  s.translation = CurveKind::kSpline;
  s.time_warp = {0, 0, {{0, 0}, {0.3, 0.5}, {1, 1}}};
  s.component_time_warps.push_back({BoneRef{{"a"}, {"b"}}, TimeWarp{0.5, 0, {}}});
  EXPECT_EQ(interpolation_settings_from_json(interpolation_settings_to_json(s), "x"), s);
  s.binding = BindingKind::kSmooth;
  EXPECT_EQ(interpolation_settings_to_json(s)["binding"], "smooth");
  EXPECT_EQ(interpolation_settings_from_json(interpolation_settings_to_json(s), "x"), s);
  EXPECT_TRUE(interpolation_settings_to_json({}).is_null());
  auto error = [](const char* text) {
    try {
      interpolation_settings_from_json(nlohmann::json::parse(text), "p.mmproj");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error(R"({"binding": "triple"})"), testing::HasSubstr("p.mmproj: interpolation.binding: unknown value `triple`"));
  EXPECT_THAT(error(R"({"kind": "linear"})"), testing::HasSubstr("unknown key `kind`"));
  EXPECT_THAT(error(R"({"time_warp": {"curve": [[0, 0], [1, 0.5]]}})"), testing::HasSubstr("interpolation.time_warp"));
  EXPECT_THAT(error(R"({"blend_hops": 0})"), testing::HasSubstr("blend_hops"));
}

}  // namespace
}  // namespace mm
