// Low-distortion patch maps (issue 15; core/param/distortion.h): the optimiser spreads a crowded map
// towards the isometry without ever folding it, follows a reference map, the peer's distortion
// figure is 1 for a similarity, and the SHREC'07 fourleg pairs whose maps used to fold morph.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/mesh/load.h"
#include "core/mesh/shapes.h"
#include "core/param/distortion.h"
#include "core/param/meta_mesh.h"
#include "core/project/document.h"
#include "core/project/morph.h"
#include "peer_pairs.h"

using namespace mm;

namespace {

// A flat disk of `rings` rings around a centre vertex, `segments` vertices per ring, the outer ring
// first (so that it can be held fixed), with its map: the same points with the radius warped by
// r -> r^power, which crowds the centre (and keeps every triangle counter-clockwise).
struct Disk {
  std::vector<std::array<int, 3>> triangles;
  std::vector<Eigen::Vector3d> points;
  Eigen::MatrixX2d warped;
  int boundary = 0;
};

Disk make_disk(int rings, int segments, double power) {
  Disk d;
  // Vertex (ring i, j) for i = rings (outer) down to 1, then the centre.
  auto id = [&](int i, int j) { return (rings - i) * segments + (j % segments); };
  for (int i = rings; i >= 1; --i)
    for (int j = 0; j < segments; ++j) {
      const double r = static_cast<double>(i) / rings, a = 2 * M_PI * j / segments;
      d.points.emplace_back(r * std::cos(a), r * std::sin(a), 0);
    }
  const int centre = static_cast<int>(d.points.size());
  d.points.emplace_back(0, 0, 0);
  d.boundary = segments;
  for (int j = 0; j < segments; ++j) d.triangles.push_back({centre, id(1, j), id(1, j + 1)});
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      d.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      d.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  d.warped.resize(static_cast<Eigen::Index>(d.points.size()), 2);
  for (size_t v = 0; v < d.points.size(); ++v) {
    const double r = d.points[v].head<2>().norm();
    const double s = r > 0 ? std::pow(r, power) / r : 0.0;
    d.warped.row(static_cast<Eigen::Index>(v)) << d.points[v].x() * s, d.points[v].y() * s;
  }
  return d;
}

bool all_counter_clockwise(const std::vector<std::array<int, 3>>& triangles, const Eigen::MatrixX2d& uv) {
  for (const auto& t : triangles) {
    const Eigen::Vector2d a = uv.row(t[0]), b = uv.row(t[1]), c = uv.row(t[2]);
    if (!((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x() > 0)) return false;
  }
  return true;
}

}  // namespace

TEST(MinimiseDistortion, SpreadsACrowdedMapTowardsTheIsometryWithoutFolding) {
  // The surface is the flat disk itself and the boundary is where it belongs: the best map is the
  // identity, of energy 4 (|J|^2 + |J^-1|^2 = 2 + 2).
  auto d = make_disk(12, 24, 4.0);
  Eigen::MatrixX2d uv = d.warped;
  ASSERT_TRUE(all_counter_clockwise(d.triangles, uv));
  const auto r = minimise_distortion(d.triangles, d.points, d.boundary, uv);
  EXPECT_TRUE(r.injective);
  EXPECT_GT(r.initial_energy, 100.0);  // the centre is crowded 1e4 times in area
  EXPECT_LT(r.final_energy, 4.05);
  EXPECT_NEAR(symmetric_dirichlet(d.triangles, d.points, uv), r.final_energy, 1e-9);
  EXPECT_TRUE(all_counter_clockwise(d.triangles, uv));
  // The boundary did not move.
  EXPECT_EQ((uv.topRows(d.boundary) - d.warped.topRows(d.boundary)).cwiseAbs().maxCoeff(), 0.0);
}

TEST(MinimiseDistortion, RefusesToMoveAMapThatIsNotInjective) {
  auto d = make_disk(4, 8, 1.0);
  Eigen::MatrixX2d uv = d.warped;
  uv.row(d.boundary) << -0.9, 0.0;  // an inner-ring vertex thrown across the centre
  const Eigen::MatrixX2d before = uv;
  const auto r = minimise_distortion(d.triangles, d.points, d.boundary, uv);
  EXPECT_FALSE(r.injective);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ((uv - before).cwiseAbs().maxCoeff(), 0.0);
}

TEST(MinimiseDistortion, FollowsAReferenceMap) {
  // The reference maps the same flat disk with the radius squared. On its own the optimiser would
  // make the map the identity; following the reference, the composed map (surface -> disk ->
  // reference surface) is best as the identity, so the map becomes the reference's.
  const auto d = make_disk(10, 20, 3.0);
  const auto squared = make_disk(10, 20, 2.0).warped;
  const ReferenceMap reference(d.triangles, d.points, squared);
  Eigen::MatrixX2d uv = d.warped;
  const auto r = minimise_distortion(d.triangles, d.points, d.boundary, uv, {}, &reference);
  EXPECT_LT(r.final_energy, 4.1);
  EXPECT_LT((uv - squared).cwiseAbs().maxCoeff(), 0.02);
  EXPECT_TRUE(all_counter_clockwise(d.triangles, uv));

  Eigen::MatrixX2d alone = d.warped;
  minimise_distortion(d.triangles, d.points, d.boundary, alone);
  EXPECT_GT((alone - squared).cwiseAbs().maxCoeff(), 0.15);  // without the reference: near the identity
}

TEST(MapDistortion, IsOneForASimilarityAndLeavesNullComponentsOut) {
  const auto loaded = load_mesh_from_memory(sphere_obj(10, 16), MeshFormat::kObj, "s.obj");
  MetaMesh meta;
  meta.mesh = *loaded.mesh;
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (auto v : meta.mesh.vertices()) {
    const Eigen::Vector3d p(meta.mesh.point(v)[0], meta.mesh.point(v)[1], meta.mesh.point(v)[2]);
    meta.source_position.push_back(p);
    meta.target_position.push_back(2.5 * rotation * p + Eigen::Vector3d(1, -2, 3));
  }
  // Faces in the upper half belong to component 0, the others to a null component 1 that is
  // stretched badly at the target; it must not count.
  for (auto f : meta.mesh.faces()) {
    double z = 0;
    for (auto v : meta.mesh.fv_range(f)) z += meta.source_position[v.idx()].z();
    meta.face_component.push_back(z > 0 ? 0 : 1);
  }
  const auto similar = map_distortion(meta, {1, 1});
  EXPECT_NEAR(similar.mean, 1.0, 1e-9);
  EXPECT_NEAR(similar.max, 1.0, 1e-9);
  EXPECT_EQ(similar.near_degenerate, 0);
  EXPECT_EQ(similar.faces, static_cast<int>(meta.n_faces()));

  for (auto v : meta.mesh.vertices())
    if (meta.source_position[v.idx()].z() < -0.2) meta.target_position[v.idx()].z() *= 5;
  EXPECT_GT(map_distortion(meta, {1, 1}).max, 1.5);
  const auto judged = map_distortion(meta, {1, 0});
  EXPECT_LT(judged.faces, static_cast<int>(meta.n_faces()));
  EXPECT_NEAR(judged.mean, 1.0, 1e-9);  // the stretched faces are all in the null component
}

TEST(Project, MapsSettingRoundTripsAndABadValueIsRefused) {
  Project p;
  p.source.mesh = "a.obj";
  p.target.mesh = "b.obj";
  EXPECT_FALSE(project_to_json(p).contains("maps"));  // the default is not written
  EXPECT_EQ(p.maps, "low-distortion");  // the default since 2026-12-22 (docs/performance.md)
  p.maps = "harmonic";
  EXPECT_EQ(project_from_json(project_to_json(p), "x.mmproj").maps, "harmonic");
  auto j = project_to_json(p);
  j["maps"] = "conformal";
  try {
    project_from_json(j, "x.mmproj");
    FAIL() << "a bad maps value was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("x.mmproj: maps: unknown patch maps \"conformal\""), std::string::npos) << e.what();
  }
}

