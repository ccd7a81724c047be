// Components, boundaries and connectivity graphs of the demo meshes (Foundation issue: "components,
// boundaries and graphs of T, U, cow and triceratops (counts asserted)").
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <set>

#include "core/mesh/shapes.h"
#include "core/project/document.h"
#include "tests/support.h"

using namespace mm;

namespace {

// Invariants every decomposition must satisfy: boundary loops are closed chains of halfedges with
// the component on their left; every connection's halfedges separate exactly its two components.
void expect_consistent(const Decomposition& d) {
  const auto& mesh = d.mesh();
  for (const auto& c : d.components()) {
    for (const auto& loop : d.boundary_loops(c.id)) {
      ASSERT_FALSE(loop.halfedges.empty());
      for (size_t i = 0; i < loop.halfedges.size(); ++i) {
        const auto h = loop.halfedges[i], next = loop.halfedges[(i + 1) % loop.halfedges.size()];
        EXPECT_EQ(d.component_of(mesh.face_handle(h)), c.id) << "component must be on the left";
        EXPECT_EQ(mesh.to_vertex_handle(h), mesh.from_vertex_handle(next)) << "loop must be a chain";
      }
    }
  }
  for (const auto& conn : d.connections()) {
    EXPECT_LT(conn.a, conn.b);
    for (auto h : conn.halfedges) {
      EXPECT_EQ(d.component_of(mesh.face_handle(h)), conn.a);
      EXPECT_EQ(d.component_of(mesh.opposite_face_handle(h)), conn.b);
    }
  }
}

std::set<std::pair<std::string, std::string>> graph(const Decomposition& d) {
  std::set<std::pair<std::string, std::string>> g;
  for (const auto& c : d.connections()) g.insert({d.find(c.a)->name, d.find(c.b)->name});
  return g;
}

}  // namespace

TEST(Components, TGroupsAndConnections) {
  const auto m = MeshModel::load(test::asset("T.obj"));
  const auto& d = m.decomposition;
  ASSERT_EQ(d.components().size(), 3u);
  EXPECT_EQ(d.components()[0].name, "left");
  EXPECT_EQ(d.components()[1].name, "central");
  EXPECT_EQ(d.components()[2].name, "right");
  ASSERT_EQ(d.connections().size(), 2u);
  for (const auto& c : d.connections()) {
    EXPECT_TRUE(c.closed);
    EXPECT_EQ(c.halfedges.size(), 4u) << "the bar's square cross-section";
  }
  EXPECT_EQ(graph(d), (std::set<std::pair<std::string, std::string>>{{"left", "central"}, {"central", "right"}}));
  const auto central = d.stats(d.require("central").id);
  EXPECT_EQ(central.triangles, 16);
  EXPECT_EQ(central.boundaries, 2);
  EXPECT_EQ(central.genus, 0);
  EXPECT_NEAR(central.area, 12.0, 1e-12);
  EXPECT_EQ(d.stats(d.require("left").id).triangles, 10);
  EXPECT_TRUE(d.problems().empty());
  expect_consistent(d);
}

TEST(Components, UGroupsAndConnection) {
  const auto m = MeshModel::load(test::asset("U.obj"));
  const auto& d = m.decomposition;
  ASSERT_EQ(d.components().size(), 2u);
  ASSERT_EQ(d.connections().size(), 1u);
  EXPECT_EQ(d.connections()[0].halfedges.size(), 4u);
  EXPECT_TRUE(d.connections()[0].closed);
  EXPECT_EQ(d.stats(d.require("left").id).triangles, 162);
  EXPECT_EQ(d.stats(d.require("right").id).triangles, 162);
  expect_consistent(d);
}

