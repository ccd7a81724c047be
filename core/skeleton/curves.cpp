#include "core/skeleton/curves.h"

#include <algorithm>
#include <cmath>

#include "core/base/error.h"

namespace mm {

namespace {

// The rotation vector (axis times angle, angle in [0, pi]) of a unit quaternion.
Eigen::Vector3d log_rotation(Eigen::Quaterniond q) {
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v / std::max(q.w(), 1e-300);
  return v * (2.0 * std::atan2(s, q.w()) / s);
}

Eigen::Quaterniond exp_rotation(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-12) {
    Eigen::Quaterniond q(1.0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z());
    return q.normalized();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle));
}

void check_times(const std::vector<double>& times, size_t keys) {
  MM_ASSERT(times.size() == keys, "a curve needs one time per key");
  MM_ASSERT(times.size() >= 2, "a curve needs at least two keys");
  for (size_t i = 1; i < times.size(); ++i) MM_ASSERT(times[i] > times[i - 1], "curve key times must increase");
}

// Non-uniform three-point derivative at an interior key: the slope of the nearer interval weighs more.
template <typename T>
T three_point(const T& slope_before, const T& slope_after, double before, double after) {
  return (after * slope_before + before * slope_after) / (before + after);
}

}  // namespace

Eigen::Quaterniond minimum_rotation(const Eigen::Vector3d& from, const Eigen::Vector3d& to, const Eigen::Vector3d& hint) {
  const double c = from.dot(to);
  if (c > -1.0 + 1e-14) {
    const Eigen::Vector3d axis = from.cross(to);
    Eigen::Quaterniond q(1.0 + c, axis.x(), axis.y(), axis.z());
    return q.normalized();
  }
  Eigen::Vector3d axis = hint - hint.dot(from) * from;
  if (axis.norm() < 1e-9 * std::max(1.0, hint.norm())) {
    int k = 0;
    from.cwiseAbs().minCoeff(&k);
    axis = Eigen::Vector3d::Unit(k) - from[k] * from;
  }
  axis.normalize();
  return Eigen::Quaterniond(0.0, axis.x(), axis.y(), axis.z());
}

Eigen::Quaterniond slerp(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b_in, double u) {
  if (u == 0.0) return a;
  Eigen::Quaterniond b = b_in;
  double d = a.dot(b);
  if (d < 0) {
    b.coeffs() = -b.coeffs();
    d = -d;
  }
  if (u == 1.0) return b;
  if (d > 1.0 - 1e-12) {
    // LERP (thesis 5.3.2) where the rotations are nearly equal.
    Eigen::Quaterniond q;
    q.coeffs() = (1.0 - u) * a.coeffs() + u * b.coeffs();
    return q.normalized();
  }
  const double theta = std::acos(std::min(d, 1.0));
  const double s = std::sin(theta);
  Eigen::Quaterniond q;
  q.coeffs() = (std::sin((1.0 - u) * theta) / s) * a.coeffs() + (std::sin(u * theta) / s) * b.coeffs();
  return q.normalized();
}

std::pair<size_t, double> locate_interval(std::span<const double> times, double t) {
  const size_t n = times.size();
  MM_ASSERT(n >= 2, "locate_interval needs two times");
  if (!(t > times.front())) return {0, 0.0};
  if (t >= times.back()) return {n - 2, 1.0};
  const size_t i = static_cast<size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
  return {i, (t - times[i]) / (times[i + 1] - times[i])};
}

RotationCurve::RotationCurve(std::vector<double> times, std::vector<Eigen::Quaterniond> keys, CurveKind kind)
    : times_(std::move(times)), keys_(std::move(keys)), kind_(kind) {
  check_times(times_, keys_.size());
  for (auto& q : keys_) q.normalize();
  for (size_t i = 1; i < keys_.size(); ++i)
    if (keys_[i - 1].dot(keys_[i]) < 0) keys_[i].coeffs() = -keys_[i].coeffs();
  if (kind_ != CurveKind::kSpline || keys_.size() < 3) return;
  const size_t n = keys_.size();
  // Angular velocity of each interval, in the local frame of either of its keys (the axis of the
  // relative rotation is the same in both).
  std::vector<Eigen::Vector3d> velocity(n - 1);
  for (size_t i = 0; i + 1 < n; ++i)
    velocity[i] = log_rotation(keys_[i].conjugate() * keys_[i + 1]) / (times_[i + 1] - times_[i]);
  std::vector<Eigen::Vector3d> omega(n);
  omega[0] = velocity[0];
  omega[n - 1] = velocity[n - 2];
  for (size_t i = 1; i + 1 < n; ++i)
    omega[i] = three_point(velocity[i - 1], velocity[i], times_[i] - times_[i - 1], times_[i + 1] - times_[i]);
  out_.resize(n - 1);
  in_.resize(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) {
    const double third = (times_[i + 1] - times_[i]) / 3.0;
    out_[i] = keys_[i] * exp_rotation(omega[i] * third);
    in_[i] = keys_[i + 1] * exp_rotation(-omega[i + 1] * third);
  }
}

