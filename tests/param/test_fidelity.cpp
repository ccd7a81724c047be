// max_distance_to_surface (core/param/fidelity.h) through its bounding-volume hierarchy gives exactly
// the brute-force answer, the largest over the points of the smallest distance over all triangles,
// for points on, near and far from the surface.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numeric>
#include <random>

#include "core/mesh/load.h"
#include "core/mesh/shapes.h"
#include "core/param/fidelity.h"

using namespace mm;

namespace {

// The same distance as fidelity.cpp's, written out again so that the test is independent.
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double nn = n.squaredNorm();
  auto segment = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
    const double len = (y - x).squaredNorm();
    const double t = len > 0 ? std::clamp((p - x).dot(y - x) / len, 0.0, 1.0) : 0.0;
    return (p - (x + t * (y - x))).norm();
  };
  if (nn > 0) {
    const Eigen::Vector3d q = p - n.dot(p - a) / nn * n;
    auto inside = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& y) { return (y - x).cross(q - x).dot(n) >= 0; };
    if (inside(a, b) && inside(b, c) && inside(c, a)) return (p - q).norm();
  }
  return std::min({segment(a, b), segment(b, c), segment(c, a)});
}

double brute_force(const std::vector<Eigen::Vector3d>& points, const TriMesh& m) {
  double worst = 0;
  for (const auto& p : points) {
    double best = std::numeric_limits<double>::infinity();
    for (auto f : m.faces()) {
      Eigen::Vector3d v[3];
      int k = 0;
      for (auto x : m.fv_range(f)) v[k++] = to_eigen(m.point(x));
      best = std::min(best, point_triangle_distance(p, v[0], v[1], v[2]));
    }
    worst = std::max(worst, best);
  }
  return worst;
}

const auto own_distance = &point_triangle_distance;

}  // namespace

// The remesh's fast tolerance test answers as the distance does: random points around random
// triangles (slivers and a degenerate one among them), each at tolerances below, near and above its
// distance.
TEST(Fidelity, PointTriangleWithinAgreesWithTheDistance) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  auto random = [&] { return Eigen::Vector3d(u(rng), u(rng), u(rng)); };
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d a = random(), b = random();
    const Eigen::Vector3d c = i % 50 == 0 ? Eigen::Vector3d(0.5 * (a + b)) : i % 7 == 0 ? Eigen::Vector3d(a + 1e-4 * random()) : random();
    const Eigen::Vector3d p = 1.5 * random();
    const double d = (own_distance)(p, a, b, c);  // the test's own
    if (d < 1e-9) continue;
    for (double f : {0.5, 0.999, 1.001, 2.0}) {
      EXPECT_EQ(point_triangle_within(p, a, b, c, f * d), f > 1) << "case " << i << ", tolerance " << f << " x the distance";
      ++checked;
    }
  }
  EXPECT_GT(checked, 79000);
}

TEST(Fidelity, MaxDistanceEqualsBruteForce) {
  const std::vector<std::string> meshes = {sphere_obj(12, 17), torus_obj(23, 9), cylinder_obj(5, 31, 0.5, 4.0),
                                           u_shape_obj()};
  for (size_t i = 0; i < meshes.size(); ++i) {
    const auto loaded = load_mesh_from_memory(meshes[i], MeshFormat::kObj, "m.obj");
    const TriMesh& m = *loaded.mesh;
    const unsigned seed = 1234 + static_cast<unsigned>(i);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0, 1), spread(-6, 6);
    for (const double offset : {0.0, 1e-9, 1e-3, 0.3, -1.0}) {
      // Points on the triangles (random barycentric coordinates), moved along the normal by `offset`
      // (-1: anywhere in a box around the mesh).
      std::vector<Eigen::Vector3d> points;
      for (int k = 0; k < 300; ++k) {
        if (offset < 0) {
          points.emplace_back(spread(rng), spread(rng), spread(rng));
          continue;
        }
        const auto f = m.face_handle(static_cast<int>(rng() % m.n_faces()));
        Eigen::Vector3d v[3];
        int c = 0;
        for (auto x : m.fv_range(f)) v[c++] = to_eigen(m.point(x));
        double s = u(rng), t = u(rng);
        if (s + t > 1) s = 1 - s, t = 1 - t;
        const Eigen::Vector3d n = (v[1] - v[0]).cross(v[2] - v[0]).normalized();
        points.push_back(v[0] + s * (v[1] - v[0]) + t * (v[2] - v[0]) + offset * n);
      }
      const double expected = brute_force(points, m);
      EXPECT_EQ(max_distance_to_surface(points, m), expected) << "mesh " << i << ", offset " << offset << ", seed " << seed;
      // Hints (near vertices) only shorten the search, right or wrong: a vertex of the point's
      // triangle for half of them, a random one or none for the others.
      std::vector<int> near(points.size(), -1);
      for (size_t k = 0; k < points.size(); ++k)
        if (k % 3 == 1) near[k] = static_cast<int>(rng() % m.n_vertices());
      EXPECT_EQ(max_distance_to_surface(points, m, near), expected) << "mesh " << i << ", offset " << offset << ", seed " << seed;
    }
    // The mesh's own vertices lie on it.
    std::vector<Eigen::Vector3d> vertices;
    for (auto v : m.vertices()) vertices.push_back(to_eigen(m.point(v)));
    EXPECT_EQ(max_distance_to_surface(vertices, m), brute_force(vertices, m)) << "mesh " << i;
    std::vector<int> self(vertices.size());
    std::iota(self.begin(), self.end(), 0);
    EXPECT_EQ(max_distance_to_surface(vertices, m, self), brute_force(vertices, m)) << "mesh " << i;
  }
  EXPECT_EQ(max_distance_to_surface({}, *load_mesh_from_memory(sphere_obj(3, 4), MeshFormat::kObj, "s.obj").mesh), 0.0);
}
