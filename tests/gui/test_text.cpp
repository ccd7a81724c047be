// The UI's text helpers: counts with the right plural (issue 21, item 7: "1 components").
#include <gtest/gtest.h>

#include "gui/text.h"

namespace mm::gui {
namespace {

TEST(Text, CountsTakeTheSingularForOne) {
  EXPECT_EQ(count(1, "component"), "1 component");
  EXPECT_EQ(count(2, "component"), "2 components");
  EXPECT_EQ(count(0, "constraint"), "0 constraints");
  EXPECT_EQ(count(1, "link"), "1 link");
  EXPECT_EQ(count(3, "vertex", "vertices"), "3 vertices");
  EXPECT_EQ(count(1, "vertex", "vertices"), "1 vertex");
  EXPECT_EQ(count(-1, "frame"), "-1 frames");
}

}  // namespace
}  // namespace mm::gui