TEST(Components, CowTriceratopsDemoDecomposition) {
  MM_REQUIRE_DEMO_MESHES();
  const auto doc = Document::open(test::asset("cow-triceratops.mmproj"));
  const auto& cow = doc.model(Side::kSource).decomposition;
  const auto& tri = doc.model(Side::kTarget).decomposition;
  // The thesis's components (Fig 3.1, 4.10): cow head, body, tail, four legs, two ears, two horns,
  // four teats; triceratops head, body, tail, four legs, two horns.
  std::set<std::string> cow_names, tri_names;
  for (const auto& c : cow.components()) cow_names.insert(c.name);
  for (const auto& c : tri.components()) tri_names.insert(c.name);
  EXPECT_EQ(cow_names, (std::set<std::string>{"head", "body", "tail", "leg-front-left", "leg-front-right", "leg-back-left",
                                              "leg-back-right", "ear-left", "ear-right", "horn-left", "horn-right",
                                              "teat-front-left", "teat-front-right", "teat-back-left", "teat-back-right"}));
  EXPECT_EQ(tri_names, (std::set<std::string>{"head", "body", "tail", "leg-front-left", "leg-front-right", "leg-back-left",
                                              "leg-back-right", "horn-left", "horn-right"}));
  // Tree-shaped graphs: one closed connection per attached part.
  EXPECT_EQ(cow.connections().size(), 14u);
  EXPECT_EQ(tri.connections().size(), 8u);
  for (const auto* d : {&cow, &tri}) {
    for (const auto& c : d->connections()) EXPECT_TRUE(c.closed);
    for (const auto& c : d->components()) {
      const auto s = d->stats(c.id);
      EXPECT_EQ(s.genus, 0) << c.name;
      EXPECT_EQ(s.pieces, 1) << c.name;
      EXPECT_GT(s.triangles, 30) << c.name;
    }
    EXPECT_TRUE(d->problems().empty());
    expect_consistent(*d);
  }
  EXPECT_EQ(cow.stats(cow.require("body").id).boundaries, 10);  // head, four legs, tail, four teats
  EXPECT_EQ(cow.stats(cow.require("head").id).boundaries, 5);   // body, two ears, two horns
  EXPECT_EQ(tri.stats(tri.require("body").id).boundaries, 6);   // head, four legs, tail
  EXPECT_EQ(tri.stats(tri.require("head").id).boundaries, 3);   // body, two horns
  EXPECT_EQ(cow.neighbours(cow.require("head").id).size(), 5u);
  // Mirror-symmetric parts are mirror images: the left and right legs have equal triangle counts.
  EXPECT_EQ(cow.stats(cow.require("leg-front-left").id).triangles, cow.stats(cow.require("leg-front-right").id).triangles);
  EXPECT_EQ(tri.stats(tri.require("horn-left").id).triangles, tri.stats(tri.require("horn-right").id).triangles);
  // Sides: every "left" part lies at negative z (the animals face +x with y up).
  for (const auto* d : {&cow, &tri})
    for (const auto& c : d->components())
      if (c.name.ends_with("-left")) EXPECT_LT(d->stats(c.id).centroid.z(), 0) << c.name;
}

TEST(Components, PrincipalAxesOfABarFollowItsLength) {
  const auto m = MeshModel::load(test::asset("T.obj"));
  const auto s = m.decomposition.stats(m.decomposition.require("left").id);
  // left is a 1 x 1 x 1 block, open on one side; its centroid sits off-centre toward the closed end.
  EXPECT_NEAR(s.centroid.y(), 2.5, 1e-12);
  EXPECT_LT(s.centroid.x(), -1.0);
  EXPECT_NEAR(s.axes.determinant(), 1.0, 1e-9);
  EXPECT_GE(s.spread[0], s.spread[1]);
  EXPECT_GE(s.spread[1], s.spread[2]);
}

// all_stats (one pass, on two threads from 200k faces; issue 19) gives exactly what stats gives
// component by component, also for a component in two pieces and for a genus-1 one.
TEST(ComponentStats, AllAtOnceEqualsOneByOne) {
  for (const auto& [text, rings] : {std::pair{sphere_obj(300, 400), 300}, std::pair{torus_obj(40, 30), 40}}) {
    const auto loaded = load_mesh_from_memory(text, MeshFormat::kObj, "shape.obj");
    const auto& mesh = *loaded.mesh;
    // Bands by height, the middle band's label also given to the top cap (two pieces).
    std::vector<int> labels(mesh.n_faces());
    for (auto f : mesh.faces()) {
      const double z = face_centroid(mesh, f).z();
      labels[f.idx()] = z > 0.8 ? 2 : z > 0.3 ? 1 : z > -0.3 ? 2 : 3;
    }
    const Decomposition d(loaded.mesh, labels, {"a", "b", "c", "d"});
    const auto all = d.all_stats();
    ASSERT_EQ(all.size(), d.components().size());
    for (size_t i = 0; i < all.size(); ++i) {
      const auto one = d.stats(d.components()[i].id);
      SCOPED_TRACE(d.components()[i].name);
      EXPECT_EQ(all[i].triangles, one.triangles);
      EXPECT_EQ(all[i].area, one.area);
      EXPECT_EQ(all[i].centroid, one.centroid);
      EXPECT_EQ(all[i].axes, one.axes);
      EXPECT_EQ(all[i].genus, one.genus);
      EXPECT_EQ(all[i].boundaries, one.boundaries);
      EXPECT_EQ(all[i].pieces, one.pieces);
    }
    if (mesh.n_faces() >= 200000) {
      EXPECT_EQ(d.stats(d.require("c").id).pieces, 2);
      EXPECT_EQ(d.problems(all), d.problems());
      EXPECT_EQ(d.problems().size(), 1u);
    }
  }
}
