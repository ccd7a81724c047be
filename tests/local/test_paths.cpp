// Feature paths (thesis 4.2.1): crease-following paths under the dihedral cost (Fig 4.12b) on a
// bevelled cube, set-to-set queries equal to the best of all vertex-to-vertex paths (seeded
// property test), paths that stay inside their region, and lines and loops built from picks.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <map>
#include <random>

#include "core/base/error.h"
#include "core/local/features.h"
#include "core/mesh/load.h"
#include "core/mesh/shapes.h"

using namespace mm;
using ::testing::HasSubstr;

namespace {

// A cube [-1, 1]^3 with every edge bevelled (chamfered) by `b`: 6 squares, 12 bevel rectangles and
// 8 corner triangles, each edge between them a 135-degree crease; flat polygons are triangulated and
// midpoint-subdivided `levels` times, so they stay flat and the creases stay where they are.
std::string bevelled_cube_obj(double b, int levels) {
  const double a = 1 - b;
  std::vector<Eigen::Vector3d> v;
  std::map<std::array<int, 3>, int> index;  // (axis of the face, sign, corner code) -> vertex
  auto vertex = [&](int axis, int sign, int s1, int s2) {
    const std::array<int, 3> key{axis, sign, 2 * (s1 > 0) + (s2 > 0)};
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    Eigen::Vector3d p;
    p[axis] = sign;
    p[(axis + 1) % 3] = s1 * a;
    p[(axis + 2) % 3] = s2 * a;
    v.push_back(p);
    return index[key] = static_cast<int>(v.size()) - 1;
  };
  // The vertex of face (axis, sign) whose other coordinates have signs (sx, sy, sz) (the face's own
  // coordinate's sign ignored).
  auto at = [&](int axis, int sign, const std::array<int, 3>& s) {
    return vertex(axis, sign, s[(axis + 1) % 3], s[(axis + 2) % 3]);
  };
  std::vector<std::vector<int>> polygons;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1})
      polygons.push_back(
          {vertex(axis, sign, -1, -1), vertex(axis, sign, -1, 1), vertex(axis, sign, 1, 1), vertex(axis, sign, 1, -1)});
  for (int a1 = 0; a1 < 3; ++a1)
    for (int a2 = a1 + 1; a2 < 3; ++a2)
      for (int s1 : {-1, 1})
        for (int s2 : {-1, 1}) {
          const int free_axis = 3 - a1 - a2;
          std::vector<int> poly;
          for (int f : {-1, 1}) {
            std::array<int, 3> s{};
            s[a1] = s1;
            s[a2] = s2;
            s[free_axis] = f;
            poly.push_back(at(a1, s1, s));
            poly.push_back(at(a2, s2, s));
          }
          polygons.push_back(poly);
        }
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1}) {
        const std::array<int, 3> s{sx, sy, sz};
        polygons.push_back({at(0, sx, s), at(1, sy, s), at(2, sz, s)});
      }
  // Triangulate each convex polygon counter-clockwise around its outward normal.
  std::vector<std::array<int, 3>> tris;
  for (auto& poly : polygons) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int i : poly) c += v[i];
    c /= static_cast<double>(poly.size());
    const Eigen::Vector3d n = c.normalized();
    const Eigen::Vector3d u = (v[poly[0]] - c).normalized(), w = n.cross(u);
    std::sort(poly.begin(), poly.end(), [&](int x, int y) {
      return std::atan2((v[x] - c).dot(w), (v[x] - c).dot(u)) < std::atan2((v[y] - c).dot(w), (v[y] - c).dot(u));
    });
    for (size_t i = 1; i + 1 < poly.size(); ++i) tris.push_back({poly[0], poly[i], poly[i + 1]});
  }
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int x, int y) {
      const auto key = std::minmax(x, y);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[x] + v[y]) / 2);
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (auto [x, y, z] : tris) {
      const int xy = midpoint(x, y), yz = midpoint(y, z), zx = midpoint(z, x);
      next.push_back({x, xy, zx});
      next.push_back({xy, y, yz});
      next.push_back({zx, yz, z});
      next.push_back({xy, yz, zx});
    }
    tris = std::move(next);
  }
  std::ostringstream obj;
  obj.precision(17);
  for (const auto& p : v) obj << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
  for (auto [x, y, z] : tris) obj << "f " << x + 1 << " " << y + 1 << " " << z + 1 << "\n";
  return obj.str();
}

std::vector<FaceHandle> all_faces(const TriMesh& m) {
  std::vector<FaceHandle> f;
  for (auto fh : m.faces()) f.push_back(fh);
  return f;
}

VertexHandle nearest(const TriMesh& m, const Eigen::Vector3d& p) {
  VertexHandle best;
  double d = 1e300;
  for (auto v : m.vertices())
    if ((to_eigen(m.point(v)) - p).norm() < d) d = (to_eigen(m.point(v)) - p).norm(), best = v;
  return best;
}

}  // namespace

