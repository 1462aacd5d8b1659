#include "optimizer/node/worker_node.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "idl/pmaPubSubTypes.h"
#include "optimizer/node/tuning_messages.hpp"
#include "optimizer/tuning/pma_objective.hpp"
#include "process/child_process.hpp"
#include "process/unique_id.hpp"
#include "runtime/orchestrator.hpp"
#include "scenario/scenario.hpp"
#include "transport/health.hpp"
#include "transport/messages.hpp"
#include "transport/run_session.hpp"

namespace pma::optimizer {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

/// What a study evaluates, as received; the objective is built on first use (by the evaluation thread).
struct Spec {
  std::optional<Backend> backend;  // none: one this version does not know
  std::vector<std::string> parameters;
  std::string scenario_json;
  std::shared_ptr<const PmaTuningObjective> objective;
  std::string error;  // building the objective failed
};

/// The dds backend: a private plant and controller (child processes) and lockstep runs through them, each one the
/// run protocol of runtime/orchestrator.hpp (its DDS side: transport/run_session.hpp).
class DdsEpisodes {
 public:
  /// The worker's own participant for its episodes, in the partition of its private plant and controller: their
  /// traffic never reaches the other workers' participants (nor theirs this one).
  explicit DdsEpisodes(const WorkerOptions& o) : options_(o), session_(session_options(o), participants()) {}

  ~DdsEpisodes() { stop_now(); }

  /// Stops the plant and controller now (SIGTERM, SIGKILL after 0.5 s) and starts none again: an episode in
  /// progress then ends at once. Thread-safe, for the leaving worker while its evaluation thread runs an episode.
  void stop_now() {
    std::lock_guard lock(children_mutex_);
    closed_ = true;
    stop_children_locked(500ms);
  }

  /// The plant's summary of one lockstep episode of `scenario`. Throws std::runtime_error when the episode could
  /// not be run (a participant died or did not answer in time).
  runtime::Orchestrator::Summary run(const Scenario& scenario) {
    using Outcome = runtime::Orchestrator::Outcome;
    const std::string run_id = options_.name + "-" + std::to_string(++runs_);
    const msg::EpisodeControl start = net::episode_start(run_id, start_scenario_text(scenario));
    const runtime::Orchestrator::Result r = session_.run(start, seconds(options_.episode_timeout_s));
    if (r.outcome == Outcome::completed) return *r.summary;
    if (!r.started) {  // the plant and controller did not come up
      if (r.outcome == Outcome::exited) {
        // The one that is not running, the plant first, as participants().exited reports it.
        std::lock_guard lock(children_mutex_);
        if (!plant_ || !controller_) throw std::runtime_error("the dds backend's " + r.participant + " was stopped");
        const ChildProcess& child = !plant_->running() ? *plant_ : *controller_;
        throw std::runtime_error("the dds backend's " + r.participant + " exited at start: " + child.log_tail(3));
      }
      throw std::runtime_error("the dds backend: " + r.reason + " (logs in " + logs().string() + ")");
    }
    if (r.outcome == Outcome::start_refused) throw std::runtime_error("cannot publish START of " + run_id);
    throw std::runtime_error("run " + run_id + ": " +
                             (r.outcome == Outcome::interrupted ? std::string("the worker is leaving") : r.reason));
  }

 private:
  static net::RunSessionOptions session_options(const WorkerOptions& o) {
    net::RunSessionOptions s;
    s.domain = o.domain;
    s.transport = o.transport;
    s.name = "pma-worker-episodes-" + o.name;
    s.partition = partition(o);
    // After SIGTERM the episode is abandoned: STOP at once, a short wind-down, so that the worker leaves within 2 s.
    s.protocol.interrupt_grace = 200ms;
    s.protocol.stop_on_interrupt = true;
    s.unregister_finished_runs = true;  // no late joiner replays a run, and the instance is freed
    return s;
  }

  net::RunParticipants participants() {
    net::RunParticipants p;
    p.start = [this] { return start_children(); };
    p.exited = [this]() -> std::optional<std::string> {
      std::lock_guard lock(children_mutex_);
      if (plant_ && !plant_->running()) return "plant";
      if (controller_ && !controller_->running()) return "controller";
      return std::nullopt;
    };
    return p;
  }

