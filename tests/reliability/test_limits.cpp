// Input limits (issue 11, item 5; docs/limits.md): inputs beyond sensible sizes are refused with a
// message naming the limit, before the memory they would need is allocated. The big inputs are
// synthetic: sparse files and headers that claim more than the file holds, so these tests are fast.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstring>
#include <fstream>

#include "core/base/error.h"
#include "core/mesh/limits.h"
#include "core/mesh/load.h"
#include "core/project/document.h"
#include "core/project/report.h"
#include "tests/reliability/generators.h"
#include "tests/support.h"

using namespace mm;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

std::string refusal(std::string_view contents, MeshFormat format, const std::string& name) {
  try {
    load_mesh_from_memory(contents, format, name);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << name << " was accepted";
  return {};
}

std::string binary_stl_header(std::uint32_t triangles) {
  std::string s(80, ' ');
  s.append(reinterpret_cast<const char*>(&triangles), 4);
  return s;
}

}  // namespace

TEST(Limits, AFileOverOneGibibyteIsRefusedBeforeReading) {
  const fs::path file = test::scratch_dir("limits-huge") / "huge.obj";
  {
    // Sparse: costs no disk space and no time.
    const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::ftruncate(fd, static_cast<off_t>(limits::kMaxMeshFileBytes) + 1), 0);
    ::close(fd);
  }
  try {
    load_mesh(file);
    FAIL() << "a 1 GiB file was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("the file is 1024 MiB"));
    EXPECT_THAT(e.what(), HasSubstr("docs/limits.md"));
  }
}

TEST(Limits, AnOffHeaderClaiming20MFacesIsRefused) {
  const auto e = refusal("OFF\n3 20000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", MeshFormat::kOff, "claim.off");
  EXPECT_THAT(e, HasSubstr("claim.off:2:"));
  EXPECT_THAT(e, HasSubstr("20000000 faces"));
  EXPECT_THAT(e, HasSubstr("up to 10000000 triangles"));
}

TEST(Limits, AnOffHeaderClaimingMoreThanTheFileHoldsIsRefused) {
  // OpenMesh's OFF reader looped over such a count without end (found while preparing the fuzz
  // targets; regression tests/fuzz/regressions/mesh/off-claims-4-billion-faces.off).
  const auto e = refusal("OFF\n3 4000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", MeshFormat::kOff, "short.off");
  EXPECT_THAT(e, HasSubstr("announces 3 vertices and 4000000 faces, but only 4 lines follow"));
}

TEST(Limits, APlyHeaderClaiming20MFacesIsRefused) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 20000000\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const auto e = refusal(ply, MeshFormat::kPly, "claim.ply");
  EXPECT_THAT(e, HasSubstr("20000000 faces"));
  EXPECT_THAT(e, HasSubstr("docs/limits.md"));
}

// A PLY list count past what an int64 holds (found by the `mesh` fuzz target under UBSan, 2026-12-22:
// converting 5.6e26 to an integer is undefined; regression tests/fuzz/regressions/mesh/
// ply-list-count-past-int64.ply) is refused with a message, for a face and for any other list.
TEST(Limits, APlyListCountPastInt64IsRefused) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string face =
      head + "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
             "555555555555555555555555555 0 1 2\n";
  auto e = refusal(face, MeshFormat::kPly, "huge.ply");
  EXPECT_THAT(e, HasSubstr("a face has more than 255 corners"));
  const std::string other =
      head + "element face 1\nproperty list uchar int vertex_indices\nelement extra 1\nproperty list int int values\n"
             "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n555555555555555555555555555 1\n";
  e = refusal(other, MeshFormat::kPly, "huge.ply");
  EXPECT_THAT(e, HasSubstr("a list of extra 1 has the count"));
  EXPECT_THAT(e, HasSubstr("more than the file can hold"));
}

TEST(Limits, ABinaryStlHeaderClaiming20MTrianglesIsRefused) {
  const auto e = refusal(binary_stl_header(20'000'000) + std::string(50, '\0'), MeshFormat::kStl, "claim.stl");
  EXPECT_THAT(e, HasSubstr("20000000 faces"));
}

TEST(Limits, ATruncatedBinaryStlIsRefused) {
  const auto e = refusal(binary_stl_header(4'000'000) + std::string(50, '\0'), MeshFormat::kStl, "short.stl");
  EXPECT_THAT(e, HasSubstr("announces 4000000 triangles"));
  EXPECT_THAT(e, HasSubstr("truncated"));
}

