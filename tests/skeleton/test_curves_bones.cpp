// Rotations, interpolation curves and bone geometry (thesis 5.2, 5.3.2).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "core/base/error.h"
#include "core/skeleton/bone.h"
#include "core/skeleton/curves.h"

namespace mm {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

double angle_between(const Quaterniond& a, const Quaterniond& b) { return a.angularDistance(b); }

TEST(MinimumRotation, AlignsAndKeepsTheCommonNormal) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (int i = 0; i < 200; ++i) {
    SCOPED_TRACE(i);
    const Vector3d a = Vector3d(g(rng), g(rng), g(rng)).normalized(), b = Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Quaterniond q = minimum_rotation(a, b);
    EXPECT_NEAR((q * a - b).norm(), 0, 1e-12);
    const Vector3d n = a.cross(b).normalized();
    EXPECT_NEAR((q * n - n).norm(), 0, 1e-12);  // the axis is a x b: no twist
    EXPECT_NEAR(q.angularDistance(Quaterniond::Identity()), std::acos(std::clamp(a.dot(b), -1.0, 1.0)), 1e-9);
  }
}

TEST(MinimumRotation, OppositeDirectionsTurnAboutTheHint) {
  const Quaterniond q = minimum_rotation(Vector3d::UnitX(), -Vector3d::UnitX(), Vector3d::UnitZ());
  EXPECT_NEAR((q * Vector3d::UnitX() + Vector3d::UnitX()).norm(), 0, 1e-15);
  EXPECT_NEAR((q * Vector3d::UnitZ() - Vector3d::UnitZ()).norm(), 0, 1e-15);
  // A hint parallel to the direction falls back to an orthogonal axis.
  const Quaterniond r = minimum_rotation(Vector3d::UnitX(), -Vector3d::UnitX(), Vector3d::UnitX());
  EXPECT_NEAR((r * Vector3d::UnitX() + Vector3d::UnitX()).norm(), 0, 1e-15);
}

TEST(Slerp, EndsExactlyAndHalvesTheAngle) {
  const Quaterniond a(Eigen::AngleAxisd(0.3, Vector3d::UnitY())), b(Eigen::AngleAxisd(2.0, Vector3d(1, 1, 0).normalized()));
  EXPECT_EQ(slerp(a, b, 0).coeffs(), a.coeffs());
  EXPECT_EQ(slerp(a, b, 1).coeffs(), b.coeffs());
  const Quaterniond m = slerp(a, b, 0.5);
  EXPECT_NEAR(angle_between(a, m), angle_between(m, b), 1e-12);
  EXPECT_NEAR(angle_between(a, m) * 2, angle_between(a, b), 1e-12);
  // The shorter arc: b and -b give the same rotations.
  Quaterniond nb = b;
  nb.coeffs() = -nb.coeffs();
  EXPECT_NEAR(angle_between(slerp(a, nb, 0.3), slerp(a, b, 0.3)), 0, 1e-12);
  // Nearly equal rotations (LERP) stay unit and between them.
  const Quaterniond c(Eigen::AngleAxisd(1e-9, Vector3d::UnitZ()));
  EXPECT_NEAR(slerp(Quaterniond::Identity(), c, 0.5).norm(), 1, 1e-15);
}

TEST(RotationCurve, PassesThroughItsKeysAndIsSmooth) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  for (CurveKind kind : {CurveKind::kLinear, CurveKind::kSpline}) {
    std::vector<double> t{0, 0.2, 0.55, 1};
    std::vector<Quaterniond> q;
    for (int i = 0; i < 4; ++i) q.push_back(Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized());
    const RotationCurve c(t, q, kind);
    for (size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(angle_between(c(t[i]), q[i]), 0, 1e-15);
    if (kind == CurveKind::kSpline) {
      // C1 at the inner keys: one-sided angular velocities agree.
      for (size_t i = 1; i + 1 < t.size(); ++i) {
        const double h = 1e-6;
        const Quaterniond before = c(t[i] - h), at = c(t[i]), after = c(t[i] + h);
        const Vector3d w1 = Eigen::AngleAxisd(before.conjugate() * at).axis() * Eigen::AngleAxisd(before.conjugate() * at).angle() / h;
        const Vector3d w2 = Eigen::AngleAxisd(at.conjugate() * after).axis() * Eigen::AngleAxisd(at.conjugate() * after).angle() / h;
        EXPECT_NEAR((w1 - w2).norm(), 0, 1e-3 * std::max(1.0, w1.norm()));
      }
    }
  }
  // Two keys: the spline is SLERP.
  const Quaterniond a = Quaterniond::Identity(), b(Eigen::AngleAxisd(1.2, Vector3d::UnitX()));
  const RotationCurve two({0, 1}, {a, b}, CurveKind::kSpline);
  for (double u : {0.1, 0.5, 0.9}) EXPECT_NEAR(angle_between(two(u), slerp(a, b, u)), 0, 1e-15);
}

