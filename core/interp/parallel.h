// A fixed set of worker threads for per-frame loops (std::thread; the machine has 2 cores). The
// threads start once and wait between frames, so a frame pays a wake-up (microseconds), not a thread
// start.
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace mm {

class WorkerPool {
 public:
  // `threads` >= 1 parts run at once: the calling thread and threads - 1 workers.
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }
  // Calls fn(part) for part = 0 .. size()-1, part 0 on the calling thread, and returns when all have
  // returned. The first exception thrown by a part is rethrown here. Not reentrant.
  void run(const std::function<void(int part)>& fn);

 private:
  void work(int part);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(int)>* job_ = nullptr;
  unsigned long generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace mm
