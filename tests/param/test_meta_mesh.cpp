// The meta-mesh of a pair of whole meshes: closed, manifold, genus 0; every original vertex of both
// meshes present; frame 0 on the source surface and frame 1 on the target surface.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>
#include <set>

#include "core/mesh/load.h"
#include "core/mesh/shapes.h"
#include "core/param/meta_mesh_builder.h"

using namespace mm;

namespace {

std::vector<FaceHandle> all_faces(const TriMesh& m) {
  std::vector<FaceHandle> f;
  for (auto fh : m.faces()) f.push_back(fh);
  return f;
}

double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
  // Distance to the plane when the projection is inside, else to the edges.
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const Eigen::Vector3d q = p - n.dot(p - a) / n.squaredNorm() * n;
  auto inside = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& y) { return (y - x).cross(q - x).dot(n) >= 0; };
  if (inside(a, b) && inside(b, c) && inside(c, a)) return (p - q).norm();
  auto seg = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
    const double t = std::clamp((p - x).dot(y - x) / (y - x).squaredNorm(), 0.0, 1.0);
    return (p - (x + t * (y - x))).norm();
  };
  return std::min({seg(a, b), seg(b, c), seg(c, a)});
}

double max_distance_to_surface(const std::vector<Eigen::Vector3d>& points, const TriMesh& m) {
  double worst = 0;
  for (const auto& p : points) {
    double best = 1e300;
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

}  // namespace

TEST(MetaMesh, TwoSpheresWithFeatureVertices) {
  const auto a = load_mesh_from_memory(sphere_obj(7, 11), MeshFormat::kObj, "a.obj");
  const auto b = load_mesh_from_memory(cylinder_obj(3, 13), MeshFormat::kObj, "b.obj");
  LayoutInput in{a.mesh.get(), all_faces(*a.mesh), b.mesh.get(), all_faces(*b.mesh), {}, "pair"};
  // Poles and four equatorial directions.
  std::vector<Eigen::Vector3d> dirs = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  for (const auto& d : dirs) {
    auto best = [&](const TriMesh& m) {
      VertexHandle bv;
      double bd = -1e9;
      for (auto v : m.vertices()) {
        const double s = to_eigen(m.point(v)).normalized().dot(d);
        if (s > bd) bd = s, bv = v;
      }
      return bv;
    };
    in.pairs.push_back({{FeatureType::kVertex, {best(*a.mesh)}}, {FeatureType::kVertex, {best(*b.mesh)}}, ""});
  }
  const auto layouts = build_compatible_layouts(in);
  MetaMeshBuilder builder(*a.mesh, *b.mesh);
  builder.add_pair(0, layouts, "pair");
  const auto meta = builder.finish();
  EXPECT_EQ(builder.stats().flipped_triangles, 0);
  const auto topo = topology_summary(meta.mesh);
  EXPECT_TRUE(topo.closed());
  EXPECT_EQ(topo.genus, 0);
  EXPECT_EQ(topo.pieces, 1);
  std::set<int> sv, tv;
  for (size_t v = 0; v < meta.n_vertices(); ++v) {
    if (meta.source_vertex[v] >= 0) sv.insert(meta.source_vertex[v]);
    if (meta.target_vertex[v] >= 0) tv.insert(meta.target_vertex[v]);
  }
  EXPECT_EQ(sv.size(), a.mesh->n_vertices()) << "every source vertex survives";
  EXPECT_EQ(tv.size(), b.mesh->n_vertices()) << "every target vertex survives";
  const double diag_a = bounding_box_diagonal(*a.mesh), diag_b = bounding_box_diagonal(*b.mesh);
  EXPECT_LT(max_distance_to_surface(meta.source_position, *a.mesh), 1e-9 * diag_a);
  EXPECT_LT(max_distance_to_surface(meta.target_position, *b.mesh), 1e-9 * diag_b);
  // Total areas equal.
  TriMesh frame = meta.mesh;
  for (size_t v = 0; v < meta.n_vertices(); ++v) frame.set_point(frame.vertex_handle(static_cast<int>(v)), to_om(meta.target_position[v]));
  EXPECT_NEAR(total_area(meta.mesh), total_area(*a.mesh), 1e-9 * total_area(*a.mesh));
  EXPECT_NEAR(total_area(frame), total_area(*b.mesh), 1e-9 * total_area(*b.mesh));
}
