#pragma once
/// @file
/// `pma worker`: a participant that evaluates tuning episodes on request (the protocol is documented in
/// worker_pool.hpp). Any number of workers, on any machine of the domain, may join or leave at any time.
///
/// Backends, per study:
///   inproc  the episode is simulated in the worker with the cores (PmaTuningObjective::ise), one at a time;
///   dds     the episode is a real lockstep run through a plant and a controller participant: the worker starts its
///           own `pma plant` and `pma controller` (child processes, `--run-prefix <worker>-`, in the DDS partition
///           `pma-worker-<worker>` so that W workers make W separate loops, not W^2 cross traffic; logs in its log
///           folder) on first use, publishes START for run `<worker>-<n>` and takes the ISE from the plant's
///           summary (the run protocol of runtime/orchestrator.hpp, over DDS by transport/run_session.hpp). The
///           same gains give the same ISE to the last bit as inproc (lockstep is bit-identical to the in-process
///           episode; the scenario travels as JSON with round-trip doubles).
///
/// Topics: reads pma/study (latest) and its own instance of pma/evaluation_request (queue); writes
/// pma/worker_status (latest; a heartbeat every 0.2 s) and pma/evaluation_result (queue). On SIGTERM/SIGINT it
/// says `leaving`, finishes the requests it holds (for up to 8 s), answers them, and exits; what it could not finish
/// the optimizer re-sends to other workers.

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>

#include "transport/transport_options.hpp"

namespace pma::optimizer {

struct WorkerOptions {
  int domain = 0;
  net::Transport transport = net::Transport::shm;
  std::string name;    ///< unique on the domain, 1..40 of [A-Za-z0-9_.-] (run ids are <name>-<n>)
  int capacity = 2;    ///< requests held at once (one running, the rest queued), 1..16
  bool inproc = true;  ///< backends offered
  bool dds = true;
  std::filesystem::path log_dir = "out/workers";  ///< the dds backend's plant and controller logs: <log_dir>/<name>/
  double episode_timeout_s = 120.0;               ///< dds: longest wait for one episode's summary
  std::chrono::milliseconds heartbeat{200};
};

/// "<host>-<pid>", cut to the name rules.
std::string default_worker_name();
/// Throws std::invalid_argument naming the option.
void validate(const WorkerOptions& options);

class WorkerNode {
 public:
  /// Joins the domain (throws net::DdsError) and starts the heartbeat and the evaluation thread.
  explicit WorkerNode(WorkerOptions options);
  ~WorkerNode();
  WorkerNode(const WorkerNode&) = delete;
  WorkerNode& operator=(const WorkerNode&) = delete;

  /// Serves until SIGTERM/SIGINT, then leaves as described above.
  void serve();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pma::optimizer
