#include "monitor/node/monitor_node.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "transport/health.hpp"
#include "transport/messages.hpp"
#include "scenario/scenario.hpp"
#include "idl/pmaPubSubTypes.h"
#include "metrics/metrics.hpp"
#include "output/report.hpp"

namespace pma {
namespace {

using Clock = std::chrono::steady_clock;

/// The CSV is flushed (and the status line refreshed) this often: a killed monitor loses at most one period.
constexpr auto kFlushPeriod = std::chrono::milliseconds(500);
/// Samples of a run whose START never arrives (e.g. a START that a STOP replaced) are dropped after this.
constexpr auto kPendingLifetime = std::chrono::seconds(30);
constexpr auto kPlantMatchWait = std::chrono::milliseconds(30000);  // MonitorNodeOptions::ready_after_plant
/// A run without START keeps at most this many samples per topic (a stream's history depth is 4096).
constexpr std::size_t kMaxPendingSamples = 16384;
/// Rejected samples of one run logged individually; later ones are only counted.
constexpr std::uint64_t kLoggedRejections = 10;

struct ObservedState {
  std::vector<double> xi, u, d;  // u, d: applied over [t_{k-1}, t_k); empty at k = 0
};

enum class Phase {
  pending,    // samples seen, no START yet
  starting,   // START being parsed (outside the lock)
  recording,  // CSV open, rows being written
  closed,     // finished, or skipped: every further sample is ignored
};

struct MonitorRun {
  /// Lockstep: xi*_k is not published per step; it is the resolved scenario's, like the plant's and controller's.
  bool local_reference = false;
  std::string id;
  Phase phase = Phase::pending;
  Clock::time_point first_seen;
  // Samples by step until their row is written; for a pending run unvalidated until START gives the dimension.
  std::map<std::int64_t, ObservedState> states;
  std::map<std::int64_t, std::vector<double>> references;
  std::optional<msg::EpisodeSummary> summary;
  Clock::time_point summary_arrival;
  std::uint64_t gains_acks = 0;
  std::uint64_t disturbance_acks = 0;
  std::uint64_t rejected_samples = 0;
  bool overflow_logged = false;
  // Recording.
  std::shared_ptr<const Scenario> scenario;
  std::filesystem::path dir;
  std::ofstream csv;
  std::optional<MetricsAccumulator> metrics;
  std::int64_t next_row = 0;  // rows 0..next_row-1 are written
  bool csv_failed = false;
};

/// Everything the output writer needs once a run's CSV is closed.
struct FinishedRun {
  std::string id;
  std::shared_ptr<const Scenario> scenario;
  std::filesystem::path dir;
  msg::EpisodeSummary plant;
  Metrics metrics;
  std::int64_t rows = 0;
  std::uint64_t gains_acks = 0;
  std::uint64_t disturbance_acks = 0;
  std::uint64_t rejected_samples = 0;
};

/// The run id names the run's output folder: net::validate_run_id, and no leading '.' (".." would leave OUT, and
/// StagedOutput's hidden staging folders start with one). Throws std::invalid_argument.
void validate_run_folder(const std::string& id) {
  net::validate_run_id(id);
  if (id.front() == '.') {
    throw std::invalid_argument("run id: it names the output folder, so it must not start with '.', got '" + id + "'");
  }
}

std::int64_t as_step(std::uint64_t step) {
  return step > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())
             ? std::numeric_limits<std::int64_t>::max()
             : static_cast<std::int64_t>(step);
}

/// Why an observed state must be rejected ("" when it is fine).
std::string check_state(std::int64_t k, const ObservedState& s, const Scenario& scenario) {
  if (k > scenario.steps) return "step " + std::to_string(k) + " is past the run's last step " + std::to_string(scenario.steps);
  const std::size_t dim = scenario.dim();
  std::string bad = net::check_sample(s.xi, dim, "state xi");
  if (bad.empty() && k > 0) bad = net::check_sample(s.u, dim, "u_applied");
  if (bad.empty() && k > 0) bad = net::check_sample(s.d, dim, "d_applied");
  return bad;
}

std::string check_reference(std::int64_t k, const std::vector<double>& ref, const Scenario& scenario) {
  if (k > scenario.steps) return "step " + std::to_string(k) + " is past the run's last step " + std::to_string(scenario.steps);
  return net::check_sample(ref, scenario.dim(), "reference");
}

/// A CSV field, quoted when it holds a separator, a quote or a line break (RFC 4180).
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + '"';
}

