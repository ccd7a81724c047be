#include <gtest/gtest.h>

#include "core/mesh/load.h"
#include "core/mesh/paths.h"
#include "core/mesh/shapes.h"

using namespace mm;

TEST(ShortestPath, AroundACylinderFollowsTheRing) {
  const auto m = load_mesh_from_memory(cylinder_obj(2, 12), MeshFormat::kObj, "cylinder.obj");
  const auto& mesh = *m.mesh;
  // Vertices 0 and 6 are opposite on the bottom ring; the path may cross the cap's centre.
  const auto path = shortest_path(mesh, mesh.vertex_handle(0), mesh.vertex_handle(6), edge_length_cost(mesh));
  ASSERT_GE(path.size(), 2u);
  EXPECT_EQ(path.front().idx(), 0);
  EXPECT_EQ(path.back().idx(), 6);
  EXPECT_NEAR(path_cost(mesh, path, edge_length_cost(mesh)), 2.0, 1e-12);  // through the cap centre
  // Forbid the cap: the path must go around the ring, half the 12-gon's perimeter.
  const auto ring = shortest_path(mesh, mesh.vertex_handle(0), mesh.vertex_handle(6), edge_length_cost(mesh),
                                  [&](EdgeHandle e) {
                                    auto h = mesh.halfedge_handle(e, 0);
                                    return mesh.to_vertex_handle(h).idx() < 36 && mesh.from_vertex_handle(h).idx() < 36;
                                  });
  EXPECT_NEAR(path_cost(mesh, ring, edge_length_cost(mesh)), 6 * 2 * std::sin(M_PI / 12), 1e-12);
}

TEST(ShortestPath, SetToSetPicksTheClosestPair) {
  const auto m = load_mesh_from_memory(sphere_obj(8, 16), MeshFormat::kObj, "sphere.obj");
  const auto& mesh = *m.mesh;
  const auto cost = edge_length_cost(mesh);
  std::vector<VertexHandle> a = {mesh.vertex_handle(1), mesh.vertex_handle(40)}, b = {mesh.vertex_handle(9), mesh.vertex_handle(100)};
  const auto best = shortest_path(mesh, a, b, cost);
  double brute = 1e300;
  for (auto x : a)
    for (auto y : b) brute = std::min(brute, path_cost(mesh, shortest_path(mesh, x, y, cost), cost));
  EXPECT_NEAR(path_cost(mesh, best, cost), brute, 1e-12);
}

TEST(ShortestPath, UnreachableGivesEmpty) {
  const auto m = load_mesh_from_memory(sphere_obj(4, 6), MeshFormat::kObj, "sphere.obj");
  const auto path = shortest_path(*m.mesh, m.mesh->vertex_handle(0), m.mesh->vertex_handle(5), edge_length_cost(*m.mesh),
                                  [](EdgeHandle) { return false; });
  EXPECT_TRUE(path.empty());
}