TEST(ScalarCurve, MonotoneSplineNeitherOvershootsNorDrifts) {
  const ScalarCurve grow({0, 0.5, 0.6, 1}, {0, 0, 2, 2}, CurveKind::kSpline);
  for (int i = 0; i <= 100; ++i) {
    const double v = grow(i / 100.0);
    EXPECT_GE(v, 0);
    EXPECT_LE(v, 2);
  }
  EXPECT_EQ(grow(0.5), 0);
  EXPECT_EQ(grow(0.6), 2);
  const ScalarCurve constant({0, 0.3, 1}, {1.5, 1.5, 1.5}, CurveKind::kSpline);
  for (int i = 0; i <= 100; ++i) EXPECT_NEAR(constant(i / 100.0), 1.5, 1e-15);
}

TEST(VectorCurve, CatmullRomThroughKeysLinearWithTwo) {
  const std::vector<Vector3d> k{{0, 0, 0}, {1, 2, 0}, {3, 0, 1}};
  const VectorCurve s({0, 0.4, 1}, k, CurveKind::kSpline);
  EXPECT_EQ(s(0), k[0]);
  EXPECT_EQ(s(0.4), k[1]);
  EXPECT_EQ(s(1), k[2]);
  const VectorCurve l({0, 1}, {k[0], k[2]}, CurveKind::kSpline);
  EXPECT_NEAR((l(0.25) - 0.25 * k[2]).norm(), 0, 1e-15);
}

TEST(Bone, RatiosPointsAndNearestPoints) {
  Bone b{{{0, 0, 0}, {1, 0, 0}, {1, 3, 0}}};
  EXPECT_DOUBLE_EQ(b.length(), 4);
  EXPECT_THAT(b.ratios(), testing::ElementsAre(0, 0.25, 1));
  EXPECT_NEAR((b.point_at(0.5) - Vector3d(1, 1, 0)).norm(), 0, 1e-15);
  const auto n = nearest_skeletal_point(b, {2, 2, 0});
  EXPECT_EQ(n.segment, 1u);
  EXPECT_NEAR(n.distance, 2, 1e-15);
  EXPECT_NEAR(n.ratio, 0.75, 1e-15);
  EXPECT_NEAR(n.fraction, 2.0 / 3, 1e-15);
  // A bone of zero length has uniform ratios.
  Bone null{{{1, 1, 1}, {1, 1, 1}, {1, 1, 1}}};
  EXPECT_THAT(null.ratios(), testing::ElementsAre(0, 0.5, 1));
}

TEST(Bone, EditsAndTheirErrors) {
  const Bone b{{{0, 0, 0}, {1, 0, 0}}};
  Bone e = apply_bone_edit(b, InsertSkeletalVertex{1, {0.5, 1, 0}});
  EXPECT_EQ(e.points.size(), 3u);
  EXPECT_EQ(e.points[1], Vector3d(0.5, 1, 0));
  e = apply_bone_edit(e, MoveSkeletalVertex{2, {2, 0, 0}});
  EXPECT_EQ(e.points[2], Vector3d(2, 0, 0));
  e = apply_bone_edit(e, ReverseBone{});
  EXPECT_EQ(e.points.front(), Vector3d(2, 0, 0));
  e = apply_bone_edit(e, DeleteSkeletalVertex{1});
  EXPECT_EQ(e.points.size(), 2u);
  EXPECT_THROW(apply_bone_edit(e, DeleteSkeletalVertex{0}), Error);  // keeps two vertices
  try {
    apply_bone_edit(e, MoveSkeletalVertex{5, {0, 0, 0}});
    FAIL();
  } catch (const Error& err) {
    EXPECT_THAT(err.what(), testing::HasSubstr("vertices 0 to 1"));
  }
  EXPECT_THROW(apply_bone_edit(e, InsertSkeletalVertex{0, {NAN, 0, 0}}), Error);
  EXPECT_THROW(apply_bone_edit(e, SetBone{{{0, 0, 0}}}), Error);
}

}  // namespace
}  // namespace mm