  /// Replaces the plant and controller (on first use, and after one of them exited or did not get ready).
  std::vector<runtime::Orchestrator::Participant> start_children() {
    std::lock_guard lock(children_mutex_);
    if (closed_) throw std::runtime_error("the worker is leaving");
    stop_children_locked(3s);
    const std::vector<std::string> common{"--domain",     std::to_string(options_.domain),
                                          "--transport",  std::string(net::transport_name(options_.transport)),
                                          "--run-prefix", options_.name + "-",
                                          "--partition",  partition(options_)};
    auto args = [&](const char* role) {
      std::vector<std::string> a{role};
      a.insert(a.end(), common.begin(), common.end());
      return a;
    };
    plant_ = std::make_unique<ChildProcess>(self_executable(), args("plant"), logs() / "plant.log");
    controller_ = std::make_unique<ChildProcess>(self_executable(), args("controller"), logs() / "controller.log");
    spdlog::info("dds backend: plant pid {}, controller pid {} (logs in {})", plant_->pid(), controller_->pid(),
                 logs().string());
    return {{"plant", plant_->pid()}, {"controller", controller_->pid()}};
  }

  /// Both get SIGTERM first, so that their grace periods run together.
  void stop_children_locked(std::chrono::milliseconds grace) {
    for (auto* child : {plant_.get(), controller_.get()}) {
      if (child != nullptr) child->signal(SIGTERM);
    }
    for (auto* child : {plant_.get(), controller_.get()}) {
      if (child != nullptr) child->stop(grace);
    }
  }

  std::filesystem::path logs() const { return options_.log_dir / options_.name; }
  static std::string partition(const WorkerOptions& o) { return "pma-worker-" + o.name; }

  const WorkerOptions& options_;
  std::mutex children_mutex_;  // plant_, controller_, closed_: the leaving thread stops them during an episode
  bool closed_ = false;
  std::unique_ptr<ChildProcess> plant_;
  std::unique_ptr<ChildProcess> controller_;
  std::uint64_t runs_ = 0;
  net::RunSession session_;  // last: destroyed first, so no callback runs into the members above
};

}  // namespace

std::string default_worker_name(std::string_view host, std::uint64_t id) {
  std::string name;
  for (const char c : host) {
    if (name.size() == 23) break;
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '.' || c == '-';
    name += ok ? c : '_';
  }
  if (name.empty()) name = "worker";
  return name + "-" + id_hex(id);
}

std::string default_worker_name() { return default_worker_name(host_name_prefix(64), random_id64()); }

void validate(const WorkerOptions& o) {
  if (o.name.empty() || o.name.size() > 40 ||
      o.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-") !=
          std::string::npos) {
    throw std::invalid_argument("--name: expected 1 to 40 characters of letters, digits, '_', '.' and '-', got '" +
                                o.name + "'");
  }
  if (o.capacity < 1 || o.capacity > 16) throw std::invalid_argument("--capacity: expected an integer in 1..16");
  if (!o.inproc && !o.dds) throw std::invalid_argument("--backends: expected at least one of inproc, dds");
  if (!(o.episode_timeout_s > 0.0)) throw std::invalid_argument("--episode-timeout: expected seconds > 0");
  if (!(o.name_check_s >= 0.0 && o.name_check_s <= 600.0)) {
    throw std::invalid_argument("--name-check: expected seconds in [0, 600]");
  }
}

namespace {

/// Listens on pma/worker_status for `options.name` written by another participant, for `options.name_check_s` (or
/// until a stop request). Throws WorkerNameTaken naming the live one.
void check_name_is_free(net::DdsNode& node, const WorkerOptions& options) {
  if (options.name_check_s <= 0.0) return;
  // Shared with the reader's callback, which the node keeps calling after this function returned.
  struct Holder {
    std::mutex mutex;
    std::optional<std::string> live;
  };
  const auto found = std::make_shared<Holder>();
  node.make_reader_with_origin(
      net::topics::kWorkerStatus,
      [found, name = options.name, self = node.guid()](const msg::WorkerStatus& s, const net::SampleOrigin& from) {
        if (s.worker().to_string() != name || from.participant_text() == self) return;
        if (s.state() != msg::WORKER_READY) return;  // one leaving frees its name
        std::lock_guard lock(found->mutex);
        if (!found->live) found->live = "host " + s.host().to_string() + ", pid " + std::to_string(s.pid());
      });
  spdlog::info("worker {}: checking that no live worker is named {} ({} s)", options.name, options.name,
               options.name_check_s);
  const auto until = Clock::now() + seconds(options.name_check_s);
  while (Clock::now() < until && !net::shutdown_requested()) {
    {
      std::lock_guard lock(found->mutex);
      if (found->live) break;
    }
    std::this_thread::sleep_for(20ms);
  }
  std::lock_guard lock(found->mutex);
  if (found->live) {
    throw WorkerNameTaken("--name: a worker named '" + options.name + "' is already live on domain " +
                          std::to_string(options.domain) + " (" + *found->live +
                          "): give this one another --name, or leave --name out for a generated one");
  }
}

}  // namespace

