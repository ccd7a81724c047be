// Ear clipping (thesis 3.1.1: non-triangular polygons are triangulated by the system) must never
// produce a triangle facing against its polygon, which fan triangulation does on concave polygons.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <sstream>

#include "core/mesh/polygon_soup.h"
#include "tests/support.h"

using namespace mm;

namespace {
Eigen::Vector3d newell(const std::vector<Eigen::Vector3d>& p) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < p.size(); ++i) n += p[i].cross(p[(i + 1) % p.size()]);
  return n;
}
// Number of triangles whose normal points against the polygon's.
int flipped(const std::vector<Eigen::Vector3d>& poly, const std::vector<std::array<int, 3>>& tris) {
  const Eigen::Vector3d n = newell(poly);
  int count = 0;
  for (const auto& t : tris) count += (poly[t[1]] - poly[t[0]]).cross(poly[t[2]] - poly[t[0]]).dot(n) < 0;
  return count;
}
double area(const std::vector<Eigen::Vector3d>& poly, const std::vector<std::array<int, 3>>& tris) {
  double a = 0;
  for (const auto& t : tris) a += 0.5 * (poly[t[1]] - poly[t[0]]).cross(poly[t[2]] - poly[t[0]]).norm();
  return a;
}
}  // namespace

TEST(Triangulate, ConvexQuad) {
  std::vector<Eigen::Vector3d> quad = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const auto t = triangulate_polygon(quad);
  EXPECT_EQ(t.size(), 2u);
  EXPECT_EQ(flipped(quad, t), 0);
  EXPECT_NEAR(area(quad, t), 1.0, 1e-15);
}

TEST(Triangulate, CombShapedPolygonHasNoFlips) {
  // A comb with three teeth, starting at a reflex corner so that a fan from vertex 0 would flip.
  std::vector<Eigen::Vector3d> comb = {{1, 1, 0}, {1, 3, 0}, {0, 3, 0}, {0, 0, 0}, {5, 0, 0}, {5, 3, 0},
                                       {4, 3, 0}, {4, 1, 0}, {3, 1, 0}, {3, 3, 0}, {2, 3, 0}, {2, 1, 0}};
  const auto t = triangulate_polygon(comb);
  EXPECT_EQ(t.size(), comb.size() - 2);
  EXPECT_EQ(flipped(comb, t), 0);
  EXPECT_NEAR(area(comb, t), 5 + 3 * 2, 1e-12);
}

TEST(Triangulate, EveryTriceratopsPolygonWithoutFlips) {
  MM_REQUIRE_DEMO_MESHES();
  std::ifstream in(test::asset("triceratops.obj"));
  std::vector<Eigen::Vector3d> v;
  std::string line;
  int polygons = 0, fan_flips = 0;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      double x, y, z;
      s >> x >> y >> z;
      v.emplace_back(x, y, z);
    } else if (tag == "f") {
      std::vector<Eigen::Vector3d> poly;
      std::string ref;
      while (s >> ref) poly.push_back(v[std::stoi(ref) - 1]);
      if (poly.size() <= 3) continue;
      ++polygons;
      const auto t = triangulate_polygon(poly);
      ASSERT_EQ(t.size(), poly.size() - 2);
      EXPECT_EQ(flipped(poly, t), 0) << "polygon " << polygons << " with " << poly.size() << " sides";
      std::vector<std::array<int, 3>> fan;
      for (int i = 1; i + 1 < static_cast<int>(poly.size()); ++i) fan.push_back({0, i, i + 1});
      fan_flips += flipped(poly, fan);
    }
  }
  EXPECT_EQ(polygons, 2488);
  EXPECT_GT(fan_flips, 0) << "the triceratops is the reason for ear clipping: a fan flips triangles";
}
