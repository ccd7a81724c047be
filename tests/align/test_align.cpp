// Automatic alignment (issue 18, item 1; core/align/align.h): a known similarity is recovered, a
// shape laid on itself stays where it is (a symmetric one is not turned round), the shared
// four-legged pairs whose files lie on their sides are set upright onto each other whatever turn the
// target had, and the demo's parts land on their own kind.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/align/align.h"
#include "core/base/error.h"
#include "core/mesh/load.h"
#include "core/project/document.h"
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

Eigen::Vector3d point_of(const LoadedMesh& m, int file_index) {
  return to_eigen(m.mesh->point(m.mesh->vertex_handle(m.vertex_of_file_index[file_index])));
}

TEST(Align, RecoversAKnownSimilarity) {
  MM_REQUIRE_DEMO_MESHES();
  const auto cow = load_mesh(test::asset("cow.obj"));
  const Placement away = turn(75, {1, 2, 0.5}, 0.01, {40, -3, 7});
  const TriMesh turned = moved(*cow.mesh, away);
  const Alignment a = align_meshes(*cow.mesh, turned);
  const double diagonal = bounding_box_diagonal(*cow.mesh);
  double worst = 0;
  for (auto v : cow.mesh->vertices())
    worst = std::max(worst, (a.placement.apply(to_eigen(turned.point(v))) - to_eigen(cow.mesh->point(v))).norm());
  EXPECT_LT(worst / diagonal, 2e-3);
  EXPECT_NEAR(a.placement.scale, 100, 1e-6);  // the areas' ratio
  EXPECT_NEAR(a.rotation_degrees, 75, 0.2);
  EXPECT_LT(a.distance_after, 2e-3);
  EXPECT_GT(a.distance_before, 0.1);
  EXPECT_EQ(a.starts, 25);
}

TEST(Align, AShapeLaidOnItselfStaysWhereItIsEvenWhenItIsSymmetric) {
  // T.obj is symmetric under a half turn about its stem: both are as close; the files' own
  // orientation wins the tie.
  for (const char* name : {"T.obj", "U.obj"}) {
    const auto mesh = load_mesh(test::asset(name));
    const Alignment a = align_meshes(*mesh.mesh, *mesh.mesh);
    EXPECT_LT(a.rotation_degrees, 0.5) << name;
    EXPECT_DOUBLE_EQ(a.placement.scale, 1) << name;
    EXPECT_LT(a.placement.translation.norm() / bounding_box_diagonal(*mesh.mesh), 1e-3) << name;
    EXPECT_LT(a.distance_after, 1e-6) << name;
  }
}

TEST(Align, MeshesThatLieOnEachOtherAlreadyStayAsTheirFilesHaveThem) {
  // The demo's U, turned a little further it would fit the T better lying across it (a 116 degree
  // turn brings the surfaces 7 % closer): not worth turning the U on its side.
  const auto t = load_mesh(test::asset("T.obj")), u = load_mesh(test::asset("U.obj"));
  const Alignment a = align_meshes(*t.mesh, *u.mesh);
  EXPECT_TRUE(a.placement.is_identity());
  EXPECT_EQ(a.distance_after, a.distance_before);
  // Turned on its side, three times larger and elsewhere, it is put back where its file has it.
  const Placement away = turn(90, {1, 0, 0}, 3, {4, 0, -2});
  const Alignment b = align_meshes(*t.mesh, moved(*u.mesh, away), away);
  EXPECT_TRUE(b.placement.is_identity());
}

TEST(Align, SetsTheSharedFourLeggedPairsUprightOntoEachOtherWhateverTheTargetsTurn) {
  const auto pairs = test_peer::peer_pairs();
  if (pairs.empty()) GTEST_SKIP() << "skipped: needs ../shared/peer/PAIRS.tsv";
  int checked = 0;
  for (const auto& pair : pairs) {
    // The pairs whose target file lies turned away from its source.
    if (pair.name != "fourleg_star_381_382" && pair.name != "fourleg_star_381_397") continue;
    ++checked;
    const auto s = load_mesh(pair.project.source.mesh), t = load_mesh(pair.project.target.mesh);
    const double diagonal = bounding_box_diagonal(*s.mesh);
    // The mean distance of the landmarks (which the alignment does not see) to their partners.
    auto landmarks = [&](const Placement& p) {
      double sum = 0;
      for (const auto& f : pair.project.features)
        sum += (p.apply(point_of(t, f.target.vertices[0])) - point_of(s, f.source.vertices[0])).norm();
      return sum / static_cast<double>(pair.project.features.size()) / diagonal;
    };
    const Alignment a = align_meshes(*s.mesh, *t.mesh);
    EXPECT_LT(landmarks(a.placement), 0.1) << pair.name;
    EXPECT_LT(landmarks(a.placement), landmarks(Placement{}) / 3) << pair.name;
    EXPECT_LT(a.distance_after, a.distance_before / 3) << pair.name;
    // The same target turned by 75 degrees, three times larger and elsewhere, placed as a mesh that
    // was moved after loading: the same result.
    const Placement away = turn(75, {1, 2, 0.5}, 3, {5, -2, 1});
    const Alignment b = align_meshes(*s.mesh, moved(*t.mesh, away), away);
    for (const auto& f : pair.project.features) {
      const auto p = point_of(t, f.target.vertices[0]);
      EXPECT_LT((b.placement.apply(p) - a.placement.apply(p)).norm() / diagonal, 5e-3) << pair.name;
    }
  }
  EXPECT_EQ(checked, 2);
}