nlohmann::json plant_summary_to_json(const msg::EpisodeSummary& p) {
  const msg::LoopStatistics& l = p.loop();
  return {{"status", p.status().to_string()},
          {"message", p.message().to_string()},
          {"steps", p.steps()},
          {"ise", p.ise()},
          {"ise_axis", p.ise_axis()},
          {"iae", p.iae()},
          {"itae", p.itae()},
          {"final_error", p.final_error()},
          {"max_error", p.max_error()},
          {"loop",
           {{"period_mean_us", l.period_mean_us()},
            {"period_p50_us", l.period_p50_us()},
            {"period_p99_us", l.period_p99_us()},
            {"period_max_us", l.period_max_us()},
            {"jitter_mean_us", l.jitter_mean_us()},
            {"jitter_p99_us", l.jitter_p99_us()},
            {"jitter_max_us", l.jitter_max_us()},
            {"exec_mean_us", l.exec_mean_us()},
            {"exec_p99_us", l.exec_p99_us()},
            {"exec_max_us", l.exec_max_us()},
            {"late_commands", l.late_commands()},
            {"missing_commands", l.missing_commands()}}},
          {"rejected_samples", p.rejected_samples()},
          {"rejected_injections", p.rejected_injections()},
          {"controller_faults", p.controller_faults()},
          {"wall_time_s", p.wall_time_s()}};
}

}  // namespace

struct MonitorNode::Impl {
  MonitorNodeOptions options;
  const bool live_status;

  std::mutex mutex;  // every run, the stop flag and the finish queue: callbacks of different readers may overlap
  std::map<std::string, std::unique_ptr<MonitorRun>> runs;
  bool stopping = false;
  std::condition_variable housekeeper_wake;
  std::deque<FinishedRun> finish_queue;
  std::condition_variable finish_ready;

  std::mutex output_mutex;  // stderr status line and stdout table; never taken before `mutex`
  bool status_shown = false;
  bool table_header_printed = false;

  std::thread housekeeper;  // flushes CSVs, refreshes the status line, closes runs whose grace expired
  std::thread finisher;     // writes summary.json, plots, runs.csv (slow: gnuplot), outside the lock

  // Declared last so they are destroyed first: no callback runs once the node is gone.
  std::unique_ptr<net::DdsNode> node;
  std::unique_ptr<net::HealthReporter> health;

  explicit Impl(MonitorNodeOptions o)
      : options(std::move(o)), live_status(options.status_line && ::isatty(STDERR_FILENO) == 1) {
    for (const std::string& id : options.runs) validate_run_folder(id);
    node = std::make_unique<net::DdsNode>(options.domain, "pma-monitor", options.transport);
    health = std::make_unique<net::HealthReporter>(*node, "monitor");
    node->make_reader(net::topics::kEpisode, [this](const msg::EpisodeControl& e) { on_episode(e); });
    auto& state_reader = node->make_reader(net::topics::kState, [this](const msg::PlantState& s) { on_state(s); });
    node->make_reader(net::topics::kReference, [this](const msg::ReferenceSample& r) { on_reference(r); });
    auto& summary_reader = node->make_reader(net::topics::kSummary, [this](const msg::EpisodeSummary& s) { on_summary(s); });
    node->make_reader(net::topics::kGainsAck, [this](const msg::GainsAck& a) { on_gains_ack(a); });
    node->make_reader(net::topics::kDisturbanceAck, [this](const msg::DisturbanceAck& a) { on_disturbance_ack(a); });
    // Threads last: nothing below can throw, so a failed construction never leaves a joinable thread behind.
    housekeeper = std::thread([this] { housekeep(); });
    finisher = std::thread([this] { finish_loop(); });
    if (options.ready_after_plant && !(state_reader.matches().wait_for(1, kPlantMatchWait) &&
                                       summary_reader.matches().wait_for(1, kPlantMatchWait))) {
      spdlog::warn("monitor: no plant matched within {} s; ready anyway (a run that ends before one matches is not "
                   "recorded)",
                   kPlantMatchWait.count() / 1000);
    }
    health->report("ready", options.runs.size() == 1 ? *options.runs.begin() : "");
  }

