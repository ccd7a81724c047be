// Exact predicates: degenerate configurations are classified exactly.
#include <gtest/gtest.h>

#include <random>

#include "core/param/exact.h"

using namespace mm::exact;

TEST(Exact, OrientAndClassify) {
  const Point a{0, 0}, b{10, 0}, c{5, 5}, d{5, -5}, m{5, 0}, far{20, 0};
  EXPECT_GT(orient(a, b, c), 0);
  EXPECT_LT(orient(a, b, d), 0);
  EXPECT_EQ(orient(a, b, m), 0);
  EXPECT_EQ(classify(a, b, c, d), Contact::kCross);
  EXPECT_EQ(classify(a, b, m, c), Contact::kTouch);   // an endpoint on the other segment
  EXPECT_EQ(classify(a, m, m, far), Contact::kTouch);  // collinear, sharing one end point
  EXPECT_EQ(classify(a, b, m, far), Contact::kOverlap);
  EXPECT_EQ(classify(a, m, Point{6, 0}, far), Contact::kNone);
  EXPECT_EQ(classify(a, c, b, d), Contact::kNone);
}

TEST(Exact, FractionsCompareExactlyAtFullGridPrecision) {
  const int64_t big = int64_t{1} << kGridBits;
  // Two crossing parameters that differ in the last bits of 170-bit products.
  const Point p{-big, -big}, q{big, big - 1};
  const Point r{-big, big}, s{big, -big + 1};
  const Fraction t = crossing_parameter(p, q, r, s);
  const Fraction u = crossing_parameter(p, q, r, Point{big, -big + 2});
  EXPECT_NE(compare(t, u), 0);
  EXPECT_EQ(compare(t, t), 0);
  EXPECT_EQ(compare(Fraction{1, 3}, Fraction{2, 6}), 0);
  EXPECT_LT(compare(Fraction{1, 3}, Fraction{1, 2}), 0);
}

TEST(Exact, Int256MatchesLongDoubleOnRandomProducts) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 2000; ++i) {
    const i128 a = static_cast<i128>(static_cast<int64_t>(rng())) * static_cast<int64_t>(rng() >> 20);
    const i128 b = static_cast<i128>(static_cast<int64_t>(rng())) * static_cast<int64_t>(rng() >> 20);
    const i128 c = static_cast<i128>(static_cast<int64_t>(rng())) * static_cast<int64_t>(rng() >> 20);
    const i128 d = static_cast<i128>(static_cast<int64_t>(rng())) * static_cast<int64_t>(rng() >> 20);
    const long double expected = static_cast<long double>(a) * b - static_cast<long double>(c) * d;
    const int s = (Int256::product(a, b) - Int256::product(c, d)).sign();
    if (std::abs(expected) > 1e30L) EXPECT_EQ(s, expected > 0 ? 1 : -1) << i;
  }
  EXPECT_EQ((Int256::product(3, -4) + Int256(12)).sign(), 0);
}

TEST(Exact, OrientAtAPointAlongASegment) {
  const Point a{0, 0}, b{10, 0};
  // x = (0, -10) + t ((0, 10) - (0, -10)) crosses the line ab at t = 1/2.
  EXPECT_EQ(orient_at(a, b, Point{0, -10}, Point{0, 10}, Fraction{1, 2}), 0);
  EXPECT_GT(orient_at(a, b, Point{0, -10}, Point{0, 10}, Fraction{3, 4}), 0);
  EXPECT_LT(orient_at(a, b, Point{0, -10}, Point{0, 10}, Fraction{1, 4}), 0);
}