Eigen::Quaterniond RotationCurve::operator()(double t) const {
  MM_ASSERT(!times_.empty(), "evaluating an empty rotation curve");
  const auto [i, u] = locate_interval(times_, t);
  if (out_.empty()) return slerp(keys_[i], keys_[i + 1], u);
  if (u == 0.0) return keys_[i];
  if (u == 1.0) return keys_[i + 1];
  // De Casteljau on the sphere.
  const Eigen::Quaterniond a = slerp(keys_[i], out_[i], u), b = slerp(out_[i], in_[i], u), c = slerp(in_[i], keys_[i + 1], u);
  return slerp(slerp(a, b, u), slerp(b, c, u), u);
}

VectorCurve::VectorCurve(std::vector<double> times, std::vector<Eigen::Vector3d> keys, CurveKind kind)
    : times_(std::move(times)), keys_(std::move(keys)), kind_(kind) {
  check_times(times_, keys_.size());
  const size_t n = keys_.size();
  if (kind_ != CurveKind::kSpline || n < 3) return;
  std::vector<Eigen::Vector3d> slope(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) slope[i] = (keys_[i + 1] - keys_[i]) / (times_[i + 1] - times_[i]);
  tangents_.resize(n);
  tangents_[0] = slope[0];
  tangents_[n - 1] = slope[n - 2];
  for (size_t i = 1; i + 1 < n; ++i)
    tangents_[i] = three_point(slope[i - 1], slope[i], times_[i] - times_[i - 1], times_[i + 1] - times_[i]);
}

Eigen::Vector3d VectorCurve::operator()(double t) const {
  MM_ASSERT(!times_.empty(), "evaluating an empty vector curve");
  const auto [i, u] = locate_interval(times_, t);
  if (tangents_.empty()) return (1.0 - u) * keys_[i] + u * keys_[i + 1];
  const double d = times_[i + 1] - times_[i];
  const double u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * keys_[i] + (u3 - 2 * u2 + u) * d * tangents_[i] + (-2 * u3 + 3 * u2) * keys_[i + 1] +
         (u3 - u2) * d * tangents_[i + 1];
}

ScalarCurve::ScalarCurve(std::vector<double> times, std::vector<double> keys, CurveKind kind)
    : times_(std::move(times)), keys_(std::move(keys)), kind_(kind) {
  check_times(times_, keys_.size());
  const size_t n = keys_.size();
  if (kind_ != CurveKind::kSpline || n < 3) return;
  std::vector<double> slope(n - 1), h(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) {
    h[i] = times_[i + 1] - times_[i];
    slope[i] = (keys_[i + 1] - keys_[i]) / h[i];
  }
  // Fritsch-Carlson: zero tangent at extrema, weighted harmonic mean elsewhere.
  tangents_.assign(n, 0.0);
  tangents_[0] = slope[0];
  tangents_[n - 1] = slope[n - 2];
  for (size_t i = 1; i + 1 < n; ++i) {
    if (slope[i - 1] * slope[i] <= 0) continue;
    const double w1 = 2 * h[i] + h[i - 1], w2 = h[i] + 2 * h[i - 1];
    tangents_[i] = (w1 + w2) / (w1 / slope[i - 1] + w2 / slope[i]);
  }
}

double ScalarCurve::operator()(double t) const {
  MM_ASSERT(!times_.empty(), "evaluating an empty scalar curve");
  const auto [i, u] = locate_interval(times_, t);
  if (tangents_.empty()) return (1.0 - u) * keys_[i] + u * keys_[i + 1];
  const double d = times_[i + 1] - times_[i];
  const double u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * keys_[i] + (u3 - 2 * u2 + u) * d * tangents_[i] + (-2 * u3 + 3 * u2) * keys_[i + 1] +
         (u3 - u2) * d * tangents_[i + 1];
}

}  // namespace mm
