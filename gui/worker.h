// The editor's worker thread (DESIGN.md: heavy stages never block the UI). Jobs run one at a time
// in submission order; each returns a function that the UI thread runs at the frame's apply point
// (deliver), so results reach the document and the views only there.
//
// Jobs are grouped by channel: a newer job of a channel supersedes the older ones, which are
// dropped if they have not started, and whose results are discarded if they have (the UI shows the
// last finished result meanwhile).
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace mm::gui {

class Worker {
 public:
  struct Progress {
    std::atomic<float> fraction{-1};      // in [0, 1], or negative when unknown
    std::atomic<bool> superseded{false};  // a newer job of the channel was submitted: stop early
  };
  using Finish = std::function<void()>;
  using Job = std::function<Finish(Progress&)>;
  using OnError = std::function<void(const std::string&)>;

  // `wake` is called (from the worker thread) when a result is ready, e.g. to wake the event loop.
  explicit Worker(std::function<void()> wake = {});
  ~Worker();
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;

  // Queues a job. `on_error` runs on the UI thread with the message of an exception the job threw.
  void submit(const std::string& channel, std::string label, Job job, OnError on_error);
  // Cancels the channel's jobs: the queued ones are dropped, a running one is told it is superseded
  // (and its result discarded), and `then` runs on the UI thread once that job has ended, at the
  // apply point (the view drops its pending state there).
  void cancel(const std::string& channel, std::string label, Finish then);
  // UI thread: runs the finish (or error) functions of the jobs that completed and were not
  // superseded. Returns how many ran.
  int deliver();
  // Something is queued, running, or waiting to be delivered.
  bool busy() const;
  bool busy(const std::string& channel) const;

  struct Activity {
    std::string channel, label;
    float fraction = -1;
  };
  // What is queued or running, for the progress indicator.
  std::vector<Activity> activities() const;

 private:
  struct Task {
    std::string channel, label;
    Job job;
    OnError on_error;
    std::uint64_t generation = 0;
    std::shared_ptr<Progress> progress;
  };
  struct Done {
    std::string channel;
    std::uint64_t generation = 0;
    Finish finish;
    OnError on_error;
    std::string error;
  };
  void run();

  std::function<void()> wake_;
  mutable std::mutex mutex_;
  std::condition_variable wakeup_;
  std::deque<Task> queue_;
  std::vector<Done> done_;
  std::map<std::string, std::uint64_t> generation_;
  std::optional<Task> running_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace mm::gui
