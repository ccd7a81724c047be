// `metamorph-cli correspond PROJECT`: the "local" section (core/local/report.h) for the T-U demo.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/support.h"

using nlohmann::json;

TEST(LocalCli, CorrespondPrintsTheLocalFeaturePairs) {
  const auto r = mm::test::run(mm::test::cli() + " correspond '" + mm::test::asset("T-U.mmproj").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json out = json::parse(r.out);
  ASSERT_TRUE(out.contains("local"));
  const json& local = out["local"];
  ASSERT_EQ(local["pairs"].size(), 2u);
  EXPECT_EQ(local["counts"], json::parse(R"({"user": 2, "implied": 2, "assumed": 2})"));
  const json& left = local["pairs"][0];
  EXPECT_EQ(left["pair"], "left \u2194 left");
  EXPECT_EQ(left["counts"], json::parse(R"({"user": 1, "implied": 1, "assumed": 1})"));
  EXPECT_EQ(left["potential"], json::array());
  const json& line = left["features"][0];
  EXPECT_EQ(line["origin"], "user");
  EXPECT_EQ(line["rule"], "user");
  EXPECT_EQ(line["user_pair"], 1);
  EXPECT_EQ(line["type"], "line");
  EXPECT_EQ(line["source"]["vertices"], json::parse("[6, 7]"));  // the picks, OBJ indices
  EXPECT_EQ(line["source"]["path"], json::parse("[6, 7]"));
  EXPECT_EQ(line["target"]["path"].front(), 81);
  EXPECT_EQ(line["target"]["path"].back(), 1);
  const json& loop = left["features"][1];
  EXPECT_EQ(loop["origin"], "implied");
  EXPECT_EQ(loop["rule"], "null-component");
  EXPECT_EQ(loop["type"], "loop");
  EXPECT_EQ(loop["source"]["path"].size(), 4u);
  EXPECT_EQ(loop["source"]["vertices"].size(), 2u);  // its feature vertices: the line end and the opposite
  EXPECT_FALSE(loop["reason"].get<std::string>().empty());
  const json& opposite = left["features"][2];
  EXPECT_EQ(opposite["origin"], "assumed");
  EXPECT_EQ(opposite["rule"], "loop-opposite");
  EXPECT_EQ(opposite["source"]["vertices"], json::parse("[19]"));
  EXPECT_FALSE(opposite["source"].contains("path"));
  ASSERT_EQ(local["null"].size(), 1u);
  EXPECT_EQ(local["null"][0]["components"], json::parse(R"(["central"])"));
  EXPECT_EQ(local["null"][0]["status"], "constructed");
  EXPECT_EQ(local["null"][0]["boundaries"].size(), 2u);
  EXPECT_EQ(local["inactive"], json::array());
}
