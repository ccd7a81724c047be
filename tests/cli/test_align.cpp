// metamorph-cli align (issue 18, item 1): the target's alignment onto the source as JSON, written
// into the project with --out; the written project opens with the target placed so.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/support.h"

using ::testing::HasSubstr;
using nlohmann::json;
namespace test = mm::test;

// T-U with the U turned on its side, larger and moved, as a user might have placed it by hand.
std::filesystem::path turned_tu(const std::filesystem::path& dir) {
  auto project = json::parse(test::read_text(test::asset("T-U.mmproj")));
  project["source"]["mesh"] = test::asset("T.obj").string();
  project["target"]["mesh"] = test::asset("U.obj").string();
  project["target"]["placement"] = {{"rotation", {std::sqrt(0.5), std::sqrt(0.5), 0, 0}}, {"scale", 3}, {"translation", {4, 0, -2}}};
  const auto path = dir / "turned.mmproj";
  std::ofstream(path) << project.dump(2) << "\n";
  return path;
}

TEST(CliAlign, PrintsTheAlignmentAndWritesItIntoTheProject) {
  const auto dir = test::scratch_dir("cli-align");
  const auto turned = turned_tu(dir);
  const auto r = test::run(test::cli() + " align " + test::quoted(turned));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = json::parse(r.out);
  // The U and the T lie on each other as their files have them: the alignment puts the U back.
  EXPECT_EQ(j["placement"], json::parse(R"({"rotation": [1, 0, 0, 0], "scale": 1, "translation": [0, 0, 0]})"));
  EXPECT_EQ(j["starts"], 25);
  EXPECT_EQ(j["landmarks"], 0);  // T-U pairs lines, not vertices
  EXPECT_EQ(j["distance"]["aligned"], j["distance"]["files"]);  // not moved at all
  EXPECT_GT(j["distance"]["current"].get<double>(), 3 * j["distance"]["aligned"].get<double>());
  EXPECT_FALSE(j.contains("written"));
  EXPECT_TRUE(json::parse(test::read_text(turned))["target"].contains("placement"));  // not written

  const auto out = dir / "aligned.mmproj";
  const auto w = test::run(test::cli() + " align " + test::quoted(turned) + " --out " + test::quoted(out));
  ASSERT_EQ(w.exit_code, 0) << w.err;
  const auto written = json::parse(w.out);
  EXPECT_EQ(written["placement"], j["placement"]);
  EXPECT_EQ(written["written"], out.string());
  const auto project = json::parse(test::read_text(out));
  EXPECT_FALSE(project["target"].contains("placement"));  // the identity is not written
  EXPECT_EQ(project["constraints"].size(), 2u);             // the rest of the project as it was

  // Aligning the aligned project again finds it aligned.
  const auto again = test::run(test::cli() + " align " + test::quoted(out));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const auto k = json::parse(again.out);
  EXPECT_NEAR(k["distance"]["current"].get<double>(), j["distance"]["aligned"].get<double>(), 1e-9);
  EXPECT_EQ(k["placement"], j["placement"]);
}

TEST(CliAlign, TheDemosTriceratopsIsPlacedOnTheCowAndTheProjectKeepsIt) {
  MM_REQUIRE_DEMO_MESHES();
  const auto dir = test::scratch_dir("cli-align-demo");
  const auto out = dir / "aligned.mmproj";
  const auto w = test::run(test::cli() + " align " + test::quoted(test::asset("cow-triceratops.mmproj")) + " --out " +
                           test::quoted(out));
  ASSERT_EQ(w.exit_code, 0) << w.err;
  const auto j = json::parse(w.out);
  EXPECT_LT(j["distance"]["aligned"].get<double>(), 0.6 * j["distance"]["files"].get<double>());
  EXPECT_LT(j["placement"]["scale"].get<double>(), 0.9);  // the triceratops is the larger of the two
  EXPECT_EQ(json::parse(test::read_text(out))["target"]["placement"], j["placement"]);  // exactly what was printed
  // The components report where the placed target's parts are.
  const auto d = test::run(test::cli() + " decompose " + test::quoted(out) + " --out " + test::quoted(dir / "parts"));
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_EQ(json::parse(d.out)["target"]["placement"], j["placement"]);
  const auto again = test::run(test::cli() + " align " + test::quoted(out));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NEAR(json::parse(again.out)["distance"]["current"].get<double>(), j["distance"]["aligned"].get<double>(), 1e-4);
}

TEST(CliAlign, AMissingProjectIsRefusedWithNothingOnStdout) {
  const auto r = test::run(test::cli() + " align /nonexistent/p.mmproj");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(r.out.empty());
  EXPECT_THAT(r.err, HasSubstr("p.mmproj"));
}
