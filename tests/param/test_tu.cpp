// The T-U meta-mesh from hand-made local features (so that this stage is tested independently of
// core/local): left-T with left-U and right-T with right-U, their boundary loops paired vertex by
// vertex with the arm's top at the U's inner side (the orientation-preserving choice), a tip pair,
// and central-T without counterpart between them (thesis Fig 4.20, 4.23).
#include <gtest/gtest.h>

#include <set>

#include "core/param/build.h"
#include "core/param/fidelity.h"
#include "core/project/pipeline.h"
#include "tests/support.h"

using namespace mm;

namespace {

VertexHandle nearest(const TriMesh& m, const Eigen::Vector3d& p) {
  VertexHandle best;
  double d = 1e300;
  for (auto v : m.vertices())
    if ((to_eigen(m.point(v)) - p).norm() < d) d = (to_eigen(m.point(v)) - p).norm(), best = v;
  return best;
}

std::vector<VertexHandle> loop_of(const Decomposition& d, ComponentId c) {
  std::vector<VertexHandle> out;
  const auto loops = d.boundary_loops(c);
  for (auto h : loops.at(0).halfedges) out.push_back(d.mesh().from_vertex_handle(h));
  return out;
}

}  // namespace

TEST(MetaMeshTU, ClosedManifoldAndExactAtBothEnds) {
  const auto doc = Document::open(test::asset("T-U.mmproj"));
  const auto global = compute_global(doc);
  const auto& S = doc.model(Side::kSource).decomposition;
  const auto& T = doc.model(Side::kTarget).decomposition;
  std::vector<PairJob> pairs;
  std::vector<NullJob> nulls;
  for (size_t n = 0; n < global.common.nodes.size(); ++n) {
    const auto& node = global.common.nodes[n];
    if (node.null()) {
      ASSERT_EQ(node.source.size(), 1u);
      nulls.push_back({static_cast<int>(n), Side::kSource, S.faces_of(node.source[0]), "central"});
      continue;
    }
    const std::string name = S.find(node.source[0])->name;
    const double x = name == "left" ? -1 : 1;
    LayoutInput in{&S.mesh(), S.faces_of(node.source[0]), &T.mesh(), T.faces_of(node.target[0]), {}, name};
    in.pairs.push_back({{FeatureType::kLoop, loop_of(S, node.source[0])}, {FeatureType::kLoop, loop_of(T, node.target[0])}, ""});
    auto vertex_pair = [&](Eigen::Vector3d s, Eigen::Vector3d t) {
      in.pairs.push_back({{FeatureType::kVertex, {nearest(S.mesh(), s)}}, {FeatureType::kVertex, {nearest(T.mesh(), t)}}, ""});
    };
    for (double z : {0.5, -0.5}) {
      vertex_pair({x * 0.5, 3, z}, {0, 1, z});
      vertex_pair({x * 0.5, 2, z}, {0, 0, z});
    }
    vertex_pair({x * 1.5, 3, 0.5}, {x * 0.5, 3, 0.5});
    pairs.push_back({static_cast<int>(n), in});
  }
  ASSERT_EQ(pairs.size(), 2u);
  ASSERT_EQ(nulls.size(), 1u);
  const auto result = build_meta_mesh(S.mesh(), T.mesh(), pairs, nulls);
  EXPECT_EQ(result.stats.flipped_triangles, 0);
  const auto check = check_meta_mesh(result.meta, S.mesh(), T.mesh());
  EXPECT_TRUE(check.closed);
  EXPECT_TRUE(check.manifold);
  EXPECT_EQ(check.genus, 0);
  EXPECT_LE(check.source_max_distance, 1e-9);
  EXPECT_LE(check.target_max_distance, 1e-9);
  EXPECT_NEAR(check.source_area, total_area(S.mesh()), 1e-9 * total_area(S.mesh()));
  EXPECT_NEAR(check.target_area, total_area(T.mesh()), 1e-9 * total_area(T.mesh()));
  EXPECT_EQ(check.degenerate_source, 0);
  // Central-T shrinks away: at frame 1 all its triangles lie on the U's middle loop.
  int central_faces = 0;
  for (size_t f = 0; f < result.meta.n_faces(); ++f) central_faces += global.common.nodes[result.meta.face_component[f]].null();
  EXPECT_EQ(check.degenerate_target, central_faces);
  std::set<int> source_vertices, target_vertices;
  for (size_t v = 0; v < result.meta.n_vertices(); ++v) {
    if (result.meta.source_vertex[v] >= 0) source_vertices.insert(result.meta.source_vertex[v]);
    if (result.meta.target_vertex[v] >= 0) target_vertices.insert(result.meta.target_vertex[v]);
  }
  EXPECT_EQ(source_vertices.size(), S.mesh().n_vertices());
  EXPECT_EQ(target_vertices.size(), T.mesh().n_vertices());
}