  ~Impl() {
    {
      std::lock_guard lock(mutex);
      stopping = true;  // callbacks return at once from here on, so no run is queued after the finisher drains
    }
    housekeeper_wake.notify_all();
    housekeeper.join();
    {
      // A run whose summary arrived but whose last samples are still missing is written with what arrived.
      std::lock_guard lock(mutex);
      for (auto& [id, run] : runs) {
        if (run->phase == Phase::recording && run->summary) finish_locked(*run);
      }
    }
    finish_ready.notify_all();
    finisher.join();
    // The finisher may have left before the runs just closed were queued: every run whose summary arrived gets
    // all its files.
    for (; !finish_queue.empty(); finish_queue.pop_front()) write_outputs_or_log(finish_queue.front());
    health->report("stopping");
    health.reset();
    node.reset();
    for (auto& [id, run] : runs) {
      if (run->phase != Phase::recording) continue;
      run->csv.close();
      say(spdlog::level::warn,
          fmt::format("run {}: no summary arrived before shutdown: {} keeps rows 0..{}, no summary.json", id,
                      (run->dir / "trajectory.csv").string(), run->next_row - 1));
    }
    clear_status();
  }

  bool serves(const std::string& id) const { return options.runs.empty() || options.runs.count(id) != 0; }

  // ---- output (stderr status line, logs, stdout table) ----

  void clear_status_locked() {
    if (!status_shown) return;
    std::fputs("\r\033[K", stderr);
    status_shown = false;
  }
  void clear_status() {
    std::lock_guard lock(output_mutex);
    clear_status_locked();
  }
  /// A log line that does not land in the middle of the status line.
  void say(spdlog::level::level_enum level, const std::string& text) {
    std::lock_guard lock(output_mutex);
    clear_status_locked();
    spdlog::log(level, "{}", text);
  }
  void show_status(const std::string& text) {
    if (!live_status) return;
    std::lock_guard lock(output_mutex);
    if (text.empty()) {
      clear_status_locked();
    } else {
      std::fprintf(stderr, "\r\033[K%s", text.c_str());
      status_shown = true;
    }
    std::fflush(stderr);
  }

  void reject(MonitorRun& run, const std::string& what, std::int64_t k, const std::string& why) {
    ++run.rejected_samples;
    if (run.rejected_samples <= kLoggedRejections) {
      say(spdlog::level::warn, fmt::format("run {}: {} {} rejected: {}{}", run.id, what, k, why,
                                           run.rejected_samples == kLoggedRejections
                                               ? " (further rejections are only counted)"
                                               : ""));
    }
  }

  // ---- reader callbacks (middleware threads) ----

  /// The run's record, created (pending) on its first sample. Requires the lock.
  MonitorRun& run_for_locked(const std::string& id) {
    auto& slot = runs[id];
    if (!slot) {
      slot = std::make_unique<MonitorRun>();
      slot->id = id;
      slot->first_seen = Clock::now();
    }
    return *slot;
  }

