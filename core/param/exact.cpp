#include "core/param/exact.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "core/base/error.h"

namespace mm::exact {

Point snap(double x, double y) {
  MM_ASSERT(std::isfinite(x) && std::isfinite(y) && std::abs(x) <= 1.0 + 1e-9 && std::abs(y) <= 1.0 + 1e-9,
            "map coordinate outside the unit disk: ", x, " ", y);
  const double scale = std::ldexp(1.0, kGridBits);
  return {static_cast<int64_t>(std::llround(x * scale)), static_cast<int64_t>(std::llround(y * scale))};
}

Int256::Int256(i128 v) {
  const auto u = static_cast<unsigned __int128>(v);
  limb_[0] = static_cast<uint64_t>(u);
  limb_[1] = static_cast<uint64_t>(u >> 64);
  const uint64_t fill = v < 0 ? ~uint64_t{0} : 0;
  limb_[2] = limb_[3] = fill;
}

Int256 Int256::product(i128 a, i128 b) {
  const bool negative = (a < 0) != (b < 0);
  const auto ua = static_cast<unsigned __int128>(a < 0 ? -a : a), ub = static_cast<unsigned __int128>(b < 0 ? -b : b);
  const uint64_t a0 = static_cast<uint64_t>(ua), a1 = static_cast<uint64_t>(ua >> 64);
  const uint64_t b0 = static_cast<uint64_t>(ub), b1 = static_cast<uint64_t>(ub >> 64);
  // Schoolbook multiplication of two 128-bit magnitudes into 256 bits.
  std::array<uint64_t, 4> r{};
  auto add_at = [&](int i, unsigned __int128 v) {
    for (; i < 4 && v != 0; ++i) {
      const unsigned __int128 s = static_cast<unsigned __int128>(r[i]) + static_cast<uint64_t>(v);
      r[i] = static_cast<uint64_t>(s);
      v = (v >> 64) + (s >> 64);
    }
  };
  add_at(0, static_cast<unsigned __int128>(a0) * b0);
  add_at(1, static_cast<unsigned __int128>(a0) * b1);
  add_at(1, static_cast<unsigned __int128>(a1) * b0);
  add_at(2, static_cast<unsigned __int128>(a1) * b1);
  Int256 out;
  out.limb_ = r;
  return negative ? -out : out;
}

Int256 Int256::operator+(const Int256& o) const {
  Int256 out;
  unsigned __int128 carry = 0;
  for (int i = 0; i < 4; ++i) {
    const unsigned __int128 s = static_cast<unsigned __int128>(limb_[i]) + o.limb_[i] + carry;
    out.limb_[i] = static_cast<uint64_t>(s);
    carry = s >> 64;
  }
  return out;
}

Int256 Int256::operator-() const {
  Int256 out;
  for (int i = 0; i < 4; ++i) out.limb_[i] = ~limb_[i];
  return out + Int256(1);
}

int Int256::sign() const {
  if (limb_[3] >> 63) return -1;
  return (limb_[0] | limb_[1] | limb_[2] | limb_[3]) ? 1 : 0;
}

int compare(const Fraction& a, const Fraction& b) {
  MM_ASSERT(a.den > 0 && b.den > 0, "fraction with non-positive denominator");
  return (Int256::product(a.num, b.den) - Int256::product(b.num, a.den)).sign();
}

Contact classify(const Point& p, const Point& q, const Point& r, const Point& s) {
  const int o1 = sign(orient(p, q, r)), o2 = sign(orient(p, q, s));
  const int o3 = sign(orient(r, s, p)), o4 = sign(orient(r, s, q));
  if (o1 == 0 && o2 == 0) {
    // Collinear: compare the intervals along the dominant axis.
    const bool use_x = std::abs(q.x - p.x) + std::abs(s.x - r.x) >= std::abs(q.y - p.y) + std::abs(s.y - r.y);
    auto key = [&](const Point& a) { return use_x ? a.x : a.y; };
    const int64_t lo = std::max(std::min(key(p), key(q)), std::min(key(r), key(s)));
    const int64_t hi = std::min(std::max(key(p), key(q)), std::max(key(r), key(s)));
    if (lo > hi) return Contact::kNone;
    return lo == hi ? Contact::kTouch : Contact::kOverlap;
  }
  if (o1 * o2 > 0 || o3 * o4 > 0) return Contact::kNone;
  if (o1 != 0 && o2 != 0 && o3 != 0 && o4 != 0) return Contact::kCross;
  return Contact::kTouch;
}

Fraction crossing_parameter(const Point& p, const Point& q, const Point& r, const Point& s) {
  const i128 a = orient(r, s, p), b = orient(r, s, q);
  Fraction t{a, a - b};
  MM_ASSERT(t.den != 0, "crossing parameter of parallel segments");
  if (t.den < 0) t.num = -t.num, t.den = -t.den;
  return t;
}

Fraction parameter_of_point(const Point& p, const Point& q, const Point& x) {
  const i128 dx = q.x - p.x, dy = q.y - p.y;
  Fraction t{static_cast<i128>(x.x - p.x) * dx + static_cast<i128>(x.y - p.y) * dy, dx * dx + dy * dy};
  MM_ASSERT(t.den > 0, "parameter along a degenerate segment");
  return t;
}

int orient_at(const Point& a, const Point& b, const Point& p, const Point& q, const Fraction& t) {
  // orient(a, b, p + t (q - p)) * den = den * orient(a, b, p) + num * cross(b - a, q - p).
  const i128 base = orient(a, b, p);
  const i128 slope = static_cast<i128>(b.x - a.x) * (q.y - p.y) - static_cast<i128>(b.y - a.y) * (q.x - p.x);
  return (Int256::product(t.den, base) + Int256::product(t.num, slope)).sign();
}

}  // namespace mm::exact
