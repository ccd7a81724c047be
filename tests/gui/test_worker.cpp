// The worker thread: results arrive on the UI thread at deliver(), newer jobs supersede older ones,
// errors are reported.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "core/base/error.h"
#include "gui/worker.h"

namespace mm::gui {
namespace {

void wait_until_delivered(Worker& w, int& delivered, int expected) {
  for (int i = 0; i < 2000 && delivered < expected; ++i) {
    w.deliver();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

TEST(Worker, ResultsArriveOnlyAtDeliver) {
  Worker w;
  int value = 0;
  const auto ui_thread = std::this_thread::get_id();
  std::thread::id finished_on;
  w.submit("a", "job", [](Worker::Progress&) -> Worker::Finish { return {}; }, {});
  w.submit("b", "job",
           [&](Worker::Progress&) -> Worker::Finish {
             return [&] {
               value = 42;
               finished_on = std::this_thread::get_id();
             };
           },
           {});
  // Wait until both jobs have run (nothing queued or running) without delivering: the result has
  // not reached the UI yet.
  while (!w.activities().empty()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_TRUE(w.busy("b"));  // finished, not delivered
  EXPECT_EQ(value, 0);
  EXPECT_EQ(w.deliver(), 2);
  EXPECT_FALSE(w.busy());
  EXPECT_EQ(value, 42);
  EXPECT_EQ(finished_on, ui_thread);
}

TEST(Worker, ANewerJobOfAChannelSupersedesTheOlder) {
  Worker w;
  std::atomic<bool> release{false};
  std::vector<int> results;
  // The first job blocks until released, so the next two queue behind it.
  w.submit("c", "slow",
           [&](Worker::Progress& p) -> Worker::Finish {
             while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
             return [&] { results.push_back(1); };
           },
           {});
  while (w.activities().empty()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  w.submit("c", "second", [&](Worker::Progress&) -> Worker::Finish { return [&] { results.push_back(2); }; }, {});
  w.submit("c", "third", [&](Worker::Progress&) -> Worker::Finish { return [&] { results.push_back(3); }; }, {});
  release = true;
  for (int i = 0; i < 2000 && w.busy(); ++i) {
    w.deliver();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(results, std::vector<int>{3});  // the first was running (result discarded), the second dropped
}

TEST(Worker, ErrorsReachTheUiThread) {
  Worker w;
  std::string error;
  int delivered = 0;
  w.submit(
      "e", "failing", [](Worker::Progress&) -> Worker::Finish { throw Error("the mesh has no faces"); },
      [&](const std::string& m) {
        error = m;
        ++delivered;
      });
  wait_until_delivered(w, delivered, 1);
  EXPECT_EQ(error, "the mesh has no faces");
  EXPECT_FALSE(w.busy());
}

}  // namespace
}  // namespace mm::gui
