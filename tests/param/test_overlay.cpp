// The overlay of two triangulations of the same convex polygon: a conforming triangulation that
// covers the domain once, on regular, shifted and degenerate configurations.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <map>
#include <random>

#include "core/param/overlay.h"

using namespace mm;
using exact::Point;

namespace {

// A triangulated n x n grid of the square [-s, s]^2 with every diagonal in direction `flip`.
PlanarMap grid(int n, int64_t s, bool flip, int64_t shift_x = 0) {
  PlanarMap m;
  auto id = [&](int i, int j) { return i * (n + 1) + j; };
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      int64_t x = -s + 2 * s * j / n, y = -s + 2 * s * i / n;
      if (j > 0 && j < n && i > 0 && i < n) x += shift_x;  // interior points may move
      m.points.push_back({x, y});
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = id(i, j), b = id(i, j + 1), c = id(i + 1, j + 1), d = id(i + 1, j);
      if (flip) {
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({b, c, d});
      } else {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
      }
    }
  return m;
}

// Checks coverage (area), orientation and conformity (every edge used once per direction, the
// boundary once).
void expect_conforming(const Overlay& o, const PlanarMap& s, double domain_area) {
  auto pos = [&](int v) {
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    for (int k = 0; k < 3; ++k)
      if (o.vertices[v].on_source.vertices[k] >= 0) {
        const auto& q = s.points[o.vertices[v].on_source.vertices[k]];
        p += o.vertices[v].on_source.weights[k] * Eigen::Vector2d(static_cast<double>(q.x), static_cast<double>(q.y));
      }
    return p;
  };
  double area = 0;
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : o.triangles) {
    const auto a = pos(t[0]), b = pos(t[1]), c = pos(t[2]);
    const double ar = 0.5 * ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
    EXPECT_GT(ar, 0);
    area += ar;
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  EXPECT_NEAR(area, domain_area, 1e-9 * domain_area);
  int boundary = 0;
  for (const auto& [e, count] : directed) {
    EXPECT_EQ(count, 1) << "edge used twice in one direction";
    if (!directed.count({e.second, e.first})) ++boundary;
  }
  EXPECT_GT(boundary, 0);
}

}  // namespace

TEST(Overlay, IdenticalMapsGiveTheSameTriangulation) {
  const auto m = grid(4, 1000, false);
  const auto o = overlay_maps(m, m);
  EXPECT_EQ(o.triangles.size(), m.triangles.size());
  EXPECT_EQ(o.vertices.size(), m.points.size());
  expect_conforming(o, m, 4e6);
}

TEST(Overlay, OppositeDiagonalsCrossAtCellCentres) {
  const auto s = grid(3, 900, false), t = grid(3, 900, true);
  const auto o = overlay_maps(s, t);
  // Each of the 9 cells: two crossing diagonals -> a centre point and 4 triangles.
  EXPECT_EQ(o.vertices.size(), s.points.size() + 9);
  EXPECT_EQ(o.triangles.size(), 36u);
  expect_conforming(o, s, 1800.0 * 1800.0);
}

TEST(Overlay, ARefinementAndItsCoarseMapPutVerticesOnEdges) {
  // The target is the source grid refined 2x: its extra vertices lie on source edges or at the
  // midpoints of diagonals (collinear overlaps and vertex-on-edge cases everywhere).
  const auto s = grid(2, 1000, false), t = grid(4, 1000, false);
  const auto o = overlay_maps(s, t);
  EXPECT_EQ(o.vertices.size(), t.points.size());
  expect_conforming(o, s, 4e6);
}

TEST(Overlay, ShiftedInteriorVertices) {
  for (int64_t shift : {1, 37, 250}) {
    const auto s = grid(5, 1000, false), t = grid(5, 1000, true, shift);
    const auto o = overlay_maps(s, t);
    expect_conforming(o, s, 4e6);
  }
}