  void on_episode(const msg::EpisodeControl& e) {
    const std::string id = e.run_id().to_string();
    if (!serves(id)) return;
    if (e.command() == msg::EPISODE_STOP) {
      std::lock_guard lock(mutex);
      const auto it = runs.find(id);
      if (!stopping && it != runs.end() && it->second->phase == Phase::recording) {
        say(spdlog::level::info, fmt::format("run {}: STOP requested, waiting for the plant's summary", id));
      }
      return;
    }
    {
      std::lock_guard lock(mutex);
      if (stopping) return;
      MonitorRun& run = run_for_locked(id);
      if (run.phase != Phase::pending) {
        say(spdlog::level::warn, fmt::format("run {}: a second START ignored (the run is already recorded)", id));
        return;
      }
      run.phase = Phase::starting;  // samples keep being buffered while the scenario is built
    }
    // Parsing builds the models (a GMR fit can take seconds): not under the lock, which the stream callbacks need.
    std::shared_ptr<const Scenario> scenario;
    std::string error;
    try {
      validate_run_folder(id);
    } catch (const std::exception& ex) {
      error = ex.what();
    }
    if (error.empty()) {
      try {
        scenario = std::make_shared<const Scenario>(load_scenario_text(e.scenario_json().to_string(), id));
      } catch (const std::exception& ex) {
        error = std::string("its scenario is invalid: ") + ex.what();
      }
    }
    std::lock_guard lock(mutex);
    if (stopping) return;
    MonitorRun& run = run_for_locked(id);
    if (!error.empty()) {
      skip_locked(run, error);
      return;
    }
    run.local_reference = e.mode() == msg::LOOP_LOCKSTEP;
    start_recording_locked(run, std::move(scenario));
  }

  void on_state(const msg::PlantState& s) {
    const std::string id = s.run_id().to_string();
    if (!serves(id)) return;
    std::lock_guard lock(mutex);
    if (stopping) return;
    MonitorRun& run = run_for_locked(id);
    const std::int64_t k = as_step(s.step());
    if (run.phase == Phase::closed || k < run.next_row || run.states.count(k) != 0) return;  // over, or a duplicate
    ObservedState observed{s.xi(), s.u_applied(), s.d_applied()};
    if (run.phase != Phase::recording) {
      buffer_pending(run, run.states, k, std::move(observed));
      return;
    }
    const std::string bad = check_state(k, observed, *run.scenario);
    if (!bad.empty()) return reject(run, "state", k, bad);
    run.states.emplace(k, std::move(observed));
    advance_locked(run);
  }

  void on_reference(const msg::ReferenceSample& r) {
    const std::string id = r.run_id().to_string();
    if (!serves(id)) return;
    std::lock_guard lock(mutex);
    if (stopping) return;
    MonitorRun& run = run_for_locked(id);
    const std::int64_t k = as_step(r.step());
    if (run.phase == Phase::closed || k < run.next_row || run.references.count(k) != 0) return;
    if (run.phase != Phase::recording) {
      buffer_pending(run, run.references, k, r.xi_ref());
      return;
    }
    const std::string bad = check_reference(k, r.xi_ref(), *run.scenario);
    if (!bad.empty()) return reject(run, "reference", k, bad);
    run.references.emplace(k, r.xi_ref());
    advance_locked(run);
  }

  void on_summary(const msg::EpisodeSummary& s) {
    const std::string id = s.run_id().to_string();
    if (!serves(id)) return;
    std::lock_guard lock(mutex);
    if (stopping) return;
    MonitorRun& run = run_for_locked(id);
    if (run.phase == Phase::closed || run.summary) return;
    run.summary = s;
    run.summary_arrival = Clock::now();
    advance_locked(run);
  }

