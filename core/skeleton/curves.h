// Rotations and interpolation curves for the skeleton morph (thesis 5.2 "Bone Parameterization",
// 5.3.2): the minimum rotation that aligns one axis with another, SLERP (with LERP when the two
// rotations are nearly equal), a smooth quaternion spline through keyframes, and the scalar and
// vector splines used for translations and lengths.
//
// Conventions: quaternions are Eigen's (w, x, y, z), unit length, acting on column vectors; keys are
// (time, value) with strictly increasing times. Every curve passes through its keys exactly: at a
// key's time it returns the key's value bit for bit.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <span>
#include <vector>

namespace mm {

// The rotation of smallest angle taking the unit direction `from` to the unit direction `to`
// (thesis 5.2: "quaternions to calculate the minimum rotation for an alignment"). Its axis is
// from x to, so the plane orthogonal to both is left fixed. For opposite directions, where every
// axis orthogonal to `from` is minimal, the axis is the one of `from`'s orthogonal complement
// nearest to `hint` (which need not be unit or orthogonal; the unit axis most orthogonal to `from`
// when `hint` is parallel to it).
Eigen::Quaterniond minimum_rotation(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                    const Eigen::Vector3d& hint = Eigen::Vector3d::UnitZ());

// SLERP from a to b at u in [0, 1] (thesis 5.3.2) along the shorter arc (b is negated when
// a.dot(b) < 0), normalised LERP when the angle between them is below ~1e-6 rad, where SLERP's
// formula loses precision. u = 0 returns a and u = 1 returns b (or -b) exactly.
Eigen::Quaterniond slerp(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double u);

enum class CurveKind {
  kLinear,  // piecewise linear (translations, lengths) / piecewise SLERP (rotations)
  kSpline,  // smooth: Catmull-Rom (vectors), monotone cubic (scalars), quaternion Bezier spline
};

// Piecewise curve of unit quaternions through keys. With two keys both kinds are plain SLERP. The
// spline is C1: a cubic Bezier curve on the sphere per interval, evaluated by De Casteljau with
// SLERP, its inner control points set from the angular velocities of the neighbouring intervals
// (a Catmull-Rom rule in the tangent space, weighted for unequal key spacing). Consecutive keys are
// taken on the same hemisphere, so the curve never takes the long way round between two keys.
class RotationCurve {
 public:
  RotationCurve() = default;
  RotationCurve(std::vector<double> times, std::vector<Eigen::Quaterniond> keys, CurveKind kind);
  Eigen::Quaterniond operator()(double t) const;
  size_t size() const { return times_.size(); }

 private:
  std::vector<double> times_;
  std::vector<Eigen::Quaterniond> keys_;
  std::vector<Eigen::Quaterniond> out_, in_;  // Bezier control points after key i / before key i+1
  CurveKind kind_ = CurveKind::kLinear;
};

// Piecewise curve of 3-vectors through keys: linear, or the non-uniform Catmull-Rom spline
// (cubic Hermite with finite-difference tangents, one-sided at the ends).
class VectorCurve {
 public:
  VectorCurve() = default;
  VectorCurve(std::vector<double> times, std::vector<Eigen::Vector3d> keys, CurveKind kind);
  Eigen::Vector3d operator()(double t) const;

 private:
  std::vector<double> times_;
  std::vector<Eigen::Vector3d> keys_, tangents_;
  CurveKind kind_ = CurveKind::kLinear;
};

// Piecewise curve of scalars through keys: linear, or the monotone cubic Hermite spline of
// Fritsch and Carlson (no overshoot: a length keyed non-negative stays non-negative, a constant
// length stays constant).
class ScalarCurve {
 public:
  ScalarCurve() = default;
  ScalarCurve(std::vector<double> times, std::vector<double> keys, CurveKind kind);
  double operator()(double t) const;

 private:
  std::vector<double> times_, keys_, tangents_;
  CurveKind kind_ = CurveKind::kLinear;
};

// Index i of the interval [times[i], times[i+1]] holding t (clamped to the first and last
// interval) and the local parameter u in [0, 1]. `times` has at least two strictly increasing
// entries.
std::pair<size_t, double> locate_interval(std::span<const double> times, double t);

}  // namespace mm