TEST(FeaturePaths, FollowTheCreaseOfABevelledCube) {
  const double b = 0.25, a = 1 - b;
  const auto loaded = load_mesh_from_memory(bevelled_cube_obj(b, 3), MeshFormat::kObj, "bevelled-cube.obj");
  const TriMesh& m = *loaded.mesh;
  ASSERT_TRUE(topology_summary(m).closed());
  const local::Region whole(m, all_faces(m));
  // From a corner of the top square to a vertex on its far crease, a quarter of the way along it:
  // the straight line across the flat square is shorter, the crease path cheaper (Fig 4.12). The
  // square's triangles have diagonals in one direction; the path is chosen so that its last leg
  // cannot use them (a diagonal step, sqrt(2) long, is cheaper than two crease steps at 0.75 each).
  const double step = 2 * a / 8;
  const bool diagonal_up = m.find_halfedge(nearest(m, {-a, -a, 1}), nearest(m, {-a + step, -a + step, 1})).is_valid();
  const double y0 = diagonal_up ? a : -a;
  const VertexHandle from = nearest(m, {-a, y0, 1}), to = nearest(m, {a, y0 / 2, 1});
  ASSERT_NEAR((to_eigen(m.point(to)) - Eigen::Vector3d(a, y0 / 2, 1)).norm(), 0, 1e-12);
  const auto on_crease = [&](VertexHandle v) {
    const auto p = to_eigen(m.point(v));
    return std::abs(p.z() - 1) < 1e-12 &&
           (std::abs(std::abs(p.x()) - a) < 1e-12 || std::abs(std::abs(p.y()) - a) < 1e-12);
  };
  const auto crease = local::feature_path(whole, {from}, {to});
  ASSERT_GE(crease.size(), 2u);
  EXPECT_EQ(crease.front(), from);
  EXPECT_EQ(crease.back(), to);
  for (auto v : crease)
    EXPECT_TRUE(on_crease(v)) << "vertex at " << to_eigen(m.point(v)).transpose() << " is off the crease";
  EXPECT_NEAR(local::path_length(m, crease), 2 * a + a / 2, 1e-9);  // along the crease, round the corner
  // Cheaper than even the straight line across the flat square (cost = length there), which is
  // shorter: the dihedral cost prefers the crease to the geometric shortcut.
  const double shortcut = (to_eigen(m.point(to)) - to_eigen(m.point(from))).norm();
  EXPECT_LT(shortcut, local::path_length(m, crease));
  EXPECT_LT(path_cost(m, crease, dihedral_cost(m)), shortcut);
  // Under plain edge length some equally short path crosses the square's interior; the dihedral path
  // never does.
  const auto plain = local::feature_path(whole, {from}, {to}, edge_length_cost(m));
  EXPECT_LE(local::path_length(m, plain), local::path_length(m, crease) + 1e-9);
  // A corner to the adjacent corner: exactly along the crease between them.
  const auto edge = local::feature_path(whole, {from}, {nearest(m, {a, y0, 1})});
  for (auto v : edge) EXPECT_TRUE(on_crease(v));
  EXPECT_NEAR(local::path_length(m, edge), 2 * a, 1e-9);
}

// Property: the set-to-set query equals the best of all vertex-to-vertex queries, with and without
// a region restriction (the path then stays inside the region).
TEST(FeaturePaths, SetToSetIsTheBestOfAllVertexPairs) {
  const auto loaded = load_mesh_from_memory(bevelled_cube_obj(0.3, 2), MeshFormat::kObj, "bevelled-cube.obj");
  const TriMesh& m = *loaded.mesh;
  const auto cost = dihedral_cost(m);
  for (int seed = 0; seed < 60; ++seed) {
    SCOPED_TRACE(cat("seed ", seed));
    std::mt19937 rng(seed);
    // Region: everything, or the faces above a random plane through the centre.
    std::vector<FaceHandle> faces;
    const Eigen::Vector3d normal = Eigen::Vector3d(std::normal_distribution<>()(rng), std::normal_distribution<>()(rng),
                                                   std::normal_distribution<>()(rng))
                                       .normalized();
    for (auto f : m.faces())
      if (seed % 2 == 0 || face_centroid(m, f).dot(normal) > -0.2) faces.push_back(f);
    const local::Region region(m, faces);
    std::vector<VertexHandle> inside;
    for (auto v : m.vertices())
      if (region.contains(v)) inside.push_back(v);
    std::uniform_int_distribution<size_t> pick(0, inside.size() - 1);
    std::uniform_int_distribution<int> count(1, 5);
    std::vector<VertexHandle> from, to;
    for (int i = count(rng); i > 0; --i) from.push_back(inside[pick(rng)]);
    for (int i = count(rng); i > 0; --i) to.push_back(inside[pick(rng)]);
    const auto best = local::feature_path(region, from, to);
    ASSERT_FALSE(best.empty());
    EXPECT_NE(std::find(from.begin(), from.end(), best.front()), from.end());
    EXPECT_NE(std::find(to.begin(), to.end(), best.back()), to.end());
    for (size_t i = 0; i + 1 < best.size(); ++i)
      EXPECT_TRUE(region.contains(m.edge_handle(m.find_halfedge(best[i], best[i + 1])))) << "the path left its region";
    double brute = std::numeric_limits<double>::infinity();
    for (auto x : from)
      for (auto y : to) {
        const auto p = local::feature_path(region, {x}, {y});
        ASSERT_FALSE(p.empty());
        brute = std::min(brute, path_cost(m, p, cost));
      }
    EXPECT_NEAR(path_cost(m, best, cost), brute, 1e-9);
  }
}