/// Shared by the node and its evaluation thread: an in-process episode cannot be interrupted, so a leaving worker
/// does not wait for it; the thread keeps this state alive until the episode ends, and then publishes nothing.
struct WorkerNode::Impl {
  WorkerOptions options;
  std::unique_ptr<net::DdsNode> node;
  net::Writer<msg::WorkerStatus>* status_writer = nullptr;
  net::Writer<msg::EvaluationResult>* result_writer = nullptr;
  std::unique_ptr<DdsEpisodes> dds;

  std::mutex mutex;
  std::condition_variable changed;
  std::map<std::pair<std::string, std::string>, Spec> specs;  // (session, study)
  std::deque<msg::EvaluationRequest> queue;
  bool busy = false;
  std::optional<msg::EvaluationRequest> current;  // the request being evaluated
  bool in_dds = false;                            // current runs on the dds backend
  bool publishing = false;                        // the evaluation thread writes: the node must stay until it is done
  bool leaving = false;
  bool stop = false;
  bool closed = false;
  std::uint64_t evaluated = 0;
  std::uint64_t heartbeat = 0;
  std::thread beat;
  std::thread evaluation;

  explicit Impl(WorkerOptions o)
      : options(std::move(o)),
        node(std::make_unique<net::DdsNode>(options.domain, "pma-worker-" + options.name, options.transport)),
        status_writer(&node->make_writer(net::topics::kWorkerStatus)),
        result_writer(&node->make_writer(net::topics::kEvaluationResult)) {
    check_name_is_free(*node, options);  // before anything is published in this name
    if (options.dds) dds = std::make_unique<DdsEpisodes>(options);
  }

  /// Starts serving; `self` is this Impl, which the evaluation thread keeps alive.
  void start(const std::shared_ptr<Impl>& self) {
    node->make_reader(net::topics::kStudy, [this](const msg::StudySpec& s) { on_spec(s); });
    node->make_reader(net::topics::kEvaluationRequest, [this](const msg::EvaluationRequest& r) { on_request(r); });
    publish_status();
    beat = std::thread([this] {
      std::unique_lock lock(mutex);
      auto next = Clock::now() + options.heartbeat;
      while (!stop) {
        if (!changed.wait_until(lock, next, [this] { return stop; })) {
          lock.unlock();
          publish_status();
          lock.lock();
          next += options.heartbeat;
        }
      }
    });
    evaluation = std::thread([self] { self->evaluate_loop(); });
    spdlog::info("worker {}: domain {}, transport {}, capacity {}, backends {}", options.name, options.domain,
                 net::transport_name(options.transport), options.capacity, backends());
  }

  /// Run by the evaluation thread itself when it held the last reference (the node left during its episode).
  ~Impl() {
    if (evaluation.joinable()) {
      if (evaluation.get_id() == std::this_thread::get_id()) {
        evaluation.detach();
      } else {
        evaluation.join();
      }
    }
    dds.reset();  // before the mutex their callbacks take is gone
    node.reset();
  }

  std::string backends() const {
    std::string b;
    if (options.inproc) b = to_string(Backend::inproc);
    if (options.dds) b += (b.empty() ? "" : ",") + std::string(to_string(Backend::dds));
    return b;
  }

