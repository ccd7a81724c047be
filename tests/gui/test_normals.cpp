// Crease-aware shading normals (gui/renderer: corner_normals, issue 16): a box stays flat on every
// face however it is triangulated, a round surface stays smooth, a zero-area face gets a normal.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/mesh/load.h"
#include "core/mesh/shapes.h"
#include "gui/renderer.h"

using namespace mm;
using namespace mm::gui;

namespace {

Eigen::Vector3d eigen(const glm::vec3& v) { return {v.x, v.y, v.z}; }

}  // namespace

TEST(CornerNormals, ABoxIsFlatOnEveryFaceEvenWithLongThinTriangles) {
  // The unit cube, its top face split into slivers fanning from one corner (as the meta-mesh cuts a
  // box face): every corner of every face carries exactly that face's normal.
  std::vector<Eigen::Vector3d> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  std::vector<std::array<int, 3>> faces = {{0, 2, 1}, {0, 3, 2}, {0, 1, 5}, {0, 5, 4}, {1, 2, 6}, {1, 6, 5},
                                           {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  // Top (z = 1): points along the edge 5-6 and a fan from 4 to them.
  int previous = 5;
  for (int i = 1; i <= 20; ++i) {
    const int v = i == 20 ? 6 : static_cast<int>(p.size());
    if (i < 20) p.push_back({1, i / 20.0, 1});
    faces.push_back({4, previous, v});
    previous = v;
  }
  faces.push_back({4, 6, 7});
  const auto normals = corner_normals(p, faces, MeshGpu::kCreaseDegrees);
  ASSERT_EQ(normals.size(), 3 * faces.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto& t = faces[f];
    const Eigen::Vector3d face = (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).normalized();
    for (int k = 0; k < 3; ++k) EXPECT_NEAR((eigen(normals[3 * f + k]) - face).norm(), 0, 1e-6) << "face " << f << " corner " << k;
  }
}

TEST(CornerNormals, ASphereIsSmooth) {
  const auto sphere = load_mesh_from_memory(sphere_obj(24, 32), MeshFormat::kObj, "sphere.obj");
  std::vector<Eigen::Vector3d> p(sphere.mesh->n_vertices());
  for (auto v : sphere.mesh->vertices()) p[v.idx()] = to_eigen(sphere.mesh->point(v));
  const auto faces = triangle_indices(*sphere.mesh);
  const auto normals = corner_normals(p, faces, MeshGpu::kCreaseDegrees);
  // The normal at a corner is nearly the radial direction, the same for every face around a vertex.
  for (size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) EXPECT_GT(eigen(normals[3 * f + k]).dot(p[faces[f][k]].normalized()), 0.995);
}

TEST(CornerNormals, AZeroAreaFaceTakesTheSmoothNormal) {
  // Two triangles of a flat square and a zero-area triangle on their shared edge's end.
  const std::vector<Eigen::Vector3d> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}};
  const std::vector<std::array<int, 3>> faces = {{0, 1, 2}, {0, 2, 3}, {0, 4, 1}};
  const auto normals = corner_normals(p, faces, MeshGpu::kCreaseDegrees);
  // Its corners on the square take the square's normal; the one only it has, some unit normal.
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(eigen(normals[6 + k]).norm(), 1.0, 1e-6);
  EXPECT_NEAR(normals[6].z, 1.0, 1e-6);
  EXPECT_NEAR(normals[8].z, 1.0, 1e-6);
}
