// Component colours: corresponding components share one, user colours override, nulls are marked.
#include <gtest/gtest.h>

#include "gui/colours.h"

namespace mm::gui {
namespace {

TEST(Colours, PaletteColoursAreDistinctAndNotTheSelectionColour) {
  for (int i = 0; i < 30; ++i) {
    for (int j = i + 1; j < 30; ++j)
      EXPECT_GT(glm::length(palette_colour(i) - palette_colour(j)), 0.05f) << i << " vs " << j;
    EXPECT_GT(glm::length(palette_colour(i) - kSelectionColour), 0.25f) << i;
  }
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
  // Without palette entries, colours follow the ids.
  EXPECT_EQ(c.colour[0].at(10), palette_colour(10));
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

TEST(Colours, PaletteEntriesAreStableAndNeighboursDiffer) {
  // A chain 0-1-2-3 on the source; target 0-1.
  auto neighbours = [](int side, int id) {
    std::vector<int> n;
    if (side == 0) {
      if (id > 0 && id < 100) n.push_back(id - 1);
      if (id < 3) n.push_back(id + 1);
      if (id == 5 || id == 6) n = {0, 2};  // the parts of a cut of 1
    }
    return n;
  };
  std::array<std::map<int, int>, 2> palette;
  choose_palette({{{0, 1, 2, 3}, {0, 1}}}, neighbours, palette);
  std::set<int> used;
  for (int s = 0; s < 2; ++s)
    for (auto [id, entry] : palette[s]) used.insert(entry);
  EXPECT_EQ(used.size(), 6u);  // all distinct while the palette lasts
  // Component 1 is cut into 5 and 6: the others keep their entries; the parts differ from their
  // neighbours.
  const auto before = palette;
  choose_palette({{{0, 2, 3, 5, 6}, {0, 1}}}, neighbours, palette);
  for (int id : {0, 2, 3}) EXPECT_EQ(palette[0].at(id), before[0].at(id));
  for (int part : {5, 6})
    for (int n : {0, 2}) EXPECT_NE(palette[0].at(part), palette[0].at(n));
  // Many components: neighbours still differ.
  std::array<std::vector<int>, 2> many;
  for (int i = 0; i < 40; ++i) many[0].push_back(i);
  std::array<std::map<int, int>, 2> big;
  choose_palette(many, neighbours, big);
  for (int i = 0; i + 1 < 4; ++i) EXPECT_NE(big[0].at(i), big[0].at(i + 1));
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