  void on_gains_ack(const msg::GainsAck& a) {
    const std::string id = a.run_id().to_string();
    if (!serves(id)) return;
    if (a.accepted()) {
      say(spdlog::level::info, fmt::format("run {}: gains request {} accepted, applies from step {}", id,
                                           a.request_id(), a.applied_from_step()));
    } else {
      say(spdlog::level::warn,
          fmt::format("run {}: gains request {} refused: {}", id, a.request_id(), a.reason().to_string()));
    }
    std::lock_guard lock(mutex);
    if (stopping) return;
    MonitorRun& run = run_for_locked(id);
    if (run.phase != Phase::closed) ++run.gains_acks;
  }

  void on_disturbance_ack(const msg::DisturbanceAck& a) {
    const std::string id = a.run_id().to_string();
    if (!serves(id)) return;
    if (a.accepted()) {
      say(spdlog::level::info, fmt::format("run {}: disturbance {} accepted", id, a.injection_id()));
    } else {
      say(spdlog::level::warn,
          fmt::format("run {}: disturbance {} rejected: {}", id, a.injection_id(), a.reason().to_string()));
    }
    std::lock_guard lock(mutex);
    if (stopping) return;
    MonitorRun& run = run_for_locked(id);
    if (run.phase != Phase::closed) ++run.disturbance_acks;
  }

  // ---- run life cycle (all with the lock held) ----

  template <class Value>
  void buffer_pending(MonitorRun& run, std::map<std::int64_t, Value>& buffer, std::int64_t k, Value value) {
    if (buffer.size() >= kMaxPendingSamples) {
      if (!run.overflow_logged) {
        say(spdlog::level::warn, fmt::format("run {}: no START yet and {} samples buffered: dropping more", run.id,
                                             kMaxPendingSamples));
        run.overflow_logged = true;
      }
      return;
    }
    buffer.emplace(k, std::move(value));
  }

  void skip_locked(MonitorRun& run, const std::string& why) {
    say(spdlog::level::err, fmt::format("run {}: skipped: {}", run.id, why));
    run.phase = Phase::closed;
    run.states.clear();
    run.references.clear();
    health->report("failed", run.id, net::bounded("monitor: " + why, 256));
  }

  void start_recording_locked(MonitorRun& run, std::shared_ptr<const Scenario> scenario) {
    const Scenario& s = *scenario;
    run.dir = options.out / run.id;
    const std::filesystem::path csv = run.dir / "trajectory.csv";
    std::error_code ec;
    std::filesystem::create_directories(run.dir, ec);
    if (ec) return skip_locked(run, "cannot create " + run.dir.string() + ": " + ec.message());
    // Files of an earlier run of the same id would describe another trajectory than the new CSV.
    for (const char* stale : {"summary.json", "time.png", "phase.png"}) std::filesystem::remove(run.dir / stale, ec);
    run.csv.open(csv, std::ios::out | std::ios::trunc);
    if (!run.csv) return skip_locked(run, "cannot open " + csv.string() + " for writing");
    write_trajectory_header(run.csv, s.dim());
    try {
      run.metrics.emplace(s.h, s.target);
    } catch (const std::exception& ex) {
      run.csv.close();
      return skip_locked(run, ex.what());
    }
    run.scenario = std::move(scenario);
    run.phase = Phase::recording;
    // A summary that overtook START: its grace for the missing samples starts now.
    if (run.summary) run.summary_arrival = Clock::now();

    // What arrived before START is validated now that the dimension is known.
    for (auto it = run.states.begin(); it != run.states.end();) {
      const std::string bad = check_state(it->first, it->second, s);
      if (bad.empty()) {
        ++it;
        continue;
      }
      reject(run, "state", it->first, bad);
      it = run.states.erase(it);
    }
    for (auto it = run.references.begin(); it != run.references.end();) {
      const std::string bad = check_reference(it->first, it->second, s);
      if (bad.empty()) {
        ++it;
        continue;
      }
      reject(run, "reference", it->first, bad);
      it = run.references.erase(it);
    }

    health->report("running", run.id);
    if (!live_status) {
      say(spdlog::level::info, fmt::format("run {}: recording scenario {} ({} controller, {} steps, d = {}) into {}",
                                           run.id, s.name, controller_type(s.controller), s.steps, s.dim(), run.dir.string()));
    }
    advance_locked(run);
  }

