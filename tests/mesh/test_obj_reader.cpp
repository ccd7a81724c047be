// The OBJ reader of our own (issue 19; core/mesh/load.cpp, ObjReader): what it reads, the groups it
// forms, the faces it refuses and the numbers it reads back exactly.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "core/base/error.h"
#include "core/mesh/load.h"
#include "core/mesh/shapes.h"
#include "tests/support.h"

using ::testing::HasSubstr;
using namespace mm;

namespace {

LoadedMesh read(const std::string& text, const std::string& name = "m.obj") {
  return load_mesh_from_memory(text, MeshFormat::kObj, name);
}

std::string read_error(const std::string& text) {
  try {
    read(text);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "read, but should have been refused:\n" << text;
  return {};
}

// A closed tetrahedron's four vertices, then `faces`.
std::string tetra(const std::string& faces) { return "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n" + faces; }
const std::string kFaces = "f 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n";

}  // namespace

TEST(ObjReader, ReadsEveryCornerForm) {
  // i, i/t, i//n, i/t/n and negative indices name the same faces.
  const auto plain = read(tetra(kFaces));
  const auto forms = read(tetra("vt 0 0\nvn 0 0 1\nf 1/1 3/1 2/1\nf 1//1 2//1 4//1\nf 2/1/1 3/1/1 4/1/1\nf -4 -1 -2\n"));
  ASSERT_EQ(forms.mesh->n_faces(), plain.mesh->n_faces());
  for (auto f : plain.mesh->faces()) {
    std::vector<int> a, b;
    for (auto v : plain.mesh->fv_range(f)) a.push_back(v.idx());
    for (auto v : forms.mesh->fv_range(forms.mesh->face_handle(f.idx()))) b.push_back(v.idx());
    EXPECT_EQ(a, b) << "face " << f.idx();
  }
}

TEST(ObjReader, LineEndingsCommentsAndSignsAsWritten) {
  // CRLF, a lone CR (old Mac files), a comment after a face, blanks and tabs, `+` signs, statements
  // it does not use (s, usemtl, mtllib, l), an exponent and a byte order mark: all the same
  // tetrahedron.
  const auto plain = read(tetra(kFaces));
  std::string crlf = tetra(kFaces);
  for (size_t i = crlf.find('\n'); i != std::string::npos; i = crlf.find('\n', i + 2)) crlf.replace(i, 1, "\r\n");
  std::string cr = tetra(kFaces);
  std::replace(cr.begin(), cr.end(), '\n', '\r');
  const std::string odd =
      "# a comment\nmtllib x.mtl\n\tv +0 0 0\nv 1e0 0 0 1\nv 0 +1.0 0\nv 0 0 10e-1\ns off\nusemtl red\nl 1 2\n"
      "f 1 3 2 # first\n  f\t1 2 4\nf 2 3 4\nf 1 4 3";
  const std::string bom = "\xEF\xBB\xBF" + tetra(kFaces);  // a UTF-8 byte order mark first
  for (const auto& text : {crlf, cr, odd, bom}) {
    const auto m = read(text);
    ASSERT_EQ(m.mesh->n_vertices(), plain.mesh->n_vertices());
    ASSERT_EQ(m.mesh->n_faces(), plain.mesh->n_faces());
    for (auto v : plain.mesh->vertices()) EXPECT_EQ(m.mesh->point(v), plain.mesh->point(v));
  }
}

TEST(ObjReader, LinesInMessagesCountEveryLineEnding) {
  EXPECT_THAT(read_error("v 0 0 0\r\nv 1 0 0\r\nv 0 nan 0\r\n"), HasSubstr("m.obj:3: vertex 3 has a non-finite coordinate"));
  EXPECT_THAT(read_error("v 0 0 0\rv 1 0\r"), HasSubstr("m.obj:2: vertex 2 needs three coordinates, found `v 1 0`"));
}

TEST(ObjReader, GroupsAsTheFormatHasThem) {
  // `g a b` is the group "a b"; `o` names by the rest of its line; a name used twice is one group,
  // numbered by its first face; faces before any name are "ungrouped" when others are named.
  const auto m = read(tetra("f 1 3 2\ng  left\t arm \nf 1 2 4\no body part\nf 2 3 4\ng left arm\nf 1 4 3\n"));
  EXPECT_EQ(m.group_names, (std::vector<std::string>{"ungrouped", "left arm", "body part"}));
  EXPECT_EQ(m.face_group, (std::vector<int>{0, 1, 2, 1}));
  // Without any name, one group named after the file; `g` with no name ends a name.
  const auto unnamed = read(tetra(kFaces), "tetra.obj");
  EXPECT_EQ(unnamed.group_names, (std::vector<std::string>{"tetra"}));
  const auto ended = read(tetra("g a\nf 1 3 2\ng \nf 1 2 4\nf 2 3 4\nf 1 4 3\n"));
  EXPECT_EQ(ended.group_names, (std::vector<std::string>{"a", "ungrouped"}));
  EXPECT_EQ(ended.face_group, (std::vector<int>{0, 1, 1, 1}));
  // A name without faces is no group.
  EXPECT_EQ(read(tetra("g empty\ng full\n" + kFaces)).group_names, (std::vector<std::string>{"full"}));
}

TEST(ObjReader, RefusesFaceCornersThatAreNoIndexWithTheLine) {
  EXPECT_THAT(read_error(tetra("f 1 3 2\nf 1 2 x\n")),
              HasSubstr("m.obj:6: face corner `x` is not a vertex index; write a face as `f 1 2 3`"));
  EXPECT_THAT(read_error(tetra("f 1 3 2/a\n")), HasSubstr("m.obj:5: face corner `2/a` is not a vertex index"));
  EXPECT_THAT(read_error(tetra("f 1 3 2/1/1/1\n")), HasSubstr("face corner `2/1/1/1` is not a vertex index"));
  EXPECT_THAT(read_error(tetra("f 0 1 2\n")), HasSubstr("m.obj:5: face corner `0` refers to vertex 0, but OBJ vertex indices start at 1"));
  EXPECT_THAT(read_error(tetra("f 1 2 -5\n")), HasSubstr("m.obj:5: face corner `-5` counts back 5 vertices, but only 4 come before this line"));
  EXPECT_THAT(read_error(tetra("f 1 2 99999999999\n")),
              HasSubstr("face corner `99999999999` refers to vertex 99999999999, but Metamorph reads meshes of up to"));
  EXPECT_THAT(read_error(tetra("f 1 2 999999999999999999999\n")), HasSubstr("face corner `999999999999999999999` is not a vertex index"));
  // An index past the last vertex is validation's message, as for every format.
  EXPECT_THAT(read_error(tetra("f 1 2 9\n")), HasSubstr("m.obj:5: face 1 refers to vertex 9, but the file has 4 vertices"));
}

TEST(ObjReader, NumbersReadBackBitForBit) {
  // Coordinates written with 17 significant digits (as obj_text writes frames) are read back as the
  // same doubles: std::from_chars rounds correctly. tinyobjloader, the reader before, summed the
  // digits one by one and missed the last bits of 64 % of such numbers.
  std::mt19937_64 rng(19);
  std::uniform_real_distribution<double> coordinate(-3.0, 3.0);
  std::string text;
  std::vector<double> written;
  char buffer[64];
  for (int i = 0; i < 4; ++i) {
    text += "v";
    for (int k = 0; k < 3; ++k) {
      const double x = i == 0 && k == 0 ? 0.1 : coordinate(rng) * std::pow(10.0, static_cast<int>(rng() % 7) - 3);
      std::snprintf(buffer, sizeof buffer, " %.17g", x);
      text += buffer;
      written.push_back(x);
    }
    text += "\n";
  }
  const auto m = read(text + kFaces);
  for (int i = 0; i < 4; ++i) {
    const int v = m.vertex_of_file_index[i];
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m.mesh->point(m.mesh->vertex_handle(v))[k], written[3 * i + k]) << i << " " << k;
  }
  // And a written mesh reads back exactly, through the writer itself.
  const auto sphere = read(sphere_obj(9, 13), "sphere.obj");
  const auto again = read(obj_text(*sphere.mesh, sphere.group_names, sphere.face_group), "again.obj");
  for (auto v : sphere.mesh->vertices()) EXPECT_EQ(again.mesh->point(v), sphere.mesh->point(v));
}
