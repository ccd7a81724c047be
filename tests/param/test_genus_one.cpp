// A genus-1 pair (issue 6): two tori of different tessellations and proportions, each decomposed into
// two half rings joined by two connections (thesis Fig 6.5, 4.17: components of genus 0 with several
// connections between the same two components). The meta-mesh must be closed, manifold, genus 1 and
// exact at both ends.
#include <gtest/gtest.h>

#include "core/decomposition/decomposition.h"
#include "core/mesh/load.h"
#include "core/mesh/shapes.h"
#include "core/param/build.h"
#include "core/param/fidelity.h"

using namespace mm;

namespace {

struct Halves {
  LoadedMesh mesh;
  std::unique_ptr<Decomposition> d;
};

// Labels the faces by the sign of y of their centroid: two half rings ("east" y < 0 nominally —
// the names only matter for messages).
Halves halves(const std::string& obj) {
  Halves h{load_mesh_from_memory(obj, MeshFormat::kObj, "torus.obj"), nullptr};
  std::vector<int> labels;
  for (auto f : h.mesh.mesh->faces()) labels.push_back(face_centroid(*h.mesh.mesh, f).y() > 0 ? 0 : 1);
  h.d = std::make_unique<Decomposition>(h.mesh.mesh, labels, std::vector<std::string>{"north", "south"});
  return h;
}

// The loop vertex farthest along `dir`; ties (within 1e-9) go to the smallest vertex index, so that
// both components beside a shared loop pick the same vertex whatever order they walk the loop in.
VertexHandle extreme(const TriMesh& m, const std::vector<VertexHandle>& loop, const Eigen::Vector3d& dir) {
  VertexHandle best;
  double bd = -1e300;
  for (auto v : loop) {
    const double d = to_eigen(m.point(v)).dot(dir);
    if (d > bd + 1e-9 || (d > bd - 1e-9 && v.idx() < best.idx())) bd = std::max(bd, d), best = v;
  }
  return best;
}

}  // namespace

TEST(GenusOne, TwoToriByHalves) {
  auto a = halves(torus_obj(24, 12, 3.0, 1.0));
  auto b = halves(torus_obj(31, 9, 3.5, 0.8));
  ASSERT_EQ(a.d->connections().size(), 2u);
  ASSERT_EQ(b.d->connections().size(), 2u);
  std::vector<PairJob> jobs;
  for (int c = 0; c < 2; ++c) {
    LayoutInput in{a.mesh.mesh.get(), a.d->faces_of(c), b.mesh.mesh.get(), b.d->faces_of(c), {}, c == 0 ? "north" : "south"};
    // The two boundary loops of each half, matched by the side of the ring they lie on (x > 0 / x < 0),
    // each with two vertex pairs: the outer and the top points of the tube's cross-section.
    const auto la = a.d->boundary_loops(c), lb = b.d->boundary_loops(c);
    ASSERT_EQ(la.size(), 2u);
    ASSERT_EQ(lb.size(), 2u);
    auto path = [](const Decomposition& d, const BoundaryLoop& l) {
      std::vector<VertexHandle> p;
      for (auto h : l.halfedges) p.push_back(d.mesh().from_vertex_handle(h));
      return p;
    };
    for (int side : {+1, -1}) {
      auto pick = [&](const Decomposition& d, const std::vector<BoundaryLoop>& ls) {
        for (const auto& l : ls) {
          const auto p = path(d, l);
          if (d.mesh().point(p[0])[0] * side > 0) return p;
        }
        return std::vector<VertexHandle>{};
      };
      const auto pa = pick(*a.d, la), pb = pick(*b.d, lb);
      ASSERT_FALSE(pa.empty());
      ASSERT_FALSE(pb.empty());
      in.pairs.push_back({{FeatureType::kLoop, pa}, {FeatureType::kLoop, pb}, "boundary"});
      for (const Eigen::Vector3d dir : {Eigen::Vector3d(side, 0, 0), Eigen::Vector3d(0, 0, 1)})
        in.pairs.push_back({{FeatureType::kVertex, {extreme(a.d->mesh(), pa, dir)}}, {FeatureType::kVertex, {extreme(b.d->mesh(), pb, dir)}}, ""});
    }
    jobs.push_back({c, in});
  }
  const auto result = build_meta_mesh(*a.mesh.mesh, *b.mesh.mesh, jobs, {});
  const auto check = check_meta_mesh(result.meta, *a.mesh.mesh, *b.mesh.mesh);
  EXPECT_TRUE(check.closed);
  EXPECT_TRUE(check.manifold);
  EXPECT_EQ(check.genus, 1);
  EXPECT_EQ(result.stats.flipped_triangles, 0);
  EXPECT_LE(check.source_max_distance, 1e-9);
  EXPECT_LE(check.target_max_distance, 1e-9);
  EXPECT_NEAR(check.source_area, total_area(*a.mesh.mesh), 1e-9 * total_area(*a.mesh.mesh));
  EXPECT_NEAR(check.target_area, total_area(*b.mesh.mesh), 1e-9 * total_area(*b.mesh.mesh));
  EXPECT_EQ(check.degenerate_source, 0);
  EXPECT_EQ(check.degenerate_target, 0);
}