  /// In lockstep the reference of step k comes from the scenario (the plant publishes none).
  static void local_reference_locked(MonitorRun& run, std::int64_t k) {
    const Scenario& s = *run.scenario;
    if (!run.local_reference || k < 0 || k > s.steps || run.references.count(k) != 0) return;
    const auto col = s.reference_samples.col(k);
    run.references.emplace(k, std::vector<double>(col.data(), col.data() + col.size()));
  }

  /// Writes every complete row in step order, then closes the run if its summary says it is over.
  void advance_locked(MonitorRun& run) {
    if (run.phase != Phase::recording) return;
    const Scenario& s = *run.scenario;
    // Row N has no successor state: it is the last row, written only once the summary says the run is over.
    while (run.next_row < s.steps) {
      const std::int64_t k = run.next_row;
      local_reference_locked(run, k);
      const auto state = run.states.find(k);
      const auto next = run.states.find(k + 1);
      const auto ref = run.references.find(k);
      if (state == run.states.end() || next == run.states.end() || ref == run.references.end()) break;
      write_trajectory_row(run.csv, k, s.h, state->second.xi, ref->second, next->second.u, next->second.d);
      run.metrics->add(k, state->second.xi, ref->second);
      run.states.erase(state);
      run.references.erase(ref);
      ++run.next_row;
    }
    if (!run.summary) return;
    const std::int64_t last = std::min(as_step(run.summary->steps()), s.steps);
    local_reference_locked(run, last);
    if (run.next_row == last && run.states.count(last) != 0 && run.references.count(last) != 0) finish_locked(run);
  }

  /// Writes the last row (what arrived of it), closes the CSV and hands the run to the finisher thread.
  void finish_locked(MonitorRun& run) {
    const Scenario& s = *run.scenario;
    const std::int64_t k = run.next_row;
    local_reference_locked(run, k);
    const auto state = run.states.find(k);
    const auto ref = run.references.find(k);
    if (state != run.states.end() && ref != run.references.end()) {
      const std::vector<double> zero(s.dim(), 0.0);  // u_N and d_N are never applied: 0, as in `pma simulate`
      write_trajectory_row(run.csv, k, s.h, state->second.xi, ref->second, zero, zero);
      run.metrics->add(k, state->second.xi, ref->second);
      ++run.next_row;
    }
    const std::int64_t reported = as_step(run.summary->steps());
    if (run.next_row - 1 != reported) {
      say(spdlog::level::warn,
          fmt::format("run {}: trajectory.csv ends at step {} but the plant reported {} steps ({}): samples were lost "
                      "or never published",
                      run.id, run.next_row - 1, reported, run.summary->status().to_string()));
    }
    run.csv.close();
    if (!run.csv && !run.csv_failed) {
      say(spdlog::level::err, fmt::format("run {}: writing {} failed", run.id, (run.dir / "trajectory.csv").string()));
    }
    FinishedRun job;
    job.id = run.id;
    job.scenario = run.scenario;
    job.dir = run.dir;
    job.plant = *run.summary;
    job.metrics = run.metrics->result();
    job.rows = run.next_row;
    job.gains_acks = run.gains_acks;
    job.disturbance_acks = run.disturbance_acks;
    job.rejected_samples = run.rejected_samples;
    finish_queue.push_back(std::move(job));
    finish_ready.notify_one();
    run.phase = Phase::closed;
    run.states.clear();
    run.references.clear();
    run.metrics.reset();
    run.scenario.reset();
  }

