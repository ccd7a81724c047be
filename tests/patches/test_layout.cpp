// Compatible patch layouts (thesis 4.2.4): every layout handed on is compatible, every patch a disk
// with a simple boundary, no crossing links; randomized feature sets on spheres and cylinders.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "core/base/error.h"
#include "core/mesh/load.h"
#include "core/mesh/shapes.h"
#include "core/patches/layout.h"
#include "tests/support.h"

using namespace mm;

namespace {

LoadedMesh shape(const std::string& obj) { return load_mesh_from_memory(obj, MeshFormat::kObj, "shape.obj"); }

std::vector<FaceHandle> all_faces(const TriMesh& m) {
  std::vector<FaceHandle> f;
  for (auto fh : m.faces()) f.push_back(fh);
  return f;
}

LayoutFeaturePair vertex_pair(VertexHandle s, VertexHandle t) {
  return {{FeatureType::kVertex, {s}}, {FeatureType::kVertex, {t}}, ""};
}

void expect_valid(const CompatibleLayouts& l) {
  EXPECT_EQ(layout_problem(l), "");
  EXPECT_EQ(l.source.patches.size(), l.target.patches.size());
  EXPECT_GE(l.source.patches.size(), 1u);
}

// Random feature vertex pairs between two closed genus-0 meshes: pick n vertices on each, matched
// by direction from the centre so that the correspondence is plausible (not twisted).
std::vector<LayoutFeaturePair> random_pairs(const TriMesh& a, const TriMesh& b, int n, std::mt19937& rng) {
  std::vector<LayoutFeaturePair> pairs;
  std::set<int> used_a, used_b;
  std::uniform_real_distribution<double> u(-1, 1);
  while (static_cast<int>(pairs.size()) < n) {
    Eigen::Vector3d dir(u(rng), u(rng), u(rng));
    if (dir.norm() < 0.1) continue;
    dir.normalize();
    auto best = [&](const TriMesh& m) {
      VertexHandle bv;
      double bd = -1e9;
      for (auto v : m.vertices()) {
        const double d = to_eigen(m.point(v)).normalized().dot(dir);
        if (d > bd) bd = d, bv = v;
      }
      return bv;
    };
    const auto va = best(a), vb = best(b);
    if (used_a.count(va.idx()) || used_b.count(vb.idx())) continue;
    used_a.insert(va.idx());
    used_b.insert(vb.idx());
    pairs.push_back(vertex_pair(va, vb));
  }
  return pairs;
}

}  // namespace

TEST(PatchLayout, TwoSpheresWithThreeVertexPairs) {
  const auto a = shape(sphere_obj(8, 12)), b = shape(sphere_obj(11, 17));
  LayoutInput in{a.mesh.get(), all_faces(*a.mesh), b.mesh.get(), all_faces(*b.mesh), {}, "spheres"};
  std::mt19937 rng(1);
  in.pairs = random_pairs(*a.mesh, *b.mesh, 3, rng);
  const auto l = build_compatible_layouts(in);
  expect_valid(l);
}

TEST(PatchLayout, RandomVertexPairsOnSpheresAndCylinders) {
  int attempts = 0, refused = 0;
  for (int seed = 0; seed < 40; ++seed) {
    std::mt19937 rng(seed);
    const int n = 3 + seed % 18;
    const auto a = shape(seed % 2 ? sphere_obj(6 + seed % 7, 8 + seed % 5) : cylinder_obj(2 + seed % 4, 10 + seed % 6));
    const auto b = shape(seed % 3 ? sphere_obj(9 + seed % 5, 12 + seed % 9) : cylinder_obj(3 + seed % 3, 12 + seed % 4));
    LayoutInput in{a.mesh.get(), all_faces(*a.mesh), b.mesh.get(), all_faces(*b.mesh), random_pairs(*a.mesh, *b.mesh, n, rng),
                   cat("seed ", seed)};
    ++attempts;
    try {
      const auto l = build_compatible_layouts(in);
      EXPECT_EQ(layout_problem(l), "") << "seed " << seed;
    } catch (const Error& e) {
      ++refused;
      ADD_FAILURE() << "seed " << seed << " (" << n << " pairs) refused: " << e.what();
    }
  }
  RecordProperty("refusal_rate", cat(refused, "/", attempts));
}

TEST(PatchLayout, LoopPathsMayStartAnywhere) {
  // The T's left arm against the U's: the boundary loops are given starting at unrelated vertices
  // (the target's rotated by two), with their four vertices paired; the sides must still join the
  // same nodes on both sides.
  const auto t = load_mesh(test::asset("T.obj"));
  const auto u = load_mesh(test::asset("U.obj"));
  auto faces_of = [](const LoadedMesh& m, int group) {
    std::vector<FaceHandle> f;
    for (auto fh : m.mesh->faces())
      if (m.face_group[fh.idx()] == group) f.push_back(fh);
    return f;
  };
  auto nearest = [](const TriMesh& m, Eigen::Vector3d p) {
    VertexHandle best;
    double d = 1e300;
    for (auto v : m.vertices())
      if ((to_eigen(m.point(v)) - p).norm() < d) d = (to_eigen(m.point(v)) - p).norm(), best = v;
    return best;
  };
  // T loop at x = -0.5 (left/central), U loop at x = 0 (left/right), both in boundary order.
  std::vector<VertexHandle> tl = {nearest(*t.mesh, {-0.5, 2, 0.5}), nearest(*t.mesh, {-0.5, 3, 0.5}), nearest(*t.mesh, {-0.5, 3, -0.5}),
                                  nearest(*t.mesh, {-0.5, 2, -0.5})};
  std::vector<VertexHandle> ul = {nearest(*u.mesh, {0, 0, 0.5}), nearest(*u.mesh, {0, 1, 0.5}), nearest(*u.mesh, {0, 1, -0.5}),
                                  nearest(*u.mesh, {0, 0, -0.5})};
  LayoutInput in{t.mesh.get(), faces_of(t, 0), u.mesh.get(), faces_of(u, 0), {}, "left"};
  auto rotated = ul;
  std::rotate(rotated.begin(), rotated.begin() + 2, rotated.end());
  in.pairs.push_back({{FeatureType::kLoop, tl}, {FeatureType::kLoop, rotated}, "loop"});
  for (int k = 0; k < 4; ++k) in.pairs.push_back(vertex_pair(tl[k], ul[k]));
  in.pairs.push_back(vertex_pair(nearest(*t.mesh, {-1.5, 3, 0.5}), nearest(*u.mesh, {-0.5, 3, 0.5})));
  const auto l = build_compatible_layouts(in);
  expect_valid(l);
  for (size_t s = 0; s < l.source.sides.size(); ++s) {
    EXPECT_EQ(l.source.sides[s].path.front(), l.source.nodes[l.source.sides[s].from]);
    EXPECT_EQ(l.target.sides[s].path.front(), l.target.nodes[l.target.sides[s].from]);
    EXPECT_EQ(l.target.sides[s].path.back(), l.target.nodes[l.target.sides[s].to]);
  }
}