TEST(Limits, AnObjWithMoreThan10MFacesIsRefusedWhileScanning) {
  // 10 M + 1 face records of 3 bytes each (30 MB); refused before tinyobjloader parses anything.
  std::string obj;
  obj.reserve(static_cast<size_t>(limits::kMaxTriangles + 1) * 3);
  for (std::int64_t i = 0; i <= limits::kMaxTriangles; ++i) obj += "f \n";
  const auto e = refusal(obj, MeshFormat::kObj, "many.obj");
  EXPECT_THAT(e, HasSubstr("many.obj:10000001:"));
  EXPECT_THAT(e, HasSubstr("more than 10000000 faces"));
}

TEST(Limits, AHugePolygonIsRefused) {
  // tinyobjloader keeps a face's corner count in a byte: a 256-gon would have been read as a
  // 0-gon followed by garbage faces, without a word.
  std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf";
  for (int i = 0; i < 256; ++i) obj += " " + std::to_string(i % 3 + 1);
  obj += " # a comment is not a corner\n";
  EXPECT_THAT(refusal(obj, MeshFormat::kObj, "ngon.obj"), HasSubstr("ngon.obj:4: a face has 256 corners"));
  EXPECT_THAT(refusal(obj, MeshFormat::kObj, "ngon.obj"), HasSubstr("polygons of up to 255 corners"));
  std::string off = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n1000000000 0 1 2\n";
  EXPECT_THAT(refusal(off, MeshFormat::kOff, "ngon.off"), HasSubstr("a face has 1000000000 corners"));
}

TEST(Limits, TheLargestAllowedPolygonIsTriangulated) {
  // A convex polygon at the corner limit loads whole: n - 2 triangles.
  std::string obj;
  const int n = static_cast<int>(limits::kMaxPolygonCorners);
  for (int i = 0; i < n; ++i)
    obj += "v " + std::to_string(1000 * std::cos(2 * M_PI * i / n)) + " " + std::to_string(1000 * std::sin(2 * M_PI * i / n)) + " 0\n";
  obj += "f";
  for (int i = 1; i <= n; ++i) obj += " " + std::to_string(i);
  obj += "\n";
  const auto m = load_mesh_from_memory(obj, MeshFormat::kObj, "disk.obj");
  EXPECT_EQ(m.mesh->n_faces(), static_cast<size_t>(n - 2));
}

TEST(Limits, TooManyGroupsAreRefused) {
  // 33 x 33 quads, each its own group: 1089 groups.
  const std::string obj = test::grid_obj(33, 33, [](int i, int j) { return cat("g", i, "_", j); });
  const auto e = refusal(obj, MeshFormat::kObj, "groups.obj");
  EXPECT_THAT(e, HasSubstr("1089 groups"));
  EXPECT_THAT(e, HasSubstr("up to 1000 components"));
}

TEST(Limits, ASplitIntoTooManyComponentsIsRefused) {
  // A checkerboard of two groups: the squares of each group touch only at corners, so group `a`
  // is 1058 separate pieces.
  const std::string obj = test::grid_obj(46, 46, [](int i, int j) { return (i + j) % 2 ? "b" : "a"; });
  MeshModel model = make_mesh_model(load_mesh_from_memory(obj, MeshFormat::kObj, "checker.obj"), "/checker.obj");
  const auto before = model.decomposition.components().size();
  try {
    apply_edit(model, SplitEdit{"a"});
    FAIL() << "a split into 1058 components was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("splitting `a` would make 1058 components"));
    EXPECT_THAT(e.what(), HasSubstr("up to 1000 components"));
  }
  EXPECT_EQ(model.decomposition.components().size(), before);
}

TEST(Limits, AComponentWithThousandsOfBoundariesIsHandled) {
  // 150 x 150 quads with every third quad in both directions missing: one component with 2500
  // holes. Boundary counts are bounded by the triangle limit, and every boundary computation is
  // linear in them, so this loads and reports like any mesh.
  const std::string obj = test::grid_obj(150, 150, [](int i, int j) { return i % 3 == 1 && j % 3 == 1 ? "" : "sheet"; });
  MeshModel model = make_mesh_model(load_mesh_from_memory(obj, MeshFormat::kObj, "holes.obj"), "/holes.obj");
  const auto report = mesh_report(model);
  EXPECT_EQ(report["boundaries"], 2501);
  ASSERT_EQ(report["components"].size(), 1u);
  EXPECT_EQ(report["components"][0]["boundaries"], 2501);
}