TEST(Align, TheDemosPartsLandOnTheirOwnKind) {
  MM_REQUIRE_DEMO_MESHES();
  const auto doc = Document::open(test::asset("cow-triceratops.mmproj"));
  const auto& cow = doc.model(Side::kSource).decomposition;
  const auto& tri = doc.model(Side::kTarget).decomposition;
  // The triceratops turned by 75 degrees first, so that nothing comes from the files' orientation.
  const Placement away = turn(75, {0.3, 1, 0.2}, 1.7, {2, 1, -4});
  const TriMesh turned = moved(tri.mesh(), away);
  const Alignment a = align_meshes(cow.mesh(), turned, away);
  for (const char* part : {"head", "body", "tail", "leg-front-left", "leg-front-right", "leg-back-left", "leg-back-right"}) {
    const Eigen::Vector3d c = a.placement.apply(tri.stats(tri.require(part).id).centroid);
    std::string nearest;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& comp : cow.components()) {
      const double d = (cow.stats(comp.id).centroid - c).norm();
      if (d < best) best = d, nearest = comp.name;
    }
    EXPECT_EQ(nearest, part);
  }
}

TEST(Align, ThreeOrMoreLandmarkPairsDecide) {
  // U.obj turned, scaled and moved; four of its vertices paired with themselves on the original.
  const auto u = load_mesh(test::asset("U.obj"));
  const Placement away = turn(75, {1, 2, 0.5}, 3, {5, -2, 1});
  const TriMesh turned = moved(*u.mesh, away);
  std::vector<Landmark> landmarks;
  for (int v : {0, 40, 81, 161})
    landmarks.push_back({to_eigen(u.mesh->point(u.mesh->vertex_handle(v))), to_eigen(turned.point(turned.vertex_handle(v)))});
  const Alignment a = align_meshes(*u.mesh, turned, Placement{}, {}, landmarks);
  EXPECT_EQ(a.landmarks, 4);
  const double diagonal = bounding_box_diagonal(*u.mesh);
  for (auto v : u.mesh->vertices())
    EXPECT_LT((a.placement.apply(to_eigen(turned.point(v))) - to_eigen(u.mesh->point(v))).norm() / diagonal, 1e-9);
  // Two pairs are too few: the surfaces decide.
  landmarks.resize(2);
  EXPECT_EQ(align_meshes(*u.mesh, turned, Placement{}, {}, landmarks).landmarks, 0);

  // The shared hands: the fingertips, which the surfaces alone pull apart (the spread fingers turn
  // the ICP by 12 degrees, and the tips end 8 % of the hand's size apart), stay as near each other as
  // the files have them (4.5 %: the vulcan hand was modelled on the plain one, in its place).
  const auto pairs = test_peer::peer_pairs();
  if (pairs.empty()) GTEST_SKIP() << "skipped (the hands): needs ../shared/peer/PAIRS.tsv";
  for (const auto& pair : pairs) {
    if (pair.name != "hand_vulcan_0") continue;
    const auto s = load_mesh(pair.project.source.mesh), t = load_mesh(pair.project.target.mesh);
    std::vector<Landmark> tips;
    for (const auto& f : pair.project.features)
      tips.push_back({point_of(s, f.source.vertices[0]), point_of(t, f.target.vertices[0])});
    auto apart = [&](const Placement& p) {
      double sum = 0;
      for (const auto& l : tips) sum += (p.apply(l.target) - l.source).norm();
      return sum / static_cast<double>(tips.size()) / bounding_box_diagonal(*s.mesh);
    };
    const Alignment fitted = align_meshes(*s.mesh, *t.mesh, Placement{}, {}, tips);
    const Alignment surfaces = align_meshes(*s.mesh, *t.mesh);
    EXPECT_EQ(fitted.landmarks, 5);
    EXPECT_LT(apart(fitted.placement), apart(Placement{}) * 1.01);  // the best fit of the tips (in squares)
    EXPECT_LT(apart(fitted.placement), apart(surfaces.placement) * 0.6);
  }
}

TEST(Align, AMeshWithoutAreaIsRefused) {
  TriMesh flat;
  require_file_index(flat);
  const auto a = flat.add_vertex({0, 0, 0}), b = flat.add_vertex({1, 0, 0}), c = flat.add_vertex({2, 0, 0});
  flat.add_face(a, b, c);
  const auto t = load_mesh(test::asset("T.obj"));
  try {
    align_meshes(*t.mesh, flat);
    FAIL() << "aligned a mesh without area";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "the target mesh has no area to align");
  }
  try {
    align_meshes(flat, *t.mesh);
    FAIL() << "aligned onto a mesh without area";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "the source mesh has no area to align");
  }
}

}  // namespace
}  // namespace mm
