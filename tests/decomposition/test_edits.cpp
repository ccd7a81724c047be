// The Appendix's decomposition edits: resulting components and connections, the reports, and that
// a refused edit leaves the decomposition exactly as it was.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/base/error.h"
#include "core/mesh/shapes.h"
#include "core/project/document.h"
#include "tests/support.h"

using ::testing::HasSubstr;
using namespace mm;

namespace {

MeshModel model_of(const std::string& obj_text, const std::string& name) {
  return make_mesh_model(load_mesh_from_memory(obj_text, MeshFormat::kObj, name), name);
}

struct Snapshot {
  std::vector<ComponentId> labels;
  std::vector<std::string> names;
  size_t connections;
  explicit Snapshot(const Decomposition& d) : labels(d.face_labels()), connections(d.connections().size()) {
    for (const auto& c : d.components()) names.push_back(c.name);
  }
  bool operator==(const Snapshot&) const = default;
};

// Runs `edit`, expects mm::Error containing `message`, and that nothing changed.
template <typename F>
void expect_refused(Decomposition& d, F&& edit, const std::string& message) {
  const Snapshot before(d);
  try {
    edit();
    ADD_FAILURE() << "edit succeeded, expected: " << message;
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(message));
  }
  EXPECT_TRUE(Snapshot(d) == before) << "a refused edit changed the decomposition";
}

std::vector<std::string> names(const Decomposition& d) {
  std::vector<std::string> out;
  for (const auto& c : d.components()) out.push_back(c.name);
  return out;
}

}  // namespace

TEST(CutByPlane, CutsTheTopOfAnArmOfTheU) {
  auto m = model_of(u_shape_obj(), "U.obj");
  auto& d = m.decomposition;
  const ComponentId left = d.require("left").id;
  const auto report = d.cut_by_plane(left, Plane{{0, 2.5, 0}, {0, 1, 0}}, Eigen::Vector3d(-1, 2.5, 0), "left-tip", "left");
  EXPECT_EQ(report.removed, std::vector<ComponentId>{left});
  ASSERT_EQ(report.added.size(), 2u);
  EXPECT_EQ(d.find(report.added[0])->name, "left-tip");
  EXPECT_EQ(d.find(report.added[1])->name, "left");
  EXPECT_EQ(names(d), (std::vector<std::string>{"right", "left-tip", "left"}));
  ASSERT_EQ(d.connections().size(), 2u);
  EXPECT_TRUE(d.adjacent(d.require("left-tip").id, d.require("left").id));
  EXPECT_TRUE(d.adjacent(d.require("left").id, d.require("right").id));
  EXPECT_FALSE(d.adjacent(d.require("left-tip").id, d.require("right").id));
  EXPECT_EQ(report.connections_added.size(), 2u);    // left-tip/left, and the new left/right id pair
  EXPECT_EQ(report.connections_removed.size(), 1u);  // the old left/right pair
  // The tip: the strip of crossed triangles plus everything above it; one piece, one boundary loop.
  const auto tip = d.stats(d.require("left-tip").id);
  EXPECT_EQ(tip.pieces, 1);
  EXPECT_EQ(tip.boundaries, 1);
  for (auto f : d.faces_of(d.require("left-tip").id))
    for (auto v : d.mesh().fv_range(f)) EXPECT_GE(d.mesh().point(v)[1], 2.5 - 0.1875 - 1e-9);
  EXPECT_TRUE(d.problems().empty());
}

TEST(CutByPlane, SeedChoosesWhichCrossingIsCut) {
  MM_REQUIRE_DEMO_MESHES();
  auto m = MeshModel::load(test::asset("cow.obj"));
  auto& d = m.decomposition;
  // One horizontal plane crosses all four legs; the seed picks the front left one.
  d.cut_by_plane(d.require("cow").id, Plane{{0, -1.9, 0}, {0, -1, 0}}, Eigen::Vector3d(1.8, -1.9, -0.8), "leg", "cow");
  const auto leg = d.stats(d.require("leg").id);
  EXPECT_GT(leg.centroid.x(), 1.0);
  EXPECT_LT(leg.centroid.z(), 0);
  EXPECT_EQ(leg.pieces, 1);
  EXPECT_EQ(d.connections().size(), 1u);
}