  /// `goodbye`: the last status, `leaving` with nothing queued, which tells the optimizers that what this worker
  /// held is abandoned (worker_pool.hpp).
  void publish_status(bool goodbye = false) {
    msg::WorkerStatus s;
    {
      std::lock_guard lock(mutex);
      s.worker(options.name);
      s.state(leaving || goodbye ? msg::WORKER_LEAVING : msg::WORKER_READY);
      s.queued(goodbye ? 0 : static_cast<std::uint32_t>(queue.size() + (busy ? 1 : 0)));
      s.evaluated(evaluated);
      s.heartbeat(++heartbeat);
    }
    char host[65] = {0};
    if (::gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
    s.host(net::bounded(host, 64));
    s.pid(static_cast<std::int32_t>(::getpid()));
    s.capacity(static_cast<std::uint32_t>(options.capacity));
    s.backends(backends());
    status_writer->write(s);
  }

  void on_spec(const msg::StudySpec& s) {
    Spec spec;
    spec.backend = from_msg(s.backend());
    for (const auto& p : s.parameters()) spec.parameters.push_back(p.to_string());
    spec.scenario_json = s.scenario_json().to_string();
    std::lock_guard lock(mutex);
    auto key = std::make_pair(s.campaign().to_string(), s.study().to_string());
    if (specs.size() >= 256 && specs.count(key) == 0) specs.erase(specs.begin());
    specs[key] = std::move(spec);
    changed.notify_all();
  }

  void on_request(const msg::EvaluationRequest& r) {
    if (r.worker().to_string() != options.name) return;
    {
      std::lock_guard lock(mutex);
      if (leaving) return;  // the optimizer re-sends it when it reads the goodbye
      queue.push_back(r);
    }
    changed.notify_all();
  }

  /// The spec of the request's study, waiting up to 10 s for it to arrive (it is published before the first
  /// request, but on another topic: the two may arrive in either order).
  std::optional<Spec> spec_for(const msg::EvaluationRequest& r) {
    const auto key = std::make_pair(r.campaign().to_string(), r.study().to_string());
    std::unique_lock lock(mutex);
    const auto deadline = Clock::now() + 10s;
    while (specs.count(key) == 0) {
      if (stop || Clock::now() >= deadline) return std::nullopt;
      changed.wait_for(lock, 20ms);
    }
    Spec& spec = specs[key];
    if (!spec.objective && spec.error.empty()) {
      try {
        std::vector<PmaGain> tuned;
        for (const auto& p : spec.parameters) {
          const auto g = parse_pma_gain(p);
          if (!g) throw std::invalid_argument("unknown parameter " + p);
          tuned.push_back(*g);
        }
        spec.objective = std::make_shared<const PmaTuningObjective>(load_scenario_text(spec.scenario_json, key.second),
                                                                    std::move(tuned));
      } catch (const std::exception& e) {
        spec.error = std::string("invalid study: ") + e.what();
      }
    }
    return spec;
  }

  msg::EvaluationResult evaluate(const msg::EvaluationRequest& r) {
    msg::EvaluationResult out;
    out.worker(options.name);
    out.campaign(r.campaign());
    out.study(r.study());
    out.evaluation(r.evaluation());
    out.attempt(r.attempt());
    out.x(r.x());
    const auto started = Clock::now();
    auto fail = [&](const std::string& why) {
      out.status(msg::EVALUATION_ERROR);
      out.message(net::bounded(why, 256));
      return out;
    };
    const auto spec = spec_for(r);
    if (!spec) return fail("unknown study " + r.study().to_string() + " (no spec received within 10 s)");
    if (!spec->error.empty()) return fail(spec->error);
    if (r.x().size() != spec->parameters.size()) {
      return fail("expected " + std::to_string(spec->parameters.size()) + " values, got " +
                  std::to_string(r.x().size()));
    }
    for (const double v : r.x()) {
      if (!std::isfinite(v)) return fail("a non-finite gain was requested");
    }
    try {
      if (spec->backend == Backend::inproc && options.inproc) {
        const double ise = spec->objective->ise(r.x());
        out.status(std::isfinite(ise) ? msg::EVALUATION_OK : msg::EVALUATION_DIVERGED);
        out.ise(ise);
      } else if (spec->backend == Backend::dds && options.dds) {
        {
          std::lock_guard lock(mutex);  // leave() resets dds under it once stop is set
          if (stop || !dds) return fail("the worker is leaving");
          in_dds = true;
        }
        const runtime::Orchestrator::Summary s = run_dds(spec->objective->with_gains(r.x()));
        if (s.status == runtime::RunStatus::ok) {
          out.status(msg::EVALUATION_OK);
          out.ise(s.metrics.ise);
        } else if (s.status == runtime::RunStatus::diverged) {
          out.status(msg::EVALUATION_DIVERGED);
          out.ise(std::numeric_limits<double>::infinity());
        } else {
          return fail("episode " + std::string(runtime::to_string(s.status)) + ": " + s.message);
        }
      } else {
        return fail("this worker does not offer the " +
                    (spec->backend ? std::string(to_string(*spec->backend)) : std::string("requested")) + " backend");
      }
    } catch (const std::exception& e) {
      return fail(e.what());
    }
    out.seconds(std::chrono::duration<double>(Clock::now() - started).count());
    return out;
  }

  /// The dds episode; in_dds is cleared however it ends.
  runtime::Orchestrator::Summary run_dds(const Scenario& scenario) {
    struct Clear {
      Impl& impl;
      ~Clear() {
        {
          std::lock_guard lock(impl.mutex);
          impl.in_dds = false;
        }
        impl.changed.notify_all();
      }
    } clear{*this};
    return dds->run(scenario);
  }

  void evaluate_loop() {
    while (true) {
      msg::EvaluationRequest r;
      {
        std::unique_lock lock(mutex);
        changed.wait(lock, [&] { return stop || !queue.empty(); });
        if (stop) return;
        r = queue.front();
        queue.pop_front();
        busy = true;
        current = r;
      }
      const msg::EvaluationResult result = evaluate(r);
      {
        std::lock_guard lock(mutex);
        busy = false;
        current.reset();
        if (stop) {  // abandoned: the optimizer has it re-sent
          changed.notify_all();
          return;
        }
        publishing = true;
      }
      if (!result_writer->write(result)) {
        spdlog::error("cannot publish the result of {} #{}", r.study().to_string(), r.evaluation());
      }
      {
        std::lock_guard lock(mutex);
        ++evaluated;
      }
      publish_status();
      {
        std::lock_guard lock(mutex);
        publishing = false;
      }
      changed.notify_all();
    }
  }

  static std::string describe(const msg::EvaluationRequest& r) {
    return r.study().to_string() + " #" + std::to_string(r.evaluation()) + " (attempt " + std::to_string(r.attempt()) +
           ")";
  }

  /// Leaves within 2 s of SIGTERM whatever it holds: what is queued or running is abandoned (the optimizer re-sends
  /// it when it reads the goodbye), the dds backend's plant and controller are stopped at once, and an in-process
  /// episode is left to end unseen. Idempotent.
  void leave() {
    std::vector<std::string> abandoned;
    {
      std::lock_guard lock(mutex);
      if (closed) return;
      leaving = true;
      stop = true;
      if (current) abandoned.push_back(describe(*current) + ", running");
      for (const auto& r : queue) abandoned.push_back(describe(r));
      queue.clear();
    }
    changed.notify_all();
    if (beat.joinable()) beat.join();
    if (dds) dds->stop_now();
    {
      // Bounded: a result being written, or a dds episode winding down after its children were stopped.
      std::unique_lock lock(mutex);
      changed.wait_for(lock, 1s, [this] { return !publishing && !in_dds; });
    }
    publish_status(true);
    std::unique_ptr<DdsEpisodes> episodes;
    std::unique_ptr<net::DdsNode> participant;
    std::uint64_t done = 0;
    {
      std::lock_guard lock(mutex);
      closed = true;
      done = evaluated;
      // The evaluation thread touches neither from here on (it publishes nothing once stop is set), unless it is
      // still in a dds episode or a write: then both stay with this state until it is done.
      if (!publishing && !in_dds) {
        episodes = std::move(dds);
        participant = std::move(node);
      }
    }
    std::string list;
    for (const auto& a : abandoned) list += (list.empty() ? "" : ", ") + a;
    spdlog::info("worker {}: leaving after {} evaluations; abandoned {} request(s){}{} (peak RSS {:.1f} MiB)",
                 options.name, done, abandoned.size(), abandoned.empty() ? "" : ": ", list, net::peak_rss_mib());
    // Outside the lock: the node's callbacks take it, and its destructor waits for them.
    episodes.reset();
    participant.reset();
  }
};

WorkerNode::WorkerNode(WorkerOptions options) {
  validate(options);
  net::watch_for_shutdown();
  impl_ = std::make_shared<Impl>(std::move(options));
  impl_->start(impl_);
}

WorkerNode::~WorkerNode() {
  if (impl_) impl_->leave();
}

void WorkerNode::serve() {
  const std::atomic<bool> never{false};
  net::wait_for_shutdown(never);
  impl_->leave();
}

}  // namespace pma::optimizer
