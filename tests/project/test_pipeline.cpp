// The global stage of the demo projects: the complete correspondence the thesis expects.
#include <gtest/gtest.h>

#include <map>

#include "core/project/pipeline.h"
#include "tests/support.h"

using namespace mm;

namespace {
// "source-names -> target-names" for every correspondence node.
std::map<std::string, std::string> pairs(const Document& doc, const GlobalStage& stage) {
  std::map<std::string, std::string> out;
  auto names = [&](Side side, const std::vector<ComponentId>& ids) {
    std::string s;
    for (auto id : ids) s += (s.empty() ? "" : "+") + doc.model(side).decomposition.find(id)->name;
    return s.empty() ? std::string("null") : s;
  };
  for (const auto& node : stage.common.nodes) {
    const auto src = names(Side::kSource, node.source), tgt = names(Side::kTarget, node.target);
    out[node.source.empty() ? "null:" + tgt : src] = tgt;
  }
  return out;
}
}  // namespace

TEST(GlobalStage, TUCentralHasNoCounterpart) {
  const auto doc = Document::open(test::asset("T-U.mmproj"));
  const auto stage = compute_global(doc);
  EXPECT_EQ(pairs(doc, stage), (std::map<std::string, std::string>{{"left", "left"}, {"right", "right"}, {"central", "null"}}));
  // G_st: the two connections of central-T have no counterpart, the U's connection neither (Fig 4.14).
  EXPECT_EQ(stage.common.edges.size(), 3u);
}

TEST(GlobalStage, CowTriceratopsWithBodiesAndHeadsPaired) {
  MM_REQUIRE_DEMO_MESHES();
  const auto doc = Document::open(test::asset("cow-triceratops.mmproj"));
  const auto p = pairs(doc, compute_global(doc));
  // Legs pair side by side and front to back; the tails pair; the teats and the cow's horns have no
  // counterpart; the ears pair with the triceratops's horns (nearer in the head-and-body frame).
  EXPECT_EQ(p.at("leg-front-left"), "leg-front-left");
  EXPECT_EQ(p.at("leg-front-right"), "leg-front-right");
  EXPECT_EQ(p.at("leg-back-left"), "leg-back-left");
  EXPECT_EQ(p.at("leg-back-right"), "leg-back-right");
  EXPECT_EQ(p.at("tail"), "tail");
  EXPECT_EQ(p.at("body"), "body");
  EXPECT_EQ(p.at("head"), "head");
  for (const char* teat : {"teat-front-left", "teat-front-right", "teat-back-left", "teat-back-right"}) EXPECT_EQ(p.at(teat), "null");
  EXPECT_EQ(p.at("ear-left"), "horn-left");
  EXPECT_EQ(p.at("ear-right"), "horn-right");
  EXPECT_EQ(p.at("horn-left"), "null");
  EXPECT_EQ(p.at("horn-right"), "null");
}
