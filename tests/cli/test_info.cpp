// metamorph-cli as a user runs it: JSON on stdout; errors on stderr, exit code 1, nothing on stdout.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "tests/support.h"

using ::testing::HasSubstr;
using nlohmann::json;
namespace test = mm::test;

TEST(CliInfo, MeshReport) {
  const auto r = test::run(test::cli() + " info " + test::quoted(test::asset("T.obj")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = json::parse(r.out);
  EXPECT_EQ(j["vertices"], 20);
  EXPECT_EQ(j["triangles"], 36);
  EXPECT_EQ(j["genus"], 0);
  EXPECT_EQ(j["closed"], true);
  EXPECT_TRUE(j["repairs"].empty());
  ASSERT_EQ(j["components"].size(), 3u);
  EXPECT_EQ(j["components"][1]["name"], "central");
  EXPECT_EQ(j["components"][1]["triangles"], 16);
  EXPECT_EQ(j["components"][1]["boundaries"], 2);
  EXPECT_EQ(j["components"][1]["genus"], 0);
  ASSERT_EQ(j["connections"].size(), 2u);
  EXPECT_EQ(j["connections"][0]["components"], json::array({"left", "central"}));
  EXPECT_EQ(j["connections"][0]["edges"], 4);
}

TEST(CliInfo, RepairsOfTheCow) {
  MM_REQUIRE_DEMO_MESHES();
  const auto r = test::run(test::cli() + " info " + test::quoted(test::asset("cow.obj")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = json::parse(r.out);
  ASSERT_EQ(j["repairs"].size(), 1u);
  EXPECT_EQ(j["repairs"][0]["kind"], "split_pinched_vertices");
  EXPECT_EQ(j["vertices"], 2904);
}

TEST(CliInfo, ProjectReport) {
  MM_REQUIRE_DEMO_MESHES();
  const auto r = test::run(test::cli() + " info " + test::quoted(test::asset("cow-triceratops.mmproj")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = json::parse(r.out);
  EXPECT_EQ(j["source"]["components"].size(), 15u);
  EXPECT_EQ(j["target"]["components"].size(), 9u);
  EXPECT_EQ(j["source"]["connections"].size(), 14u);
  EXPECT_EQ(j["constraints"], 2);
}

TEST(CliInfo, BadInputExitsOneWithAMessageAndNoStdout) {
  const auto r = test::run(test::cli() + " info " + test::quoted(test::data("broken/two_pieces.obj")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_THAT(r.err, HasSubstr("metamorph-cli: error: two_pieces.obj: the mesh has 2 disconnected pieces"));
  EXPECT_THAT(r.err, ::testing::Not(HasSubstr("terminate called")));
}

TEST(CliInfo, MissingArgumentAndHelp) {
  const auto missing = test::run(test::cli() + " info");
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_THAT(missing.err, HasSubstr("file is required"));
  const auto help = test::run(test::cli() + " info --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("Print what Metamorph sees"));
  const auto top = test::run(test::cli() + " --help");
  EXPECT_EQ(top.exit_code, 0);
  for (const char* sub : {"info", "decompose", "demo-assets"}) EXPECT_THAT(top.out, HasSubstr(sub));
}

TEST(CliDecompose, WritesOneGroupPerComponent) {
  MM_REQUIRE_DEMO_MESHES();
  const auto dir = test::scratch_dir("cli-decompose");
  const auto r = test::run(test::cli() + " decompose " + test::quoted(test::asset("cow-triceratops.mmproj")) + " --out " + test::quoted(dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto info = test::run(test::cli() + " info " + test::quoted(dir / "source.obj"));
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const auto j = json::parse(info.out);
  EXPECT_EQ(j["components"].size(), 15u);
  EXPECT_EQ(j["connections"].size(), 14u);
  // The split pinch is written as two vertices at one position: reloading welds and splits it again.
  EXPECT_EQ(j["vertices"], 2904);
  ASSERT_EQ(j["repairs"].size(), 2u);
  EXPECT_EQ(j["repairs"][0]["kind"], "welded_vertices");
  EXPECT_EQ(j["repairs"][1]["kind"], "split_pinched_vertices");
}

TEST(CliDemoAssets, RegeneratesTheShippedFiles) {
  const auto dir = test::scratch_dir("cli-demo-assets");
  const auto r = test::run(test::cli() + " demo-assets --out " + test::quoted(dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::read_text(dir / "T.obj"), test::read_text(test::asset("T.obj")));
  EXPECT_EQ(test::read_text(dir / "U.obj"), test::read_text(test::asset("U.obj")));
}

TEST(CliCorrespond, TUReport) {
  const auto r = test::run(test::cli() + " correspond " + test::quoted(test::asset("T-U.mmproj")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = json::parse(r.out);
  ASSERT_EQ(j["constraints"].size(), 2u);
  EXPECT_EQ(j["constraints"][0]["source"], json::array({"left"}));
  const auto& components = j["correspondence"]["components"];
  ASSERT_EQ(components.size(), 3u);
  bool central_null = false;
  for (const auto& c : components) central_null |= c["source"] == json::array({"central"}) && c["target"].empty();
  EXPECT_TRUE(central_null);
}

TEST(CliCorrespond, BrokenProjectExitsOne) {
  const auto r = test::run(test::cli() + " correspond " + test::quoted(test::data("broken/no_faces.obj")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(r.out.empty());
  EXPECT_THAT(r.err, HasSubstr("not valid JSON"));
}

TEST(CliMorph, WritesFramesAndReport) {
  const auto dir = test::scratch_dir("cli-morph");
  const auto r = test::run(test::cli() + " morph " + test::quoted(test::asset("T-U.mmproj")) + " --frames 3 --out " + test::quoted(dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"frame_0000.obj", "frame_0001.obj", "frame_0002.obj", "report.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  const auto report = json::parse(test::read_text(dir / "report.json"));
  EXPECT_EQ(report["meta_mesh"]["closed"], true);
  EXPECT_EQ(report["meta_mesh"]["genus"], 0);
  EXPECT_EQ(report["param"]["flipped_triangles"], 0);
  EXPECT_LE(report["fidelity"]["source_max_distance"].get<double>(), 1e-9);
  EXPECT_EQ(report["components"]["null"], 1);
  for (const char* stage : {"load", "global", "local", "patches", "param", "merge", "frames"})
    EXPECT_TRUE(report["timings_ms"].contains(stage)) << stage;
  // The project's settings (none: the gradient method), each frame measured.
  EXPECT_EQ(report["method"], "gradient");
  EXPECT_EQ(report["interpolation"]["method"], "gradient");
  EXPECT_TRUE(report["interpolation"]["binding"].is_null());  // the skeleton method's alone
  ASSERT_EQ(report["interpolation"]["frames"].size(), 3u);
  for (const auto& f : report["interpolation"]["frames"]) {
    EXPECT_GT(f["volume"].get<double>(), 0);
    EXPECT_GT(f["area"].get<double>(), 0);
  }
  // Frame 0 is the T: the meta-components are its groups.
  const auto info = json::parse(test::run(test::cli() + " info " + test::quoted(dir / "frame_0000.obj")).out);
  EXPECT_EQ(info["components"].size(), 3u);
  EXPECT_EQ(info["genus"], 0);
}

// The skeleton-guided and the linear morph agree at the ends and differ in between (the T's arms
// swing down into the U's legs instead of sliding through the corner).
TEST(CliMorph, MethodsAgreeAtTheEndsOnly) {
  // Per method and frame, the centroids of the meta-components.
  std::map<std::string, std::vector<std::vector<double>>> frames;
  for (const char* method : {"skeleton", "linear"}) {
    const auto dir = test::scratch_dir(std::string("cli-morph-") + method);
    const auto r = test::run(test::cli() + " morph " + test::quoted(test::asset("T-U.mmproj")) + " --frames 3 --method " +
                             method + " --out " + test::quoted(dir));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(json::parse(test::read_text(dir / "report.json"))["interpolation"]["method"], method);
    for (const char* f : {"frame_0000.obj", "frame_0001.obj", "frame_0002.obj"}) {
      const auto info = test::run(test::cli() + " info " + test::quoted(dir / f));
      ASSERT_EQ(info.exit_code, 0) << info.err;
      std::vector<double> centroids;
      const auto parsed = json::parse(info.out);
      for (const auto& c : parsed["components"])
        for (double x : c["centroid"]) centroids.push_back(x);
      frames[method].push_back(centroids);
    }
  }
  auto distance = [&](int frame) {
    const auto &a = frames["skeleton"][frame], &b = frames["linear"][frame];
    EXPECT_EQ(a.size(), b.size());
    double d = 0;
    for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) d = std::max(d, std::abs(a[i] - b[i]));
    return d;
  };
  EXPECT_LT(distance(0), 1e-9);
  EXPECT_LT(distance(2), 1e-9);
  EXPECT_GT(distance(1), 0.05);
}

TEST(CliMorph, FailureWritesNothing) {
  const auto dir = test::scratch_dir("cli-morph-fail");
  const auto r = test::run(test::cli() + " morph " + test::quoted(test::asset("T-U.mmproj")) + " --frames 1 --out " + test::quoted(dir));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("--frames must be at least 2"));
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  const auto bad = test::run(test::cli() + " morph " + test::quoted(test::asset("T-U.mmproj")) + " --method warp --out " + test::quoted(dir));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.err, HasSubstr("unknown --method `warp`"));
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  const auto binding = test::run(test::cli() + " morph " + test::quoted(test::asset("T-U.mmproj")) + " --binding triple --out " +
                                 test::quoted(dir));
  EXPECT_EQ(binding.exit_code, 1);
  EXPECT_THAT(binding.err, HasSubstr("unknown --binding `triple`; use single, double (thesis 5.4.2, 5.4.3) or smooth"));
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  const auto mixed = test::run(test::cli() + " morph " + test::quoted(test::asset("T-U.mmproj")) +
                               " --method gradient --binding double --out " + test::quoted(dir));
  EXPECT_EQ(mixed.exit_code, 1);
  EXPECT_THAT(mixed.err, HasSubstr("--binding applies to the skeleton-guided method only, not to --method gradient"));
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

// --binding double and smooth are taken and reported; T-U's frames flip fewer triangles with smooth
// binding (the default) than with double binding, on the thesis's harmonic maps (with the default
// low-distortion maps both flip once over the 11 frames).
TEST(CliMorph, SmoothBinding) {
  std::map<std::string, int> flips;
  for (const char* binding : {"double", "smooth"}) {
    const auto dir = test::scratch_dir(std::string("cli-morph-binding-") + binding);
    const auto r = test::run(test::cli() + " morph " + test::quoted(test::asset("T-U.mmproj")) + " --frames 11 --maps harmonic --binding " +
                             binding + " --out " + test::quoted(dir));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto report = json::parse(test::read_text(dir / "report.json"));
    EXPECT_EQ(report["method"], "skeleton");  // a binding asks for the skeleton-guided method
    EXPECT_EQ(report["interpolation"]["binding"], binding);
    for (const auto& f : report["interpolation"]["frames"]) flips[binding] += f["step_flips"].get<int>();
  }
  EXPECT_LT(flips["smooth"], flips["double"]);
}

TEST(CliCorrespond, LayoutsOfEveryPair) {
  MM_REQUIRE_DEMO_MESHES();
  const auto r = test::run(test::cli() + " correspond " + test::quoted(test::asset("cow-triceratops.mmproj")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = json::parse(r.out);
  ASSERT_EQ(j["layouts"].size(), 9u);
  for (const auto& l : j["layouts"]) {
    EXPECT_EQ(l["status"], "compatible") << l["pair"];
    ASSERT_FALSE(l["patches"].empty());
    for (const auto& p : l["patches"]) EXPECT_FALSE(p["corners"].empty());
    for (const auto& s : l["sides"]) {
      EXPECT_GE(s["source"].size(), 2u);
      EXPECT_GE(s["target"].size(), 2u);
    }
    EXPECT_TRUE(l["refinement_vertices"].contains("source"));
  }
}

// Both programs run themselves again once with glibc's huge-page tunables (app/common/large_pages,
// issue 19): the answers, and the refusals, are the same with them, without them
// (METAMORPH_SMALL_PAGES) and with tunables of the user's own (then left as they are).
TEST(CliInfo, TheSameWithAndWithoutLargePages) {
  const std::string mesh = test::quoted(test::asset("T.obj"));
  const auto large = test::run(test::cli() + " info " + mesh);
  const auto small = test::run("METAMORPH_SMALL_PAGES=1 " + test::cli() + " info " + mesh);
  const auto own = test::run("GLIBC_TUNABLES=glibc.malloc.tcache_count=0 " + test::cli() + " info " + mesh);
  ASSERT_EQ(large.exit_code, 0) << large.err;
  EXPECT_EQ(small.exit_code, 0);
  EXPECT_EQ(own.exit_code, 0);
  EXPECT_EQ(large.out, small.out);
  EXPECT_EQ(large.out, own.out);
  const auto refused = test::run(test::cli() + " info /nonexistent/mesh.obj");
  const auto refused_small = test::run("METAMORPH_SMALL_PAGES=1 " + test::cli() + " info /nonexistent/mesh.obj");
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_EQ(refused.err, refused_small.err);
  EXPECT_THAT(refused.err, HasSubstr("no such file"));
}