TEST(FeaturePaths, LinesAndLoopsThroughPicks) {
  const auto loaded = load_mesh_from_memory(bevelled_cube_obj(0.25, 2), MeshFormat::kObj, "bevelled-cube.obj");
  const TriMesh& m = *loaded.mesh;
  const local::Region whole(m, all_faces(m));
  const double a = 0.75;
  // A loop through three corners of the top square closes along the fourth side's crease.
  const std::vector<VertexHandle> picks{nearest(m, {-a, -a, 1}), nearest(m, {a, -a, 1}), nearest(m, {a, a, 1})};
  const auto loop = local::loop_through(whole, picks, "test");
  EXPECT_NEAR(local::path_length(m, loop, true), 8 * a, 1e-9);
  std::set<int> distinct;
  for (auto v : loop) distinct.insert(v.idx());
  EXPECT_EQ(distinct.size(), loop.size()) << "a loop is simple";
  for (auto p : picks) EXPECT_NE(std::find(loop.begin(), loop.end(), p), loop.end());
  // A line through the same picks is the open chain.
  const auto line = local::line_through(whole, picks, "test");
  EXPECT_EQ(line.front(), picks.front());
  EXPECT_EQ(line.back(), picks.back());
  EXPECT_NEAR(local::path_length(m, line), 4 * a, 1e-9);
  // A loop of two picks comes back on another path.
  const auto two = local::loop_through(whole, {picks[0], picks[1]}, "test");
  EXPECT_GE(two.size(), 3u);
  // Opposite vertices on the square loop: half its length away.
  const int start = static_cast<int>(std::find(loop.begin(), loop.end(), picks[0]) - loop.begin());
  const auto opposite = loop[local::opposite_on_loop(m, loop, start)];
  EXPECT_NEAR((to_eigen(m.point(opposite)) - Eigen::Vector3d(a, a, 1)).norm(), 0, 1e-9);
}

TEST(FeaturePaths, RefusesPicksThatMakeNoFeature) {
  const auto loaded = load_mesh_from_memory(bevelled_cube_obj(0.25, 1), MeshFormat::kObj, "bevelled-cube.obj");
  const TriMesh& m = *loaded.mesh;
  const local::Region whole(m, all_faces(m));
  const VertexHandle p = nearest(m, {-0.75, -0.75, 1}), q = nearest(m, {0.75, 0.75, 1});
  EXPECT_THAT([&] { local::line_through(whole, {p}, "pair 1, source"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("at least 2 picked vertices")));
  EXPECT_THAT(
      [&] {
        local::line_through(whole, {p, q, p}, "pair 1, source");
      },
      ::testing::ThrowsMessage<Error>(HasSubstr("picked twice")));
  // Picks off the region.
  std::vector<FaceHandle> top;
  for (auto f : m.faces())
    if (face_centroid(m, f).z() > 0.9) top.push_back(f);
  const local::Region lid(m, top);
  EXPECT_THAT(
      [&] {
        local::line_through(lid, {p, nearest(m, {0, 0, -1})}, "pair 1, source");
      },
      ::testing::ThrowsMessage<Error>(HasSubstr("is not on the component")));
  // Two triangles that share only a vertex (a bow tie): a line through it, but no loop.
  const VertexHandle centre = nearest(m, {0, 0, 1});
  std::vector<FaceHandle> fan;
  for (auto f : m.vf_range(centre)) fan.push_back(f);
  ASSERT_GE(fan.size(), 4u);
  const local::Region bowtie(m, {fan[0], fan[2]});
  auto other = [&](FaceHandle f, int skip) {
    std::vector<VertexHandle> vs;
    for (auto v : m.fv_range(f))
      if (v != centre) vs.push_back(v);
    return vs[skip];
  };
  // The two outer vertices of the bow tie not shared with a neighbour of the other triangle.
  VertexHandle x = other(fan[0], 0), y = other(fan[2], 0);
  if (m.find_halfedge(x, y).is_valid()) y = other(fan[2], 1);
  const auto line = local::line_through(bowtie, {x, y}, "pair 1, source");
  EXPECT_EQ(line.size(), 3u);  // through the shared vertex
  EXPECT_THAT(
      [&] {
        local::loop_through(bowtie, {x, y}, "pair 1, source");
      },
      ::testing::ThrowsMessage<Error>(HasSubstr("cannot be closed inside the component")));
}