TEST(CutByPlane, RefusalsLeaveTheDecompositionUnchanged) {
  auto m = MeshModel::load(test::asset("T.obj"));
  auto& d = m.decomposition;
  const auto central = d.require("central").id;
  expect_refused(d, [&] { d.cut_by_plane(central, Plane{{0, 10, 0}, {0, 1, 0}}, Eigen::Vector3d(0, 10, 0), "a", "b"); },
                 "the plane does not cross it");
  expect_refused(d, [&] { d.cut_by_plane(central, Plane{{0, 1, 0}, {0, 0, 0}}, Eigen::Vector3d(0, 1, 0), "a", "b"); },
                 "non-zero normal");
  expect_refused(d, [&] { d.cut_by_plane(central, Plane{{0, 1, 0}, {0, -1, 0}}, Eigen::Vector3d(0, 1, 0), "left", "b"); },
                 "a component called `left` already exists");
  expect_refused(d, [&] { d.cut_by_plane(central, Plane{{0, 1, 0}, {0, -1, 0}}, Eigen::Vector3d(0, 1, 0), "same", "same"); },
                 "both parts would be called `same`");
  // The T's stem is one triangle strip high: the cut would make the stem touch left and right.
  expect_refused(d, [&] { d.cut_by_plane(central, Plane{{0, 1, 0}, {0, -1, 0}}, Eigen::Vector3d(0, 1, 0), "stem", "central"); },
                 "vertices shared by three components");
}

TEST(AssignByLoop, PicksAroundThePoleMakeACap) {
  auto m = model_of(sphere_obj(8, 16), "sphere.obj");
  auto& d = m.decomposition;
  // Vertices 1 + 16 * (ring - 1) + j; ring 2, counter-clockwise seen from +z (outside the pole),
  // close enough that the shortest paths between them follow the ring rather than cross the pole.
  const std::vector<VertexHandle> picks = {m.vertex(17), m.vertex(21), m.vertex(25), m.vertex(29)};
  const auto report = d.assign_by_loop(d.require("sphere").id, picks, "cap", "sphere");
  ASSERT_EQ(report.added.size(), 2u);
  const auto cap = d.require("cap").id;
  for (auto f : d.mesh().vf_range(m.vertex(0))) EXPECT_EQ(d.component_of(f), cap) << "the pole is inside";
  for (auto f : d.mesh().vf_range(m.vertex(16 * 6 + 1))) EXPECT_NE(d.component_of(f), cap) << "the south is outside";
  ASSERT_EQ(d.connections().size(), 1u);
  EXPECT_TRUE(d.connections()[0].closed);
  EXPECT_EQ(d.stats(cap).boundaries, 1);
}

TEST(AssignByLoop, ReversedPicksEncloseTheOtherSide) {
  auto m = model_of(sphere_obj(8, 16), "sphere.obj");
  auto& d = m.decomposition;
  const std::vector<VertexHandle> picks = {m.vertex(29), m.vertex(25), m.vertex(21), m.vertex(17)};
  d.assign_by_loop(d.require("sphere").id, picks, "rest", "cap");
  EXPECT_GT(d.stats(d.require("rest").id).triangles, d.stats(d.require("cap").id).triangles);
}

TEST(AssignByLoop, Refusals) {
  auto m = model_of(sphere_obj(8, 16), "sphere.obj");
  auto& d = m.decomposition;
  const auto s = d.require("sphere").id;
  expect_refused(d, [&] { d.assign_by_loop(s, {m.vertex(17), m.vertex(22)}, "a", "b"); }, "at least three picked vertices");
  expect_refused(d, [&] { d.assign_by_loop(s, {m.vertex(17), m.vertex(17), m.vertex(17)}, "a", "b"); },
                 "do not enclose a region");
}

TEST(Merge, MergesAdjacentComponentsAndRefusesOthers) {
  auto m = MeshModel::load(test::asset("T.obj"));
  auto& d = m.decomposition;
  expect_refused(d, [&] { d.merge(d.require("left").id, d.require("right").id, "bar"); }, "they are not adjacent");
  expect_refused(d, [&] { d.merge(d.require("left").id, d.require("left").id, "bar"); }, "with itself");
  expect_refused(d, [&] { d.merge(d.require("left").id, d.require("central").id, "right"); }, "already exists");
  const auto report = d.merge(d.require("left").id, d.require("central").id, "left-central");
  EXPECT_EQ(report.removed.size(), 2u);
  EXPECT_EQ(report.added.size(), 1u);
  EXPECT_EQ(names(d), (std::vector<std::string>{"right", "left-central"}));
  ASSERT_EQ(d.connections().size(), 1u);
  EXPECT_EQ(d.stats(d.require("left-central").id).triangles, 26);
}

