// The glTF export of a morph (issue 10): the .glb is checked structurally here from its bytes, with
// nothing but the glTF 2.0 specification (GLB header and chunks, accessors inside buffer views inside
// the buffer, POSITION bounds, morph target counts, animation keys), then read back through
// core/project/gltf_export.h and compared frame by frame with what was written.
#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <nlohmann/json.hpp>

#include "core/base/error.h"
#include "core/interp/stage.h"
#include "core/project/gltf_export.h"
#include "core/project/morph.h"
#include "tests/support.h"

namespace mm {
namespace {

using nlohmann::json;

// A tetrahedron in two groups, moving and turning over `frames` frames.
MorphAnimation tetrahedron(int frames) {
  MorphAnimation a;
  a.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  a.face_group = {0, 0, 1, 1};
  a.group_names = {"base", "top"};
  a.group_colours = {{0.8f, 0.2f, 0.1f}, {0.1f, 0.5f, 0.9f}};
  for (int i = 0; i < frames; ++i) {
    const double f = double(i) / (frames - 1);
    a.frames.push_back({{0, 0, 0}, {1 + f, 0, 0}, {0, 1, f}, {0.2 * f, 0.3, 1 - 0.5 * f}});
    a.times.push_back(2 * f);
  }
  return a;
}

struct Glb {
  json gltf;
  std::string bin;
};

// Splits a .glb into its JSON and BIN chunks, checking the container (glTF 2.0, section "GLB File
// Format Specification").
Glb split_glb(const std::string& bytes) {
  auto u32 = [&](size_t at) {
    std::uint32_t v;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  Glb out;
  EXPECT_GE(bytes.size(), 20u);
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  EXPECT_EQ(u32(4), 2u);
  EXPECT_EQ(u32(8), bytes.size());
  size_t at = 12;
  while (at + 8 <= bytes.size()) {
    const std::uint32_t length = u32(at), type = u32(at + 4);
    EXPECT_EQ(length % 4, 0u);
    EXPECT_LE(at + 8 + length, bytes.size());
    const std::string chunk = bytes.substr(at + 8, length);
    if (type == 0x4E4F534A) out.gltf = json::parse(chunk);
    if (type == 0x004E4942) out.bin = chunk;
    at += 8 + length;
  }
  EXPECT_EQ(at, bytes.size());
  return out;
}

size_t component_size(int type) { return type == 5126 || type == 5125 ? 4 : type == 5123 || type == 5122 ? 2 : 1; }
size_t components(const std::string& type) { return type == "VEC3" ? 3 : type == "VEC4" ? 4 : type == "VEC2" ? 2 : 1; }

// Every structural rule the export relies on, from the JSON alone.
void check_structure(const Glb& glb, size_t frames, size_t vertices, size_t groups) {
  const json& g = glb.gltf;
  ASSERT_EQ(g["asset"]["version"], "2.0");
  ASSERT_EQ(g["buffers"].size(), 1u);
  EXPECT_FALSE(g["buffers"][0].contains("uri"));  // the BIN chunk
  EXPECT_LE(g["buffers"][0]["byteLength"].get<size_t>(), glb.bin.size());
  for (const auto& view : g["bufferViews"]) {
    const size_t offset = view.value("byteOffset", size_t{0}), length = view["byteLength"];
    EXPECT_GT(length, 0u);
    EXPECT_LE(offset + length, g["buffers"][0]["byteLength"].get<size_t>());
  }
  for (const auto& a : g["accessors"]) {
    const auto& view = g["bufferViews"][a["bufferView"].get<size_t>()];
    const size_t element = component_size(a["componentType"]) * components(a["type"]);
    const size_t stride = view.value("byteStride", element);
    const size_t end = a.value("byteOffset", size_t{0}) + (a["count"].get<size_t>() - 1) * stride + element;
    EXPECT_LE(end, view["byteLength"].get<size_t>()) << a.dump();
    EXPECT_EQ(a.value("byteOffset", size_t{0}) % component_size(a["componentType"]), 0u);
  }
  ASSERT_EQ(g["meshes"].size(), 1u);
  const auto& mesh = g["meshes"][0];
  const size_t targets = frames - 1;
  ASSERT_EQ(mesh["extras"]["targetNames"].size(), targets);
  EXPECT_EQ(mesh["extras"]["targetNames"][0], "frame_0001");
  EXPECT_EQ(mesh["weights"].size(), targets);
  ASSERT_EQ(mesh["primitives"].size(), groups);
  size_t indices = 0;
  for (const auto& p : mesh["primitives"]) {
    EXPECT_EQ(p.value("mode", 4), 4);
    const auto& position = g["accessors"][p["attributes"]["POSITION"].get<size_t>()];
    EXPECT_EQ(position["count"], vertices);
    EXPECT_EQ(position["type"], "VEC3");
    EXPECT_EQ(position["componentType"], 5126);
    EXPECT_EQ(position["min"].size(), 3u);
    EXPECT_EQ(position["max"].size(), 3u);
    ASSERT_EQ(p["targets"].size(), targets);
    for (const auto& t : p["targets"]) {
      const auto& a = g["accessors"][t["POSITION"].get<size_t>()];
      EXPECT_EQ(a["count"], vertices);
      EXPECT_EQ(a["min"].size(), 3u);
    }
    const auto& ia = g["accessors"][p["indices"].get<size_t>()];
    EXPECT_EQ(ia["count"].get<size_t>() % 3, 0u);
    indices += ia["count"].get<size_t>();
    EXPECT_EQ(g["bufferViews"][ia["bufferView"].get<size_t>()]["target"], 34963);
  }
  EXPECT_GT(indices, 0u);
  ASSERT_EQ(g["animations"].size(), 1u);
  const auto& anim = g["animations"][0];
  ASSERT_EQ(anim["channels"].size(), 1u);
  EXPECT_EQ(anim["channels"][0]["target"]["path"], "weights");
  EXPECT_EQ(g["nodes"][anim["channels"][0]["target"]["node"].get<size_t>()]["mesh"], 0);
  const auto& sampler = anim["samplers"][anim["channels"][0]["sampler"].get<size_t>()];
  EXPECT_EQ(sampler.value("interpolation", std::string("LINEAR")), "LINEAR");
  const auto& input = g["accessors"][sampler["input"].get<size_t>()];
  EXPECT_EQ(input["count"], frames);
  EXPECT_EQ(input["min"].size(), 1u);  // required for animation input
  EXPECT_EQ(g["accessors"][sampler["output"].get<size_t>()]["count"], frames * targets);
  EXPECT_EQ(g["scenes"][g.value("scene", 0)]["nodes"].size(), 1u);
}

double max_difference(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  double d = 0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

TEST(Gltf, TetrahedronRoundTrip) {
  const MorphAnimation a = tetrahedron(5);
  const std::string bytes = glb_bytes(a);
  check_structure(split_glb(bytes), 5, 4, 2);
  const GlbContents back = read_glb_bytes(bytes);
  EXPECT_EQ(back.morph_targets, 4);
  EXPECT_EQ(back.primitives, 2);
  EXPECT_EQ(back.target_names.size(), 4u);
  ASSERT_EQ(back.animation.frames.size(), 5u);
  ASSERT_EQ(back.animation.triangles.size(), 4u);
  EXPECT_EQ(back.animation.group_names, a.group_names);
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_NEAR(back.animation.times[i], a.times[i], 1e-6);
    EXPECT_LT(max_difference(back.animation.frames[i], a.frames[i]), 1e-6) << "frame " << i;
  }
  // The triangles come back by group, with the same vertices.
  std::multiset<std::array<int, 3>> written(a.triangles.begin(), a.triangles.end()),
      read(back.animation.triangles.begin(), back.animation.triangles.end());
  EXPECT_EQ(written, read);
}

TEST(Gltf, RefusesBadInputAndLeavesNoFile) {
  const auto dir = test::scratch_dir("gltf-refuse");
  MorphAnimation one = tetrahedron(2);
  one.frames.pop_back();
  one.times.pop_back();
  EXPECT_THROW(write_glb(dir / "one.glb", one), Error);
  MorphAnimation times = tetrahedron(3);
  times.times[2] = times.times[1];
  EXPECT_THROW(write_glb(dir / "times.glb", times), Error);
  MorphAnimation nan = tetrahedron(3);
  nan.frames[1][2].x() = std::nan("");
  EXPECT_THROW(write_glb(dir / "nan.glb", nan), Error);
  // A folder that cannot be made: nothing is written.
  test::run("touch '" + (dir / "file").string() + "'");
  EXPECT_THROW(write_glb(dir / "file" / "x.glb", tetrahedron(3)), Error);
  size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) entries += e.path().filename() != "file";
  EXPECT_EQ(entries, 0u);
  EXPECT_THROW(read_glb_bytes("not a glb"), Error);
}

// T-U through the real pipeline and the skeleton-guided evaluator, as the editor exports it.
TEST(Gltf, TUMorphRoundTrip) {
  const Document doc = Document::open(test::asset("T-U.mmproj"));
  const MorphStage stage = compute_morph(doc, {}, MetaMeshMode::kResample);
  const MetaMesh& meta = stage.result.meta;
  FrameEvaluator evaluator(meta, skeleton_morph(doc, stage.global), interpolation_spec(doc).settings);
  MorphAnimation a;
  a.triangles = triangle_indices(meta.mesh);
  a.face_group = meta.face_component;
  a.group_names = stage.node_names;
  const int frames = 9;
  for (int i = 0; i < frames; ++i) {
    std::vector<Eigen::Vector3d> p(evaluator.n_vertices());
    evaluator.evaluate(double(i) / (frames - 1), p);
    a.frames.push_back(p);
    a.times.push_back(i / 24.0);
  }
  const auto dir = test::scratch_dir("gltf-tu");
  write_glb(dir / "t-u.glb", a);
  check_structure(split_glb(test::read_text(dir / "t-u.glb")), frames, meta.n_vertices(), stage.node_names.size());
  const GlbContents back = read_glb(dir / "t-u.glb");
  ASSERT_EQ(back.animation.frames.size(), size_t(frames));
  ASSERT_EQ(back.animation.n_vertices(), meta.n_vertices());
  EXPECT_EQ(back.animation.triangles.size(), meta.n_faces());
  for (int i = 0; i < frames; ++i)
    EXPECT_LT(max_difference(back.animation.frames[i], a.frames[i]), 1e-5) << "frame " << i;
  // Frame 0 and the last are the T and the U (to float precision).
  EXPECT_LT(max_difference(back.animation.frames.front(), meta.source_position), 1e-5);
  EXPECT_LT(max_difference(back.animation.frames.back(), meta.target_position), 1e-5);
}

}  // namespace
}  // namespace mm
