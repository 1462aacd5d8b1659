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
/// pma/worker_status (latest; a heartbeat every 0.2 s) and pma/evaluation_result (queue). Before it publishes
/// anything it listens to pma/worker_status for `name_check_s`: a ready worker of its name on another participant
/// makes it refuse to serve (WorkerNameTaken; `pma worker` exits 2). On SIGTERM/SIGINT it leaves within 2 s: it
/// abandons what it holds (queued and running; its log lists them), stops its dds backend's plant and controller at
/// once, and says goodbye with a last status `leaving` with `queued` 0, on which the optimizer re-sends those
/// requests at once (worker_pool.hpp). An in-process episode cannot be interrupted: it is left to end unseen.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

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
  /// How long the worker listens for a live worker of the same name before it serves (0: it does not check).
  double name_check_s = 2.0;
};

/// A worker of the same name is live on the domain: this one does not serve.
class WorkerNameTaken : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "<host>-<16 hexadecimal digits of a random 64-bit id>", the host cut to 23 characters of the name rules ("worker"
/// when it has none): unique across hosts and containers, where host names and pids repeat.
std::string default_worker_name();
/// The same from a given host and id (what the one above draws).
std::string default_worker_name(std::string_view host, std::uint64_t id);
/// Throws std::invalid_argument naming the option.
void validate(const WorkerOptions& options);

class WorkerNode {
 public:
  /// Joins the domain (throws net::DdsError), checks its name (throws WorkerNameTaken) and starts the heartbeat and
  /// the evaluation thread. SIGTERM/SIGINT are watched from here on (net::watch_for_shutdown).
  explicit WorkerNode(WorkerOptions options);
  ~WorkerNode();
  WorkerNode(const WorkerNode&) = delete;
  WorkerNode& operator=(const WorkerNode&) = delete;

  /// Serves until SIGTERM/SIGINT, then leaves as described above.
  void serve();

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;  // shared with the evaluation thread (see worker_node.cpp)
};

}  // namespace pma::optimizer