TEST(PassTriangles, MovesAStripAcrossTheBoundaryKeepingTheGraph) {
  auto m = model_of(u_shape_obj(), "U.obj");
  auto& d = m.decomposition;
  // U section s has vertices 4s .. 4s+3: inner-front, outer-front, outer-back, inner-back; section 20
  // is the boundary between left and right. Walk counter-clockwise seen from the front (+z).
  const int mid = 20, back = 18;
  const std::vector<VertexHandle> picks = {m.vertex(4 * mid), m.vertex(4 * back), m.vertex(4 * back + 1), m.vertex(4 * mid + 1)};
  const auto left_before = d.stats(d.require("left").id).triangles;
  const auto report = d.pass_triangles(d.require("left").id, picks);
  EXPECT_EQ(report.faces_moved, 4);
  EXPECT_EQ(d.stats(d.require("left").id).triangles, left_before - 4);
  ASSERT_EQ(d.connections().size(), 1u);
  EXPECT_TRUE(d.connections()[0].closed);
  EXPECT_TRUE(report.connections_added.empty());
  EXPECT_TRUE(report.connections_removed.empty());
}

TEST(PassTriangles, Refusals) {
  auto m = model_of(u_shape_obj(), "U.obj");
  auto& d = m.decomposition;
  const auto left = d.require("left").id;
  // The first pick is not on the boundary.
  expect_refused(d, [&] { d.pass_triangles(left, {m.vertex(4 * 15), m.vertex(4 * 20)}); }, "same boundary");
  expect_refused(d, [&] { d.pass_triangles(left, {m.vertex(4 * 20)}); }, "at least two picked vertices");
  expect_refused(d, [&] { d.pass_triangles(left, {m.vertex(4 * 20), m.vertex(4 * 30)}); }, "is not on component `left`");
}

TEST(SplitConnected, OneComponentPerPiece) {
  const auto loaded = load_mesh(test::asset("T.obj"));
  // Label left and right as one component "arms": two pieces.
  std::vector<int> labels = loaded.face_group;
  for (auto& l : labels) l = l == 1 ? 1 : 0;
  Decomposition d(loaded.mesh, labels, {"arms", "central"});
  EXPECT_EQ(d.stats(d.require("arms").id).pieces, 2);
  EXPECT_EQ(d.problems().size(), 1u);
  EXPECT_THAT(d.problems()[0], HasSubstr("made of 2 separate pieces"));
  const auto report = d.split_connected(d.require("arms").id);
  EXPECT_EQ(report.added.size(), 2u);
  EXPECT_EQ(names(d), (std::vector<std::string>{"central", "arms", "arms-2"}));
  EXPECT_EQ(d.connections().size(), 2u);
  EXPECT_TRUE(d.problems().empty());
  expect_refused(d, [&] { d.split_connected(d.require("arms").id); }, "already a single connected piece");
}

TEST(Rename, RenamesAndValidates) {
  auto m = MeshModel::load(test::asset("T.obj"));
  auto& d = m.decomposition;
  const auto id = d.require("central").id;
  expect_refused(d, [&] { d.rename(id, "left"); }, "already exists");
  expect_refused(d, [&] { d.rename(id, ""); }, "must not be empty");
  expect_refused(d, [&] { d.rename(id, " stem"); }, "leading or trailing spaces");
  expect_refused(d, [&] { d.rename(id, "a\tb"); }, "control character");
  d.rename(id, "stem");
  EXPECT_EQ(d.find(id)->name, "stem");
  EXPECT_EQ(d.find("central"), nullptr);
  EXPECT_NO_THROW(d.rename(id, "stem")) << "renaming to its own name is allowed";
}

TEST(Require, ListsTheKnownNames) {
  auto m = MeshModel::load(test::asset("T.obj"));
  try {
    m.decomposition.require("tail");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("there is no component `tail`; the components are: left, central, right"));
  }
}

TEST(CutByPlane, WithoutASeedEveryCrossingIsCut) {
  // A torus crossed twice by a plane through its axis: one crossing alone would not separate it.
  auto m = model_of(torus_obj(24, 12), "torus.obj");
  auto& d = m.decomposition;
  expect_refused(d, [&] { d.cut_by_plane(d.require("torus").id, Plane{{0, 0.01, 0}, {0, 1, 0}}, Eigen::Vector3d(3, 0, 0), "a", "b"); },
                 "would leave");
  d.cut_by_plane(d.require("torus").id, Plane{{0, 0.01, 0}, {0, 1, 0}}, std::nullopt, "north", "south");
  ASSERT_EQ(d.connections().size(), 2u) << "two loops between the halves";
  for (const char* name : {"north", "south"}) {
    const auto s = d.stats(d.require(name).id);
    EXPECT_EQ(s.genus, 0) << name;
    EXPECT_EQ(s.boundaries, 2) << name;
    EXPECT_EQ(s.pieces, 1) << name;
  }
}
