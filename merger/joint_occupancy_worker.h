#ifndef FLEETMAP_MERGER_JOINT_OCCUPANCY_WORKER_H_
#define FLEETMAP_MERGER_JOINT_OCCUPANCY_WORKER_H_

// The merger's joint loopy BP mode (issue 5, docs/gnss.md) on a thread of
// its own. One run over every agent's readings takes from a tenth of a
// second (two walkers of the city block) to seconds (the paper's size); run
// in the merger's loop it held back the hybrid maps, the occupancy maps and
// the alignment reports meanwhile.
//
// The worker owns the occupancy::JointOccupancyMapper; nothing else touches
// it. Submit() only queues a batch and returns at once. The thread takes
// every queued batch, submits each to the mapper (validation, the frame and
// revision rules are the mapper's), and when one of them changed something
// runs loopy BP over all batches held. Batches that arrive during a run are
// taken together after it: the runs follow the data without queueing up
// behind it, and each run's result is a pure function of the batches held
// at its start (with warm_start off; with it on, of those and the last
// result), as it was in the loop.
//
// Decision: the stop (destructor) lets the run in progress finish, so a
// merger stopped during a run at the paper's size takes up to ~5 s to exit;
// queued batches are dropped (the joint mode keeps no state file: a
// restarted merger rebuilds from the agents' transient-local readings).

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/common/result.h"
#include "core/occupancy/joint_occupancy.h"

namespace fleetmap {

class JointOccupancyWorker {
 public:
  struct Outcome {
    // Batches refused since the last outcome, each with the mapper's error
    // (it names the agent, the field and the value).
    std::vector<std::string> rejected;
    // The newest run finished since the last outcome, if any ran.
    std::optional<Result<occupancy::JointOccupancyRun>> run;
    // The agents' batches the run was made of (agent id, revision).
    std::vector<std::pair<std::string, std::uint64_t>> agents;
    double seconds = 0.0;  // the run's wall time
  };

  // on_outcome is called on the worker's thread whenever an outcome is
  // ready (the merger wakes its waitset with it); it must not block.
  JointOccupancyWorker(std::string merger_id, occupancy::JointOccupancyOptions options,
                       std::function<void()> on_outcome = {});
  ~JointOccupancyWorker();
  JointOccupancyWorker(const JointOccupancyWorker&) = delete;
  JointOccupancyWorker& operator=(const JointOccupancyWorker&) = delete;

  // Queues the batch; returns at once.
  void Submit(occupancy::GnssReadingsBatch batch);

  // What happened since the last call: rejections and the newest finished
  // run merged into one outcome; none when nothing happened. Waits up to
  // `wait` for one.
  std::optional<Outcome> TakeOutcome(std::chrono::nanoseconds wait = {});

  // Waits until every batch queued so far has been taken and the run it
  // caused, if any, has finished (tests; the merger never waits).
  void WaitIdle();

 private:
  void Loop();

  occupancy::JointOccupancyMapper mapper_;  // the worker thread's alone
  std::function<void()> on_outcome_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<occupancy::GnssReadingsBatch> inbox_;
  std::optional<Outcome> outcome_;
  bool busy_ = false;  // batches taken and not yet done with
  bool stop_ = false;
  std::thread thread_;  // last: started once everything above exists
};

}  // namespace fleetmap

#endif  // FLEETMAP_MERGER_JOINT_OCCUPANCY_WORKER_H_