  void flush_locked(MonitorRun& run) {
    if (run.csv.flush() || run.csv_failed) return;
    run.csv_failed = true;
    say(spdlog::level::err, fmt::format("run {}: writing {} failed (disk full?)", run.id,
                                        (run.dir / "trajectory.csv").string()));
  }

  // ---- threads ----

  void housekeep() {
    std::unique_lock lock(mutex);
    while (!stopping) {
      housekeeper_wake.wait_for(lock, kFlushPeriod, [this] { return stopping; });
      if (stopping) break;
      const auto now = Clock::now();
      std::string status;
      for (auto it = runs.begin(); it != runs.end();) {
        MonitorRun& run = *it->second;
        if (run.phase == Phase::pending && now - run.first_seen > kPendingLifetime) {
          spdlog::debug("run {}: samples without a START dropped", run.id);
          it = runs.erase(it);
          continue;
        }
        if (run.phase == Phase::recording) {
          flush_locked(run);
          if (run.summary && now - run.summary_arrival >= options.summary_grace) {
            finish_locked(run);
          } else if (live_status) {
            status += fmt::format("{}{}: step {}/{}  ISE so far {:.4e}", status.empty() ? "" : "   ", run.id,
                                  run.next_row, run.scenario->steps, run.metrics->result().ise);
          }
        }
        ++it;
      }
      lock.unlock();
      show_status(status);
      lock.lock();
    }
  }

  void finish_loop() {
    for (;;) {
      FinishedRun job;
      {
        std::unique_lock lock(mutex);
        finish_ready.wait(lock, [this] { return stopping || !finish_queue.empty(); });
        if (finish_queue.empty()) return;  // stopping, and every queued run is written
        job = std::move(finish_queue.front());
        finish_queue.pop_front();
      }
      write_outputs_or_log(job);
    }
  }

  void write_outputs_or_log(const FinishedRun& job) {
    try {
      write_outputs(job);
    } catch (const std::exception& ex) {
      say(spdlog::level::err, fmt::format("run {}: output not written: {}", job.id, ex.what()));
      health->report("failed", job.id, net::bounded(ex.what(), 256));
    }
  }

  /// summary.json (the keys of `pma simulate` plus plant_summary and monitor), the plots, the runs.csv line and the
  /// table row; then health "done".
  void write_outputs(const FinishedRun& job) {
    const Scenario& s = *job.scenario;
    const msg::EpisodeSummary& plant = job.plant;
    const std::string status = plant.status().to_string();
    const bool ise_matches = job.metrics.ise == plant.ise();  // same accumulator, same order: exact
    if (!ise_matches) {
      say(spdlog::level::err,
          fmt::format("run {}: the ISE computed from the observed samples ({:.17g}, {} samples) differs from the "
                      "plant's ({:.17g})",
                      job.id, job.metrics.ise, job.metrics.samples, plant.ise()));
    }
    const nlohmann::json summary = {
        {"scenario", s.name},
        {"status", status},
        {"controller", controller_type(s.controller)},
        {"steps", s.steps},
        {"h", s.h},
        {"metrics", metrics_to_json(job.metrics)},
        {"controller_faults", plant.controller_faults()},
        {"config", scenario_to_json(s)},
        {"plant_summary", plant_summary_to_json(plant)},
        {"monitor",
         {{"rejected_samples", job.rejected_samples},
          {"gains_acks", job.gains_acks},
          {"disturbance_acks", job.disturbance_acks},
          {"ise_matches_plant", ise_matches},
          {"rows", job.rows}}},
    };
    {
      StagedOutput staged(job.dir);  // summary.json appears whole or not at all
      std::ofstream out(staged.dir() / "summary.json");
      // replace: the plant's message is text from the wire; never let a bad byte lose the summary.
      out << summary.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
      if (!out.flush()) throw std::runtime_error("summary.json: write failed");
      out.close();
      staged.commit();
    }
    if (options.plots && job.rows > 0) {
      try {
        StagedOutput staged(job.dir);
        PlotRequest request{job.dir / "trajectory.csv",
                            staged.dir(),
                            job.id == s.name ? s.name : job.id + " (" + s.name + ")",
                            s.dim(),
                            s.xi0,
                            s.target,
                            {}};
        for (const auto& e : s.schedule->events()) {
          request.shaded_windows.emplace_back(static_cast<double>(e.window.first) * s.h,
                                              static_cast<double>(e.window.last) * s.h);
        }
        render_plots(request);
        staged.commit();
      } catch (const std::exception& ex) {
        say(spdlog::level::err, fmt::format("run {}: plots not written: {}", job.id, ex.what()));
      }
    }
    append_runs_csv(job, status);
    print_result(job, status);
    health->report("done", job.id, status);
  }

