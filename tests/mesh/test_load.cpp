// Loading and validation (Foundation issue, "Meshes"): every bad-input case has a tiny file under
// tests/data/broken and a test asserting its message; every repair is asserted on a file that
// needs it and on the real meshes of shared/assets.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/base/error.h"
#include "core/mesh/load.h"
#include "tests/support.h"

using ::testing::HasSubstr;
using namespace mm;

namespace {

std::string load_error(const std::filesystem::path& path) {
  try {
    load_mesh(path);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << path << " loaded, but should have been refused";
  return {};
}

const MeshRepair* find_repair(const LoadedMesh& m, const std::string& kind) {
  for (const auto& r : m.repairs)
    if (r.kind == kind) return &r;
  return nullptr;
}

}  // namespace

TEST(LoadRefuses, MissingFile) {
  EXPECT_THAT(load_error(test::data("broken/does_not_exist.obj")), HasSubstr("no such file"));
}

TEST(LoadRefuses, UnknownExtension) {
  EXPECT_THAT(load_error(test::data("broken/mesh.xyz")), HasSubstr("Metamorph reads .obj, .off, .ply and .stl"));
}

TEST(LoadRefuses, AFolder) { EXPECT_THAT(load_error(test::data("broken.obj")), HasSubstr("is a folder, not a mesh file")); }

TEST(LoadRefuses, TextThatIsNotAnObj) {
  const auto e = load_error(test::data("broken/not_a_mesh.obj"));
  EXPECT_THAT(e, HasSubstr("not_a_mesh.obj:2:"));
  EXPECT_THAT(e, HasSubstr("needs three coordinates"));
}

TEST(LoadRefuses, NoFaces) {
  const auto e = load_error(test::data("broken/no_faces.obj"));
  EXPECT_THAT(e, HasSubstr("no_faces.obj"));
  EXPECT_THAT(e, HasSubstr("no faces (3 vertices, 0 faces)"));
}

TEST(LoadRefuses, NanCoordinateNamesTheLine) {
  const auto e = load_error(test::data("broken/nan.obj"));
  EXPECT_THAT(e, HasSubstr("nan.obj:3: vertex 3 has a non-finite coordinate"));
}

TEST(LoadRefuses, InfiniteCoordinateNamesTheLine) {
  EXPECT_THAT(load_error(test::data("broken/inf.obj")), HasSubstr("inf.obj:4: vertex 4 has a non-finite coordinate"));
}

TEST(LoadRefuses, EdgeWithThreeFaces) {
  const auto e = load_error(test::data("broken/three_faces_on_edge.obj"));
  EXPECT_THAT(e, HasSubstr("the edge between vertices 1 and 2 has 3 faces"));
  EXPECT_THAT(e, HasSubstr("line 7, line 8, line 9"));
  EXPECT_THAT(e, HasSubstr("at most two"));
}

TEST(LoadRefuses, EdgeWithThreeFacesInOff) {
  EXPECT_THAT(load_error(test::data("broken/three_faces_on_edge.off")),
              HasSubstr("the edge between vertices 1 and 2 has 3 faces"));
}

TEST(LoadRefuses, DisconnectedPiecesNameTheirSizes) {
  const auto e = load_error(test::data("broken/two_pieces.obj"));
  EXPECT_THAT(e, HasSubstr("2 disconnected pieces (4 triangles, 4 triangles)"));
  EXPECT_THAT(e, HasSubstr("one connected surface"));
}

TEST(LoadRefuses, IndexOutOfRange) {
  const auto e = load_error(test::data("broken/index_out_of_range.obj"));
  EXPECT_THAT(e, HasSubstr("index_out_of_range.obj"));
  EXPECT_THAT(e, HasSubstr("refers to vertex 9, but the file has 3 vertices"));
}

TEST(LoadRefuses, NonOrientableSurface) {
  EXPECT_THAT(load_error(test::data("broken/mobius.obj")), HasSubstr("not orientable"));
}

TEST(LoadRepairs, PinchedVertexIsSplit) {
  const auto m = load_mesh(test::data("meshes/pinched_strip.obj"));
  const auto* r = find_repair(m, "split_pinched_vertices");
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->count, 1);
  EXPECT_THAT(r->message, HasSubstr("vertex 1 at line 2 had 2 fans"));
  EXPECT_EQ(m.mesh->n_vertices(), 7u);
  EXPECT_EQ(m.topology.pieces, 1);
  EXPECT_EQ(m.topology.boundary_loops, 1);
  // Both copies keep the file index of the pinched vertex.
  int copies = 0;
  for (auto v : m.mesh->vertices()) copies += file_index(*m.mesh, v) == 0;
  EXPECT_EQ(copies, 2);
}

