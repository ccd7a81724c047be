// Automatic alignment (issue 18, item 1; core/align/align.h).
#include <gtest/gtest.h>

#include <cmath>

#include "core/align/align.h"
#include "core/mesh/load.h"
#include "tests/param/peer_pairs.h"
#include "tests/support.h"

namespace mm {
namespace {

// `mesh` with every point moved by `p`.
TriMesh moved(const TriMesh& mesh, const Placement& p) {
  TriMesh out = mesh;
  for (auto v : out.vertices()) out.set_point(v, to_om(p.apply(to_eigen(out.point(v)))));
  return out;
}

Placement turn(double degrees, const Eigen::Vector3d& axis, double scale, const Eigen::Vector3d& t) {
  Placement p;
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(degrees * M_PI / 180, axis.normalized()));
  p.scale = scale;
  p.translation = t;
  return p;
}

TEST(Align, PeerExperiment) {
  const auto pairs = test_peer::peer_pairs();
  if (pairs.empty()) GTEST_SKIP() << "no peer pairs";
  for (const auto& pair : pairs) {
    const auto s = load_mesh(pair.project.source.mesh), t = load_mesh(pair.project.target.mesh);
    const Placement t75 = turn(75, {1, 2, 0.5}, 3.0, {5, -2, 1});
    const TriMesh turned = moved(*t.mesh, t75);
    for (int k = 0; k < 2; ++k) {
      const TriMesh& tm = k ? turned : *t.mesh;
      const auto a = align_meshes(*s.mesh, tm, k ? t75 : Placement{});
      double sum = 0, sum0 = 0;
      for (const auto& f : pair.project.features) {
        const auto ps = to_eigen(s.mesh->point(s.mesh->vertex_handle(s.vertex_of_file_index[f.source.vertices[0]])));
        const auto pt = to_eigen(t.mesh->point(t.mesh->vertex_handle(t.vertex_of_file_index[f.target.vertices[0]])));
        sum += (a.placement.apply(pt) - ps).norm();
        sum0 += (pt - ps).norm();
      }
      std::printf("%s %s: before %.4f after %.4f angle %.1f scale %.3f landmarks %.4f (files %.4f)\n", pair.name.c_str(),
                  k ? "turned" : "as is", a.distance_before, a.distance_after, a.rotation_degrees, a.placement.scale,
                  sum / pair.project.features.size() / bounding_box_diagonal(*s.mesh), sum0 / pair.project.features.size() / bounding_box_diagonal(*s.mesh));
    }
  }
}

}  // namespace
}  // namespace mm
