#include "gui/worker.h"

#include <exception>

namespace mm::gui {

Worker::Worker(std::function<void()> wake) : wake_(std::move(wake)) {
  thread_ = std::thread([this] { run(); });
}

Worker::~Worker() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    queue_.clear();
    if (running_) running_->progress->superseded = true;
  }
  wakeup_.notify_all();
  thread_.join();
}

void Worker::submit(const std::string& channel, std::string label, Job job, OnError on_error) {
  {
    std::lock_guard lock(mutex_);
    const std::uint64_t generation = ++generation_[channel];
    std::erase_if(queue_, [&](const Task& t) { return t.channel == channel; });
    if (running_ && running_->channel == channel) running_->progress->superseded = true;
    queue_.push_back(
        {channel, std::move(label), std::move(job), std::move(on_error), generation, std::make_shared<Progress>()});
  }
  wakeup_.notify_all();
}

void Worker::cancel(const std::string& channel, std::string label, Finish then) {
  // A job of the channel that does nothing: it supersedes the others, and runs after the one that
  // is running has stopped (jobs run one at a time).
  submit(channel, std::move(label), [then = std::move(then)](Progress&) -> Finish { return then; }, {});
}

void Worker::run() {
  for (;;) {
    Task task;
    {
      std::unique_lock lock(mutex_);
      wakeup_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      task = std::move(queue_.front());
      queue_.pop_front();
      running_ = task;
    }
    Done done{task.channel, task.generation, {}, task.on_error, {}};
    try {
      done.finish = task.job(*task.progress);
    } catch (const std::exception& e) {
      done.error = e.what();
      if (done.error.empty()) done.error = "the operation failed";
    } catch (...) {
      done.error = "the operation failed with an unknown error";
    }
    {
      std::lock_guard lock(mutex_);
      running_.reset();
      done_.push_back(std::move(done));
    }
    if (wake_) wake_();
  }
}

int Worker::deliver() {
  std::vector<Done> done;
  {
    std::lock_guard lock(mutex_);
    done.swap(done_);
    // Superseded results are dropped.
    std::erase_if(done, [&](const Done& d) { return d.generation != generation_[d.channel]; });
  }
  for (auto& d : done) {
    if (!d.error.empty()) {
      if (d.on_error) d.on_error(d.error);
    } else if (d.finish) {
      d.finish();
    }
  }
  return static_cast<int>(done.size());
}

bool Worker::busy() const {
  std::lock_guard lock(mutex_);
  return !queue_.empty() || running_.has_value() || !done_.empty();
}

bool Worker::busy(const std::string& channel) const {
  std::lock_guard lock(mutex_);
  if (running_ && running_->channel == channel) return true;
  for (const auto& t : queue_)
    if (t.channel == channel) return true;
  for (const auto& d : done_)
    if (d.channel == channel) return true;
  return false;
}

std::vector<Worker::Activity> Worker::activities() const {
  std::lock_guard lock(mutex_);
  std::vector<Activity> out;
  if (running_) out.push_back({running_->channel, running_->label, running_->progress->fraction.load()});
  for (const auto& t : queue_) out.push_back({t.channel, t.label, -1});
  return out;
}

}  // namespace mm::gui
