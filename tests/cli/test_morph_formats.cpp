// `metamorph-cli morph --format obj|glb|png` (issue 10): the glb and png outputs, and that a refused
// format writes nothing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/project/gltf_export.h"
#include "tests/support.h"

using ::testing::HasSubstr;
using nlohmann::json;
namespace test = mm::test;

TEST(CliMorphFormats, GlbHasOneTargetPerFrameAfterTheFirst) {
  const auto dir = test::scratch_dir("cli-morph-glb");
  const auto r = test::run(test::cli() + " morph " + test::quoted(test::asset("T-U.mmproj")) +
                           " --frames 4 --format glb --duration 3 --out " + test::quoted(dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["format"], "glb");
  const auto glb = mm::read_glb(dir / "morph.glb");
  EXPECT_EQ(glb.morph_targets, 3);
  EXPECT_EQ(glb.target_names, (std::vector<std::string>{"frame_0001", "frame_0002", "frame_0003"}));
  ASSERT_EQ(glb.animation.times.size(), 4u);
  EXPECT_NEAR(glb.animation.times.back(), 3.0, 1e-6);
  EXPECT_EQ(json::parse(test::read_text(dir / "report.json"))["format"], "glb");
  EXPECT_FALSE(std::filesystem::exists(dir / "frame_0000.obj"));
}

TEST(CliMorphFormats, PngFramesAtTheChosenSize) {
  const auto dir = test::scratch_dir("cli-morph-png");
  const auto r = test::run(test::cli() + " morph " + test::quoted(test::asset("T-U.mmproj")) +
                           " --frames 3 --format png --size 200x150 --out " + test::quoted(dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"frame_0000.png", "frame_0001.png", "frame_0002.png"}) {
    const std::string png = test::read_text(dir / f);
    ASSERT_GT(png.size(), 24u) << f;
    EXPECT_EQ(png.substr(1, 3), "PNG");
    auto be32 = [&](size_t at) {
      return (unsigned(uint8_t(png[at])) << 24) | (unsigned(uint8_t(png[at + 1])) << 16) |
             (unsigned(uint8_t(png[at + 2])) << 8) | unsigned(uint8_t(png[at + 3]));
    };
    EXPECT_EQ(be32(16), 200u);
    EXPECT_EQ(be32(20), 150u);
  }
}

TEST(CliMorphFormats, RefusedFormatWritesNothing) {
  const auto dir = test::scratch_dir("cli-morph-format-refused");
  const auto r = test::run(test::cli() + " morph " + test::quoted(test::asset("T-U.mmproj")) + " --format fbx --out " + test::quoted(dir));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("unknown --format `fbx`"));
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  const auto s = test::run(test::cli() + " morph " + test::quoted(test::asset("T-U.mmproj")) +
                           " --format png --size 10x10 --out " + test::quoted(dir));
  EXPECT_EQ(s.exit_code, 1);
  EXPECT_THAT(s.err, HasSubstr("--size"));
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

// `--maps` (issue 15): a wrong value is refused before anything is read or written; the setting
// chosen is the one report.json names.
TEST(CliMorphFormats, MapsOptionIsCheckedAndReported) {
  const auto dir = test::scratch_dir("cli-morph-maps");
  const auto r = test::run(test::cli() + " morph " + test::quoted(test::asset("T-U.mmproj")) + " --maps conformal --out " + test::quoted(dir));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("unknown --maps `conformal`; use low-distortion (the default) or harmonic"));
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  const auto s = test::run(test::cli() + " morph " + test::quoted(test::asset("T-U.mmproj")) +
                           " --maps harmonic --frames 2 --out " + test::quoted(dir));
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const auto report = nlohmann::json::parse(std::ifstream(dir / "report.json"));
  EXPECT_EQ(report["param"]["maps"], "harmonic");
  EXPECT_GE(report["param"]["distortion"].get<double>(), 1.0);
  EXPECT_EQ(report["param"]["flipped_triangles"], 0);
}

// `--mesh remeshed` (issue 16): report.json "remesh" gives the overlay's and the remesh's size and
// shape and the two-sided distance; wrong values are refused before anything is written.
TEST(CliMorphFormats, RemeshedMeshIsReportedAndBadSettingsAreRefused) {
  const auto dir = test::scratch_dir("cli-morph-remesh");
  const std::string project = test::quoted(test::asset("T-U.mmproj"));
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"--mesh smooth", "unknown --mesh `smooth`"},
           {"--mesh remeshed --tolerance 0", "--tolerance 0: give a fraction"},
           {"--mesh remeshed --mode resample", "--mesh remeshed needs --mode overlay"}}) {
    const auto r = test::run(test::cli() + " morph " + project + " " + args + " --out " + test::quoted(dir));
    EXPECT_EQ(r.exit_code, 1) << args;
    EXPECT_THAT(r.err, HasSubstr(message)) << args;
    EXPECT_TRUE(std::filesystem::is_empty(dir)) << args;
  }
  const auto s = test::run(test::cli() + " morph " + project + " --mesh remeshed --frames 2 --out " + test::quoted(dir));
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const auto report = nlohmann::json::parse(std::ifstream(dir / "report.json"));
  const auto& remesh = report["remesh"];
  EXPECT_EQ(remesh["mesh"], "remeshed");
  EXPECT_EQ(remesh["budget"], 164);  // the larger input's vertex count (U)
  EXPECT_LT(remesh["remeshed"]["vertices"].get<int>(), remesh["exact"]["vertices"].get<int>());
  EXPECT_EQ(report["meta_mesh"]["vertices"], remesh["remeshed"]["vertices"]);
  EXPECT_LE(remesh["source_distance"].get<double>(), 0.002);
  EXPECT_LE(remesh["target_distance"].get<double>(), 0.002);
}
