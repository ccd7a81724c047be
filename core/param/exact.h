// Exact planar predicates for the overlay of two patch maps (thesis 4.2.5, topological merging).
//
// Map coordinates are snapped to an integer grid of kGridBits bits (|x|, |y| <= 2^kGridBits), so
// that every decision the overlay takes — orientation of three points, whether two segments cross,
// the order of points along a segment — is evaluated exactly: coordinate differences need 42 bits,
// cross products 85 bits (__int128), and comparisons of crossing parameters, which multiply two
// cross products, 170 bits (Int256 below). Degenerate configurations (collinear edges, a vertex on
// an edge, shared boundary points) are therefore classified, never guessed.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace mm::exact {

inline constexpr int kGridBits = 40;
using i128 = __int128;

struct Point {
  int64_t x = 0, y = 0;
  bool operator==(const Point&) const = default;
};

// Snaps a map coordinate in [-1, 1] to the grid.
Point snap(double x, double y);
// The map coordinate of a grid value (exact: the inverse of snap on the grid).
inline double unsnap(int64_t v) { return std::ldexp(static_cast<double>(v), -kGridBits); }

// Twice the signed area of (a, b, c): > 0 counter-clockwise, 0 collinear.
inline i128 orient(const Point& a, const Point& b, const Point& c) {
  return static_cast<i128>(b.x - a.x) * (c.y - a.y) - static_cast<i128>(b.y - a.y) * (c.x - a.x);
}
inline int sign(i128 v) { return v > 0 ? 1 : v < 0 ? -1 : 0; }

// A signed 256-bit integer, enough for products of two __int128 values.
class Int256 {
 public:
  Int256() = default;
  explicit Int256(i128 v);
  static Int256 product(i128 a, i128 b);
  Int256 operator+(const Int256& o) const;
  Int256 operator-() const;
  Int256 operator-(const Int256& o) const { return *this + (-o); }
  int sign() const;
  bool operator<(const Int256& o) const { return (*this - o).sign() < 0; }
  bool operator==(const Int256& o) const { return (*this - o).sign() == 0; }

 private:
  std::array<uint64_t, 4> limb_{};  // two's complement, little endian
};

// A rational number num / den with den > 0, as the parameter of a point along a segment.
struct Fraction {
  i128 num = 0, den = 1;
  double value() const { return static_cast<double>(num) / static_cast<double>(den); }
};
int compare(const Fraction& a, const Fraction& b);

// How segment pq relates to segment rs.
enum class Contact {
  kNone,       // disjoint
  kCross,      // the interiors cross at one point
  kTouch,      // they share exactly one point that is an endpoint of at least one of them
  kOverlap,    // collinear, sharing more than one point
};
Contact classify(const Point& p, const Point& q, const Point& r, const Point& s);

// The parameter along pq of the crossing with the line through rs (requires a kCross or kTouch
// contact that is not at p alone on a collinear line): t = orient(r, s, p) / (orient(r, s, p) -
// orient(r, s, q)).
Fraction crossing_parameter(const Point& p, const Point& q, const Point& r, const Point& s);
// The parameter along pq of a point x known to lie on the segment.
Fraction parameter_of_point(const Point& p, const Point& q, const Point& x);

// Sign of orient(a, b, x) where x = p + t (q - p) is a point along segment pq.
int orient_at(const Point& a, const Point& b, const Point& p, const Point& q, const Fraction& t);

}  // namespace mm::exact