TEST(LoadRepairs, InconsistentOrientationIsMadeConsistent) {
  const auto m = load_mesh(test::data("meshes/flipped_face.obj"));
  const auto* r = find_repair(m, "reoriented_faces");
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->count, 1);
  EXPECT_GT(signed_volume(*m.mesh), 0);
  EXPECT_TRUE(m.topology.closed());
}

TEST(LoadRepairs, InwardClosedMeshIsFlipped) {
  const auto m = load_mesh(test::data("meshes/inward.obj"));
  ASSERT_NE(find_repair(m, "flipped_inward_mesh"), nullptr);
  EXPECT_EQ(find_repair(m, "reoriented_faces"), nullptr);
  EXPECT_GT(signed_volume(*m.mesh), 0);
}

TEST(LoadRepairs, DuplicateVerticesAreWelded) {
  const auto m = load_mesh(test::data("meshes/duplicate_vertex.obj"));
  const auto* r = find_repair(m, "welded_vertices");
  ASSERT_NE(r, nullptr);
  EXPECT_THAT(r->message, HasSubstr("vertex 5 onto 4"));
  EXPECT_EQ(m.mesh->n_vertices(), 4u);
  EXPECT_TRUE(m.topology.closed());
  // The welded file index resolves to the vertex it was welded onto.
  EXPECT_EQ(m.vertex_of_file_index[4], m.vertex_of_file_index[3]);
}

TEST(LoadRepairs, DegenerateAndDuplicateFacesAreRemoved) {
  const auto m = load_mesh(test::data("meshes/degenerate_and_duplicate_faces.obj"));
  const auto* degenerate = find_repair(m, "removed_degenerate_faces");
  const auto* duplicate = find_repair(m, "removed_duplicate_faces");
  ASSERT_NE(degenerate, nullptr);
  ASSERT_NE(duplicate, nullptr);
  EXPECT_THAT(degenerate->message, HasSubstr("line 9"));
  EXPECT_THAT(duplicate->message, HasSubstr("line 10"));
  EXPECT_EQ(m.mesh->n_faces(), 4u);
  EXPECT_TRUE(m.topology.closed());
}

TEST(LoadReports, OpenBoundariesAndGenus) {
  const auto m = load_mesh(test::data("meshes/open_disk.obj"));
  EXPECT_FALSE(m.topology.closed());
  EXPECT_EQ(m.topology.boundary_loops, 1);
  EXPECT_EQ(m.topology.genus, 0);
  ASSERT_EQ(m.notes.size(), 2u);
  EXPECT_THAT(m.notes[0], HasSubstr("open: 1 boundary loop(s) of 4 edges"));
  EXPECT_EQ(m.notes[1], "genus 0");
  EXPECT_EQ(m.group_names, std::vector<std::string>{"plate"});
}

TEST(LoadFormats, OffPlyStlGiveOneComponentTetrahedra) {
  for (const char* name : {"meshes/tetra.off", "meshes/tetra.ply", "meshes/tetra.stl"}) {
    SCOPED_TRACE(name);
    const auto m = load_mesh(test::data(name));
    EXPECT_EQ(m.mesh->n_vertices(), 4u);
    EXPECT_EQ(m.mesh->n_faces(), 4u);
    EXPECT_TRUE(m.topology.closed());
    EXPECT_EQ(m.topology.genus, 0);
    EXPECT_GT(signed_volume(*m.mesh), 0);
    EXPECT_EQ(m.group_names, std::vector<std::string>{"tetra"});
  }
}

