#include <gtest/gtest.h>

#include "core/base/error.h"

TEST(Error, CatJoinsMixedArguments) { EXPECT_EQ(mm::cat("v", 3, ": ", 1.5), "v3: 1.5"); }

TEST(Error, AssertThrowsInternalErrorNamingTheCondition) {
  try {
    MM_ASSERT(1 + 1 == 3, "arithmetic is ", "broken");
    FAIL() << "MM_ASSERT did not throw";
  } catch (const mm::InternalError& e) {
    std::string what = e.what();
    EXPECT_NE(what.find("1 + 1 == 3"), std::string::npos) << what;
    EXPECT_NE(what.find("arithmetic is broken"), std::string::npos) << what;
    EXPECT_NE(what.find("test_error.cpp"), std::string::npos) << what;
  }
}

TEST(Error, AssertWithoutDetailIsAccepted) { EXPECT_THROW(MM_ASSERT(false), mm::InternalError); }
