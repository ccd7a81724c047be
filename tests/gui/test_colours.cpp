// Component colours: corresponding components share one, user colours override, nulls are marked.
#include <gtest/gtest.h>

#include "gui/colours.h"

namespace mm::gui {
namespace {

TEST(Colours, PaletteColoursAreDistinct) {
  for (int i = 0; i < 30; ++i)
    for (int j = i + 1; j < 30; ++j)
      EXPECT_GT(glm::length(palette_colour(i) - palette_colour(j)), 0.05f) << i << " vs " << j;
}

TEST(Colours, CorrespondingComponentsShareAColour) {
  ColourInput in;
  in.components = {{{10, 11, 12}, {20, 21}}};
  const std::vector<DeducedPair> pairs = {
      {{10}, {21}, "deduced", false}, {{11}, {}, "null (H1)", false}, {{12}, {20}, "deduced", false}};
  in.pairs = &pairs;
  const ComponentColours c = assign_colours(in);
  EXPECT_EQ(c.colour[0].at(10), c.colour[1].at(21));
  EXPECT_EQ(c.colour[0].at(12), c.colour[1].at(20));
  EXPECT_NE(c.colour[0].at(10), c.colour[0].at(12));
  EXPECT_NE(c.colour[0].at(11), c.colour[0].at(10));
  EXPECT_TRUE(c.null[0].count(11));
  EXPECT_FALSE(c.null[0].count(10));
  EXPECT_TRUE(c.null[1].empty());
  // Source colours follow the source list, whatever the pairs.
  EXPECT_EQ(c.colour[0].at(10), palette_colour(0));
  EXPECT_EQ(c.colour[0].at(12), palette_colour(2));
}

TEST(Colours, UserColourOverridesForTheComponentAndItsPartner) {
  ColourInput in;
  in.components = {{{1, 2}, {5, 6}}};
  const std::vector<DeducedPair> pairs = {{{1}, {6}, "deduced", false}, {{2}, {5}, "deduced", false}};
  in.pairs = &pairs;
  in.user[1][6] = glm::vec3(0.1f, 0.2f, 0.3f);  // on the target side
  in.user[0][2] = glm::vec3(0.9f, 0.9f, 0.1f);
  in.user[1][5] = glm::vec3(0.0f, 0.5f, 0.0f);  // both partners coloured: each keeps its own
  const ComponentColours c = assign_colours(in);
  EXPECT_EQ(c.colour[0].at(1), glm::vec3(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(c.colour[1].at(6), glm::vec3(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(c.colour[0].at(2), glm::vec3(0.9f, 0.9f, 0.1f));
  EXPECT_EQ(c.colour[1].at(5), glm::vec3(0.0f, 0.5f, 0.0f));
}

TEST(Colours, StaleAndMissingPairsStillColourEveryComponent) {
  ColourInput in;
  in.components = {{{1, 2}, {3}}};
  const std::vector<DeducedPair> pairs = {{{1, 99}, {3}, "deduced", false}};  // 99 no longer exists
  in.pairs = &pairs;
  const ComponentColours c = assign_colours(in);
  ASSERT_EQ(c.colour[0].size(), 2u);
  ASSERT_EQ(c.colour[1].size(), 1u);
  EXPECT_EQ(c.colour[0].at(1), c.colour[1].at(3));
  ColourInput none;
  none.components = {{{1}, {2}}};
  const ComponentColours d = assign_colours(none);
  EXPECT_NE(d.colour[0].at(1), d.colour[1].at(2));
}

TEST(Colours, HighlightAndBlinkDifferFromTheBase) {
  const glm::vec3 c = palette_colour(1);
  EXPECT_GT(glm::length(selected_colour(c) - c), 0.3f);
  EXPECT_LT(glm::length(blink_colour(c, 0.0) - c), 1e-6f);  // blinking starts at the base colour
  EXPECT_GT(glm::length(blink_colour(c, 0.5) - c), 0.2f);   // and peaks half a period later
}

}  // namespace
}  // namespace mm::gui