// SHREC'07 fourleg 383 (a boar) and 385 (a goat) used to be refused: a leg inside one patch was
// crowded below the exact grid (383) or below double precision (385), and the map folded. Every
// patch map is now spread before snapping; with low-distortion maps the distortion figure drops.
TEST(PeerPairs, FourlegPairsWhoseMapsFoldedNowMorph) {
  const auto pairs = test_peer::peer_pairs();
  if (pairs.empty()) GTEST_SKIP() << "skipped: needs " << test_peer::peer_folder() << "/PAIRS.tsv (the peer benchmark)";
  int checked = 0;
  for (const auto& pair : pairs) {
    if (pair.name != "fourleg_star_381_383" && pair.name != "fourleg_star_381_385") continue;
    SCOPED_TRACE(pair.name);
    ++checked;
    std::vector<double> figure;
    for (const char* maps : {"harmonic", "low-distortion"}) {
      Project project = pair.project;
      project.maps = maps;
      const auto doc = Document::from_project(project, test_peer::peer_folder(), pair.name);
      const auto stage = compute_morph(doc);
      EXPECT_EQ(stage.result.stats.flipped_triangles, 0);
      EXPECT_TRUE(stage.refused.empty());
      std::vector<char> judged;
      for (const auto& n : stage.global.common.nodes) judged.push_back(!n.null());
      figure.push_back(map_distortion(stage.result.meta, judged).mean);
      EXPECT_TRUE(std::isfinite(figure.back()));
    }
    if (pair.name == "fourleg_star_381_383") EXPECT_LT(figure[1], 0.6 * figure[0]);  // 2026-12-19: 8.9 -> 3.8
  }
  EXPECT_EQ(checked, 2);
}

// The default maps (low-distortion: the target maps optimised against the source maps, then the
// source maps against the target maps) on the default remesh, judged by the peer's figure (issue
// 15): the median over the peer pairs is at most 2.5. On 381/382 and 381/383 the cow's horns and
// udder, which the source maps squeezed into spots of the disk smaller than any target triangle,
// gave faces of distortion 7000 to 190000 (means 6.0 and 32.8 with harmonic maps, 4.3 and 5.2 with
// the target maps alone optimised); they are spread now.
TEST(PeerPairs, DefaultMapsKeepTheMedianDistortionAtMostTwoAndAHalf) {
  const auto pairs = test_peer::peer_pairs();
  if (pairs.empty()) GTEST_SKIP() << "skipped: needs " << test_peer::peer_folder() << "/PAIRS.tsv (the peer benchmark)";
  std::vector<double> figures;
  for (const auto& pair : pairs) {
    SCOPED_TRACE(pair.name);
    ASSERT_EQ(pair.project.maps, "low-distortion");
    const auto doc = Document::from_project(pair.project, test_peer::peer_folder(), pair.name);
    const auto stage = compute_morph(doc);
    EXPECT_EQ(stage.result.stats.flipped_triangles, 0);
    std::vector<char> judged;
    for (const auto& n : stage.global.common.nodes) judged.push_back(!n.null());
    const double figure = map_distortion(stage.result.meta, judged).mean;
    if (pair.name == "fourleg_star_381_382" || pair.name == "fourleg_star_381_383") EXPECT_LT(figure, 3.0);
    figures.push_back(figure);
  }
  std::sort(figures.begin(), figures.end());
  EXPECT_LE(figures[figures.size() / 2], 2.5);
}
