#include "merger/joint_occupancy_worker.h"

#include <chrono>

namespace fleetmap {

JointOccupancyWorker::JointOccupancyWorker(std::string merger_id,
                                           occupancy::JointOccupancyOptions options,
                                           std::function<void()> on_outcome)
    : mapper_(std::move(merger_id), std::move(options)),
      on_outcome_(std::move(on_outcome)),
      thread_([this] { Loop(); }) {}

JointOccupancyWorker::~JointOccupancyWorker() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void JointOccupancyWorker::Submit(occupancy::GnssReadingsBatch batch) {
  {
    const std::lock_guard lock(mutex_);
    inbox_.push_back(std::move(batch));
  }
  changed_.notify_all();
}

std::optional<JointOccupancyWorker::Outcome> JointOccupancyWorker::TakeOutcome(
    std::chrono::nanoseconds wait) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, wait, [this] { return outcome_.has_value(); });
  return std::exchange(outcome_, std::nullopt);
}

void JointOccupancyWorker::WaitIdle() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [this] { return inbox_.empty() && !busy_; });
}

void JointOccupancyWorker::Loop() {
  for (;;) {
    std::vector<occupancy::GnssReadingsBatch> taken;
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [this] { return stop_ || !inbox_.empty(); });
      if (stop_) return;
      taken.swap(inbox_);
      busy_ = true;
    }
    Outcome outcome;
    bool changed = false;
    for (occupancy::GnssReadingsBatch& batch : taken) {
      Result<bool> submitted = mapper_.Submit(std::move(batch));
      if (!submitted) {
        outcome.rejected.push_back(submitted.error());
      } else {
        changed = changed || *submitted;
      }
    }
    if (changed) {
      const auto start = std::chrono::steady_clock::now();
      outcome.run = mapper_.Run();
      outcome.seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      outcome.agents = mapper_.agents();
    }
    const bool news = outcome.run.has_value() || !outcome.rejected.empty();
    {
      const std::lock_guard lock(mutex_);
      if (news) {
        if (outcome_) {  // not taken yet: keep its rejections, the newer run
          outcome.rejected.insert(outcome.rejected.begin(), outcome_->rejected.begin(),
                                  outcome_->rejected.end());
          if (!outcome.run) {
            outcome.run = std::move(outcome_->run);
            outcome.agents = std::move(outcome_->agents);
            outcome.seconds = outcome_->seconds;
          }
        }
        outcome_ = std::move(outcome);
      }
    }
    if (news) {
      changed_.notify_all();
      if (on_outcome_) on_outcome_();
    }
    {
      // Idle only now, so that WaitIdle() returns after the callback.
      const std::lock_guard lock(mutex_);
      busy_ = false;
    }
    changed_.notify_all();
  }
}

}  // namespace fleetmap
