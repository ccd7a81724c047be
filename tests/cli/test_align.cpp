// metamorph-cli align (issue 18, item 1): the target's alignment onto the source as JSON, written
// into the project with --out; the written project opens with the target placed so.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/support.h"

using ::testing::HasSubstr;
using nlohmann::json;
namespace test = mm::test;

TEST(CliAlign, PrintsTheAlignmentAndWritesItIntoTheProject) {
  const auto dir = test::scratch_dir("cli-align");
  const auto r = test::run(test::cli() + " align " + test::quoted(test::asset("T-U.mmproj")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = json::parse(r.out);
  ASSERT_EQ(j["placement"]["rotation"].size(), 4u);
  EXPECT_GT(j["placement"]["scale"].get<double>(), 0);
  EXPECT_EQ(j["starts"], 25);
  EXPECT_LE(j["distance"]["aligned"].get<double>(), j["distance"]["files"].get<double>());
  EXPECT_EQ(j["distance"]["current"], j["distance"]["files"]);  // T-U's target is where its file has it
  EXPECT_FALSE(j.contains("written"));

  const auto out = dir / "aligned.mmproj";
  const auto w = test::run(test::cli() + " align " + test::quoted(test::asset("T-U.mmproj")) + " --out " + test::quoted(out));
  ASSERT_EQ(w.exit_code, 0) << w.err;
  const auto written = json::parse(w.out);
  EXPECT_EQ(written["placement"], j["placement"]);
  EXPECT_EQ(written["written"], out.string());
  const auto project = json::parse(test::read_text(out));
  EXPECT_EQ(project["target"]["placement"], j["placement"]);  // exactly what was printed
  EXPECT_FALSE(project["source"].contains("placement"));
  EXPECT_EQ(project["constraints"].size(), 2u);  // the rest of the project as it was

  // Aligning the aligned project again starts from where the target is now and finds the same.
  const auto again = test::run(test::cli() + " align " + test::quoted(out));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const auto k = json::parse(again.out);
  EXPECT_NEAR(k["distance"]["current"].get<double>(), j["distance"]["aligned"].get<double>(), 1e-4);
  EXPECT_NEAR(k["distance"]["aligned"].get<double>(), j["distance"]["aligned"].get<double>(), 1e-4);
  EXPECT_NEAR(k["placement"]["scale"].get<double>(), j["placement"]["scale"].get<double>(), 1e-9);

  // The components report where the placed target's parts are.
  const auto d = test::run(test::cli() + " decompose " + test::quoted(out) + " --out " + test::quoted(dir / "parts"));
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_EQ(json::parse(d.out)["target"]["placement"], j["placement"]);
}

TEST(CliAlign, AMissingProjectIsRefusedWithNothingOnStdout) {
  const auto r = test::run(test::cli() + " align /nonexistent/p.mmproj");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(r.out.empty());
  EXPECT_THAT(r.err, HasSubstr("p.mmproj"));
}