  void append_runs_csv(const FinishedRun& job, const std::string& status) {
    const std::filesystem::path path = options.out / "runs.csv";
    std::error_code ec;
    const bool fresh = !std::filesystem::exists(path, ec) || std::filesystem::file_size(path, ec) == 0;
    const Metrics& m = job.metrics;
    const msg::LoopStatistics& l = job.plant.loop();
    std::string text = fresh ? "run_id,status,controller,steps,ise,iae,itae,final_error,max_error,late_commands,"
                               "missing_commands,rejected_samples\n"
                             : "";
    // Shortest round-trip numbers, like trajectory.csv.
    text += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\n", csv_field(job.id), csv_field(status),
                        csv_field(controller_type(job.scenario->controller)), job.plant.steps(), m.ise, m.iae, m.itae,
                        m.final_error, m.max_error, l.late_commands(), l.missing_commands(),
                        job.plant.rejected_samples());
    std::ofstream out(path, std::ios::app);
    out << text;  // one write: lines of concurrent monitors do not interleave
    if (!out.flush()) say(spdlog::level::err, fmt::format("run {}: appending to {} failed", job.id, path.string()));
  }

  void print_result(const FinishedRun& job, const std::string& status) {
    const Metrics& m = job.metrics;
    const msg::LoopStatistics& l = job.plant.loop();
    std::lock_guard lock(output_mutex);
    clear_status_locked();
    if (live_status) {
      std::fprintf(stderr, "%s: step %lld/%lld  ISE %.4e  %s -> %s\n", job.id.c_str(),
                   static_cast<long long>(std::max<std::int64_t>(job.rows - 1, 0)), static_cast<long long>(job.scenario->steps), m.ise,
                   status.c_str(), job.dir.string().c_str());
      std::fflush(stderr);
    } else {
      spdlog::info("run {}: {} after {} steps, ISE {:.6e}; wrote {}", job.id, status, job.plant.steps(), m.ise,
                   job.dir.string());
    }
    if (!table_header_printed) {
      std::cout << fmt::format("{:<28} {:<9} {:<10} {:>7} {:>12} {:>12} {:>12} {:>12} {:>12} {:>6} {:>7} {:>8}\n",
                               "run", "status", "controller", "steps", "ISE", "IAE", "ITAE", "final error",
                               "max error", "late", "missing", "rejected");
      table_header_printed = true;
    }
    std::cout << fmt::format("{:<28} {:<9} {:<10} {:>7} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e} {:>6} "
                             "{:>7} {:>8}\n",
                             job.id, status, controller_type(job.scenario->controller), job.plant.steps(), m.ise, m.iae, m.itae,
                             m.final_error, m.max_error, l.late_commands(), l.missing_commands(),
                             job.plant.rejected_samples())
              << std::flush;
  }
};

MonitorNode::MonitorNode(MonitorNodeOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
MonitorNode::~MonitorNode() = default;

void MonitorNode::serve() {
  std::atomic<bool> never{false};
  net::wait_for_shutdown(never);
  spdlog::info("monitor: shutting down");
}

}  // namespace pma