TEST(LoadFormats, ConcavePolygonsAreEarClipped) {
  const auto m = load_mesh(test::data("meshes/concave_prism.obj"));
  ASSERT_NE(find_repair(m, "triangulated"), nullptr);
  EXPECT_EQ(m.mesh->n_faces(), 2u * 4 + 6 * 2);
  EXPECT_TRUE(m.topology.closed());
  EXPECT_NEAR(signed_volume(*m.mesh), 3.0, 1e-12);  // the L-shape has area 3, height 1
  EXPECT_NEAR(total_area(*m.mesh), 2 * 3.0 + 8.0, 1e-12);
}

// The meshes of shared/assets, with the repairs their README promises.
TEST(LoadAssets, Cow) {
  MM_REQUIRE_DEMO_MESHES();
  const auto m = load_mesh(test::asset("cow.obj"));
  EXPECT_EQ(m.file_vertex_count, 2903);
  EXPECT_EQ(m.mesh->n_vertices(), 2904u);
  EXPECT_EQ(m.mesh->n_faces(), 5804u);
  const auto* pinch = find_repair(m, "split_pinched_vertices");
  ASSERT_NE(pinch, nullptr);
  EXPECT_THAT(pinch->message, HasSubstr("vertex 254 at line 265 had 2 fans"));
  EXPECT_TRUE(m.topology.closed());
  EXPECT_EQ(m.topology.genus, 0);
  EXPECT_EQ(m.topology.pieces, 1);
}

TEST(LoadAssets, TriceratopsIsEarClipped) {
  MM_REQUIRE_DEMO_MESHES();
  const auto m = load_mesh(test::asset("triceratops.obj"));
  EXPECT_EQ(m.mesh->n_vertices(), 2832u);
  EXPECT_EQ(m.mesh->n_faces(), 5660u);
  const auto* tri = find_repair(m, "triangulated");
  ASSERT_NE(tri, nullptr);
  EXPECT_THAT(tri->message, HasSubstr("up to 11 sides"));
  EXPECT_EQ(find_repair(m, "reoriented_faces"), nullptr) << "ear clipping must not flip triangles";
  EXPECT_TRUE(m.topology.closed());
  EXPECT_EQ(m.topology.genus, 0);
}

TEST(LoadAssets, GobletFacingInwardIsFlipped) {
  const auto path = test::shared_asset("goblet.obj");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared assets not present";
  const auto m = load_mesh(path);
  ASSERT_NE(find_repair(m, "flipped_inward_mesh"), nullptr);
  EXPECT_GT(signed_volume(*m.mesh), 0);
}

TEST(LoadAssets, EveryCleanSharedMeshLoadsWithoutRepairs) {
  for (const char* name : {"duck_small.obj", "mug.obj", "spot.obj", "torus_3200.obj"}) {
    const auto path = test::shared_asset(name);
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared assets not present";
    SCOPED_TRACE(name);
    const auto m = load_mesh(path);
    EXPECT_TRUE(m.repairs.empty()) << m.repairs.front().message;
    EXPECT_TRUE(m.topology.closed());
    EXPECT_EQ(m.topology.genus, std::string(name) == "mug.obj" || std::string(name) == "torus_3200.obj" ? 1 : 0);
  }
}

TEST(LoadFileIndex, EveryVertexKeepsItsFileIndex) {
  MM_REQUIRE_DEMO_MESHES();
  const auto m = load_mesh(test::asset("triceratops.obj"));
  for (auto v : m.mesh->vertices()) {
    const int i = file_index(*m.mesh, v);
    ASSERT_GE(i, 0);
    EXPECT_EQ(m.vertex_of_file_index[i], v.idx());
  }
}

TEST(LoadFromMemory, UsesTheDisplayNameInMessages) {
  try {
    load_mesh_from_memory("v 0 0 0\n", MeshFormat::kObj, "pasted.obj");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("pasted.obj: the file has no faces"));
  }
}

TEST(WriteObj, RoundTripsGroupsAndPositions) {
  const auto m = load_mesh(test::asset("T.obj"));
  const auto text = obj_text(*m.mesh, m.group_names, m.face_group);
  const auto again = load_mesh_from_memory(text, MeshFormat::kObj, "again.obj");
  EXPECT_EQ(again.group_names, m.group_names);
  EXPECT_EQ(again.face_group, m.face_group);
  ASSERT_EQ(again.mesh->n_vertices(), m.mesh->n_vertices());
  for (auto v : m.mesh->vertices()) EXPECT_EQ(again.mesh->point(v), m.mesh->point(v));
}
