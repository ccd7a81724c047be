// on_two_threads (core/base/two_threads.h): both pieces run, at once, and a failure of either comes
// back to the caller only after both have finished.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "core/base/two_threads.h"

using namespace mm;

TEST(TwoThreads, RunsBothOnDifferentThreads) {
  std::thread::id a, b;
  on_two_threads([&] { a = std::this_thread::get_id(); }, [&] { b = std::this_thread::get_id(); });
  EXPECT_EQ(a, std::this_thread::get_id());
  EXPECT_NE(b, a);
}

TEST(TwoThreads, AFailureOfEitherIsRethrownAfterBothFinished) {
  std::atomic<bool> second_done{false};
  EXPECT_THROW(on_two_threads([] { throw std::runtime_error("first"); },
                              [&] {
                                std::this_thread::sleep_for(std::chrono::milliseconds(20));
                                second_done = true;
                              }),
               std::runtime_error);
  EXPECT_TRUE(second_done);
  bool first_done = false;
  try {
    on_two_threads([&] { first_done = true; }, [] { throw std::runtime_error("second"); });
    FAIL() << "the second's exception was lost";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "second");
  }
  EXPECT_TRUE(first_done);
  // Both fail: the first's.
  try {
    on_two_threads([] { throw std::runtime_error("first"); }, [] { throw std::runtime_error("second"); });
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "first");
  }
}
