#include "plant/node/plant_node.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <vector>

#include "transport/health.hpp"
#include "transport/messages.hpp"
#include "scenario/scenario.hpp"
#include "idl/pmaPubSubTypes.h"
#include "metrics/loop_statistics.hpp"
#include "metrics/metrics.hpp"

namespace pma {
namespace {

using Clock = std::chrono::steady_clock;

double micros(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

struct Injection {
  std::int64_t first;
  std::int64_t last;
  std::vector<double> values;  // (last - first + 1) x dim
};

struct ReceivedCommand {
  msg::Command sample;
  Clock::time_point arrival;
};

struct Run {
  std::string id;
  Scenario scenario;
  msg::EpisodeControl control;
  std::mutex mutex;
  std::condition_variable changed;
  std::map<std::uint64_t, ReceivedCommand> commands;
  std::vector<Injection> injections;
  std::set<std::uint32_t> acked_injections;  // each ack is an instance of pma/disturbance_ack, unregistered at the end
  std::string refused;                        // START refused (invalid scenario): its thread only reports it
  bool finished = false;                     // under mutex: no ack of this run is written any more
  // Lockstep without pacing: while set (under mutex), the command callback takes the steps itself, which saves the
  // wake-up of this run's thread on every step; the thread only waits for the end (`loop_over`).
  std::function<void(const msg::Command&)> step_on_command;
  bool loop_over = false;                    // under mutex
  Clock::time_point last_step_time;          // under mutex: the last command taken by the callback
  std::atomic<std::int64_t> step{-1};  // the last step whose state was published
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> rejected_samples{0};
  std::atomic<std::uint64_t> rejected_injections{0};
  std::atomic<std::uint64_t> late_commands{0};
  std::thread thread;
};

void fill(msg::LoopStatistics& out, const SeriesSummary& period, const SeriesSummary& jitter,
          const SeriesSummary& exec) {
  out.period_mean_us(period.mean);
  out.period_p50_us(period.p50);
  out.period_p99_us(period.p99);
  out.period_max_us(period.max);
  out.jitter_mean_us(jitter.mean);
  out.jitter_p99_us(jitter.p99);
  out.jitter_max_us(jitter.max);
  out.exec_mean_us(exec.mean);
  out.exec_p99_us(exec.p99);
  out.exec_max_us(exec.max);
}

}  // namespace

struct PlantNode::Impl {
  PlantNodeOptions options;
  net::DdsNode node;
  net::Writer<msg::ReferenceSample>& reference_writer;
  net::Writer<msg::PlantState>& state_writer;
  net::Writer<msg::DisturbanceAck>& ack_writer;
  net::Writer<msg::EpisodeSummary>& summary_writer;
  net::HealthReporter health;
  std::mutex runs_mutex;
  std::condition_variable run_ended;
  std::map<std::string, std::shared_ptr<Run>> runs;  // live runs only
  net::FinishedRuns finished{kRememberedRuns};        // a re-delivered START of one of these is ignored
  std::vector<std::thread> exited;                    // threads of finished runs, joined at the next START
  bool closing = false;
  // Acks of injections for runs not (or no longer) served here: kept for a late-matching injector, the oldest
  // unregistered beyond kMaxStrayAcks.
  std::mutex stray_mutex;
  std::deque<msg::DisturbanceAck> stray_acks;
  net::UnregisterQueue unregisters;  // for the callbacks, which must not wait for acknowledgments themselves
  // The last finished run, whose instances are unregistered when the next run ends (see finish).
  struct Retired {
    std::string id;
    std::set<std::uint32_t> acked_injections;
  };
  std::mutex retired_mutex;
  std::optional<Retired> retired;
  net::Reader<msg::Command>* command_reader = nullptr;

  static constexpr std::size_t kRememberedRuns = 4096;
  static constexpr std::size_t kMaxStrayAcks = 64;

  explicit Impl(PlantNodeOptions o)
      : options(std::move(o)),
        node(options.domain, "pma-plant", options.transport, options.partition),
        reference_writer(node.make_writer(net::topics::kReference)),
        state_writer(node.make_writer(net::topics::kState)),
        ack_writer(node.make_writer(net::topics::kDisturbanceAck)),
        summary_writer(node.make_writer(net::topics::kSummary)),
        health(node, msg::ROLE_PLANT) {
    command_reader = &node.make_reader(net::topics::kCommand, [this](const msg::Command& c) { on_command(c); });
    node.make_reader(net::topics::kDisturbance, [this](const msg::DisturbanceInjection& d) { on_disturbance(d); });
    node.make_reader(net::topics::kEpisode, [this](const msg::EpisodeControl& e) { on_episode(e); });
    health.report(runtime::ParticipantState::ready, options.runs.size() == 1 ? *options.runs.begin() : "");
  }

  ~Impl() {
    node.close_callbacks();  // none may run while the members below go away
    std::vector<std::thread> threads;
    {
      std::unique_lock lock(runs_mutex);
      closing = true;  // no new run from here on
      for (auto& [id, run] : runs) request_stop(*run);
      // Each run publishes its summary ("stopped"), unregisters its instances and hands over its thread.
      run_ended.wait(lock, [&] { return runs.empty(); });
      threads.swap(exited);
    }
    for (auto& t : threads) t.join();
  }

  bool serves(const std::string& id) const { return net::serves_run(options.runs, options.run_prefixes, id); }

  static void request_stop(Run& run) {
    std::lock_guard lock(run.mutex);  // under the lock: the stepping thread cannot miss the wake-up
    run.stop.store(true);
    run.changed.notify_all();
  }

  /// Joins the threads of runs that finished since the last call; they have nothing left to do but return.
  void join_exited() {
    std::vector<std::thread> threads;
    {
      std::lock_guard lock(runs_mutex);
      threads.swap(exited);
    }
    for (auto& t : threads) t.join();
  }

  std::shared_ptr<Run> find(const std::string& id) {
    std::lock_guard lock(runs_mutex);
    const auto it = runs.find(id);
    return it == runs.end() ? nullptr : it->second;
  }

  void on_episode(const msg::EpisodeControl& e) {
    const std::string id = e.run_id().to_string();
    if (!serves(id)) return;
    if (e.command() == msg::EPISODE_STOP) {
      if (auto run = find(id)) request_stop(*run);
      return;
    }
    join_exited();  // a safe point: never on a run's own thread
    auto run = std::make_shared<Run>();
    run->id = id;
    run->control = e;
    try {
      run->scenario = load_scenario_text(e.scenario_json().to_string(), id);
    } catch (const std::exception& ex) {
      run->refused = std::string("invalid scenario: ") + ex.what();
    }
    std::lock_guard lock(runs_mutex);
    // A START already being served, or one of a finished run (re-delivered to a reader that matched again).
    if (closing || runs.count(id) != 0 || finished.contains(id)) return;
    runs.emplace(id, run);
    try {
      run->thread = std::thread([this, run] { serve_run(*run); });
    } catch (const std::system_error& ex) {
      runs.erase(id);
      finished.insert(id);
      publish_failure(id, std::string("cannot start the run's thread: ") + ex.what());
      unregisters.post([this, id] { unregister_summary(id); });
    }
  }

  void on_command(const msg::Command& c) {
    auto run = find(c.run_id().to_string());
    if (!run) return;
    const auto now = Clock::now();
    std::lock_guard lock(run->mutex);
    if (static_cast<std::int64_t>(c.step()) < run->step.load()) {
      run->late_commands.fetch_add(1);  // real time: arrived after its tick; lockstep never gets here
      return;
    }
    // Stepped here unless another run's end holds the state writer's writes off (see finish): then the run's thread
    // takes this command, as this thread must stay free for the acknowledgments that hold waits for.
    if (run->step_on_command && static_cast<std::int64_t>(c.step()) == run->step.load() &&
        !state_writer.writes_held()) {
      run->step_on_command(c);  // steps, publishes the next state; notifies the run's thread at the end only
      return;
    }
    run->commands[c.step()] = ReceivedCommand{c, now};
    run->changed.notify_all();
  }

  void on_disturbance(const msg::DisturbanceInjection& d) {
    const std::string id = d.run_id().to_string();
    if (!serves(id)) return;
    msg::DisturbanceAck ack;
    ack.run_id(d.run_id());
    ack.injection_id(d.injection_id());
    auto run = find(id);
    std::string reason;
    if (!run) {
      std::lock_guard lock(runs_mutex);
      reason = finished.contains(id) ? "run '" + id + "' has ended" : "unknown run '" + id + "'";
    } else {
      const std::size_t dim = run->scenario.dim();
      const std::int64_t now = run->step.load();
      const auto steps = d.last_step() - d.first_step() + 1;
      if (d.dim() != dim) {
        reason = "dimension " + std::to_string(d.dim()) + ", the run has " + std::to_string(dim);
      } else if (steps < 1 || d.values().size() != static_cast<std::size_t>(steps) * dim) {
        reason = "expected " + std::to_string(std::max<std::int64_t>(steps, 0) * static_cast<std::int64_t>(dim)) +
                 " values for steps " + std::to_string(d.first_step()) + ".." + std::to_string(d.last_step()) +
                 ", got " + std::to_string(d.values().size());
      } else if (d.first_step() <= now) {
        reason = "window starts at step " + std::to_string(d.first_step()) + " but the run is already at step " +
                 std::to_string(now);
      } else {
        for (std::size_t i = 0; i < d.values().size() && reason.empty(); ++i) {
          if (!std::isfinite(d.values()[i])) {
            reason = "value for step " + std::to_string(d.first_step() + static_cast<std::int64_t>(i / dim)) +
                     ", axis " + std::to_string(i % dim) + " is not finite";
          }
        }
      }
      if (reason.empty()) {
        std::lock_guard lock(run->mutex);
        // Re-check under the lock: the run may have moved on since.
        if (run->finished) {
          reason = "run '" + id + "' has ended";
        } else if (d.first_step() <= run->step.load()) {
          reason = "window starts at step " + std::to_string(d.first_step()) + " but the run is already at step " +
                   std::to_string(run->step.load());
        } else {
          run->injections.push_back(Injection{d.first_step(), d.last_step(), d.values()});
        }
      }
      if (!reason.empty()) run->rejected_injections.fetch_add(1);
    }
    ack.accepted(reason.empty());
    ack.reason(net::bounded(reason, 256));
    if (reason.empty()) {
      spdlog::info("run {}: disturbance {} ({}) accepted for steps {}..{}", id, d.injection_id(),
                   d.profile().to_string(), d.first_step(), d.last_step());
    } else {
      spdlog::warn("run {}: disturbance {} rejected: {}", id, d.injection_id(), reason);
    }
    if (run) {
      // Written under the run's lock, so that finish() unregisters it, or sees the run as finished first.
      std::lock_guard lock(run->mutex);
      if (!run->finished) {
        run->acked_injections.insert(d.injection_id());
        if (!ack_writer.write(ack)) spdlog::error("run {}: ack of disturbance {} not written", id, d.injection_id());
        return;
      }
    }
    write_stray_ack(ack);
  }

  void write_stray_ack(const msg::DisturbanceAck& ack) {
    std::lock_guard lock(stray_mutex);
    if (!ack_writer.write(ack)) {
      spdlog::error("run {}: ack of disturbance {} not written", ack.run_id().to_string(), ack.injection_id());
    }
    stray_acks.push_back(ack);
    if (stray_acks.size() > kMaxStrayAcks) {
      unregisters.post([this, oldest = stray_acks.front()] { ack_writer.unregister(oldest); });
      stray_acks.pop_front();
    }
  }

  static msg::EpisodeSummary failure_summary(const std::string& id, const std::string& message) {
    msg::EpisodeSummary s;
    s.run_id(id);
    s.status(msg::RUN_FAILED);
    s.message(net::bounded(message, 256));
    return s;
  }

  /// For a run whose thread could not start.
  void publish_failure(const std::string& id, const std::string& message) {
    if (!summary_writer.write(failure_summary(id, message))) spdlog::error("run {}: summary not written", id);
    health.report(runtime::ParticipantState::failed, id, message);
  }

  void unregister_summary(const std::string& id) {
    msg::EpisodeSummary key;
    key.run_id(id);
    summary_writer.unregister_quiescing(key);  // written by run threads only
  }

  /// The end of a run, after its summary was written: unregisters the previous finished run's instances (this
  /// one's wait for the next run's end) and hands the run's thread over to be joined; the Run itself is freed when
  /// this thread returns.
  void finish(Run& run) {
    Retired ended{run.id, {}};
    {
      std::lock_guard lock(run.mutex);
      run.finished = true;
      ended.acked_injections.swap(run.acked_injections);
    }
    // The run's instances stay registered until the next run ends, so that a reader matching late (a monitor
    // whose discovery of this plant lagged) still gets the whole run from the writers' history.
    std::optional<Retired> previous;
    {
      std::lock_guard lock(retired_mutex);
      previous.swap(retired);
      retired = std::move(ended);
    }
    if (previous) unregister_run(*previous);
    {
      std::lock_guard lock(runs_mutex);
      finished.insert(run.id);
      exited.push_back(std::move(run.thread));  // assigned before this thread could take runs_mutex
      runs.erase(run.id);
    }
    run_ended.notify_all();
  }

  /// Unregisters a finished run's instances: the writers drop its samples and free the slots. Holding off the
  /// other runs' writes for the few ms an unregister waits for the acknowledgments keeps a writer that several runs
  /// share from never pausing (see net::Writer::unregister_quiescing). Run threads write these three, and so does
  /// the command callback the state writer, but not while its writes are held (on_command).
  void unregister_run(const Retired& r) {
    msg::PlantState state_key;
    state_key.run_id(r.id);
    state_writer.unregister_quiescing(state_key);
    msg::ReferenceSample reference_key;
    reference_key.run_id(r.id);
    reference_writer.unregister_quiescing(reference_key);  // false in lockstep: never written
    unregister_summary(r.id);
    for (const std::uint32_t injection : r.acked_injections) {  // written by the disturbance callback: not held
      msg::DisturbanceAck ack_key;
      ack_key.run_id(r.id);
      ack_key.injection_id(injection);
      ack_writer.unregister(ack_key);
    }
  }

  void add_disturbance(Run& run, std::int64_t k, std::span<double> d) {
    std::lock_guard lock(run.mutex);
    add_disturbance_locked(run, k, d);
  }

  /// d_k: the scenario's schedule plus the accepted injections; run.mutex held.
  static void add_disturbance_locked(Run& run, std::int64_t k, std::span<double> d) {
    run.scenario.schedule->value(k, d);
    const std::size_t dim = d.size();
    for (const Injection& inj : run.injections) {
      if (k < inj.first || k > inj.last) continue;
      const std::size_t row = static_cast<std::size_t>(k - inj.first) * dim;
      for (std::size_t i = 0; i < dim; ++i) d[i] += inj.values[row + i];
    }
  }

  /// False when the middleware refused the state (the run cannot go on).
  bool publish(const Run& run, std::int64_t k, std::span<const double> xi, const std::vector<double>& u_applied,
               const std::vector<double>& d_applied, msg::ReferenceSample& ref, msg::PlantState& state,
               bool with_reference) {
    const std::size_t dim = run.scenario.dim();
    if (with_reference) {
      ref.step(static_cast<std::uint64_t>(k));
      net::to_sequence({run.scenario.reference_samples.col(k).data(), dim}, ref.xi_ref());
      if (!reference_writer.write(ref)) spdlog::error("run {}: reference {} not written", run.id, k);
    }
    state.step(static_cast<std::uint64_t>(k));
    state.time(static_cast<double>(k) * run.scenario.h);
    net::to_sequence(xi, state.xi());
    state.u_applied() = u_applied;
    state.d_applied() = d_applied;
    if (state_writer.write(state)) return true;
    spdlog::error("run {}: state {} not written", run.id, k);
    return false;
  }

  void serve_run(Run& run) {
    msg::EpisodeSummary summary;
    try {
      if (!run.refused.empty()) throw std::invalid_argument(run.refused);
      summary = run_loop(run);
    } catch (const std::exception& ex) {
      spdlog::error("run {}: {}", run.id, ex.what());
      summary = failure_summary(run.id, ex.what());
    }
    if (!summary_writer.write(summary)) spdlog::error("run {}: summary not written", run.id);
    const runtime::RunStatus status = net::from_msg(summary.status());
    const std::string message = summary.message().to_string();
    spdlog::info("run {}: {} after {} steps, ISE {:.6e}{}", run.id, runtime::to_string(status), summary.steps(),
                 summary.ise(), message.empty() ? "" : " (" + message + ")");
    if (status == runtime::RunStatus::failed) {
      health.report(runtime::ParticipantState::failed, run.id, message);
    } else {
      health.report(runtime::ParticipantState::done, run.id, std::string(runtime::to_string(status)));
    }
    finish(run);
  }

  /// Runs the episode; returns its summary (any status).
  msg::EpisodeSummary run_loop(Run& run) {
    const Scenario& s = run.scenario;
    const std::size_t dim = s.dim();
    const bool lockstep = run.control.mode() == msg::LOOP_LOCKSTEP;
    health.report(runtime::ParticipantState::running, run.id);
    spdlog::info("run {}: {} episode of {} steps (h = {})", run.id, lockstep ? "lockstep" : "real-time", s.steps, s.h);
    // Lockstep needs a controller before step 0 (TRANSIENT_LOCAL then covers any reader matching later).
    if (!state_writer.matches().wait_for(1, options.match_timeout) ||
        (!lockstep && !reference_writer.matches().wait_for(1, options.match_timeout)) ||
        !command_reader->matches().wait_for(1, options.match_timeout)) {
      spdlog::error("run {}: no controller matched within {} ms", run.id, options.match_timeout.count());
      return failure_summary(run.id,
                             "no controller matched within " + std::to_string(options.match_timeout.count()) + " ms");
    }

    const auto wall_start = Clock::now();  // steps/s counts the loop, not the wait for matching
    DsPlant plant = make_plant(s);
    MetricsAccumulator metrics(s.h, s.target);
    std::vector<double> u(dim, 0.0), d(dim, 0.0), u_applied, d_applied;
    msg::ReferenceSample ref;
    ref.run_id(run.id);
    msg::PlantState state;
    state.run_id(run.id);
    DurationSeries period, jitter, exec;
    period.reserve(static_cast<std::size_t>(s.steps));
    exec.reserve(static_cast<std::size_t>(s.steps));
    std::uint64_t missing = 0;
    std::uint64_t controller_faults = 0;
    std::string status = "ok";
    std::string message;

    const double tick_s = s.h * (lockstep ? 1.0 : run.control.time_scale());
    const auto tick = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(tick_s));
    const auto deadline = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(tick_s * run.control.deadline_fraction()));
    const double pace = run.control.pace_steps_per_s();
    const auto t0 = Clock::now();
    auto last_tick = t0;
    std::vector<Clock::time_point> published(static_cast<std::size_t>(s.steps) + 1);
    // A valid command becomes u; an invalid one is rejected with its reason and the last valid u is held.
    auto take_command = [&](const msg::Command& c, std::int64_t step) {
      const std::string bad = net::check_sample(c.u(), dim, "command u");
      if (bad.empty()) {
        u = c.u();
      } else {
        run.rejected_samples.fetch_add(1);
        spdlog::warn("run {}: command {} rejected: {}", run.id, step, bad);
      }
      exec.add(c.exec_time_us());
      controller_faults += c.held_non_finite() ? 1 : 0;
    };

    std::int64_t k = 0;
    // Step k's state goes out: metrics, then the sample. False when the run is over (its last step, a stop, or
    // the state not written). `locked`: the caller holds run.mutex.
    auto publish_step = [&](bool locked) {
      metrics.add(k, plant.state(), {s.reference_samples.col(k).data(), dim});
      published[static_cast<std::size_t>(k)] = Clock::now();
      if (locked) {
        run.step.store(k);
      } else {
        std::lock_guard lock(run.mutex);
        run.step.store(k);
      }
      // Lockstep: the controller and the monitor take xi*_k from the same resolved scenario, which saves one
      // message per step (a quarter of the step's latency, measured against a bare ping-pong).
      if (!publish(run, k, plant.state(), u_applied, d_applied, ref, state, !lockstep)) {
        status = "failed";
        message = "state " + std::to_string(k) + " not written";
        return false;
      }
      return k < s.steps && !run.stop.load();
    };
    // Lockstep: u_k arrived (run.mutex held); steps the plant to k + 1 and publishes it. False when the run is over.
    auto lockstep_step = [&](const msg::Command& c) {
      take_command(c, k);
      std::fill(d.begin(), d.end(), 0.0);
      add_disturbance_locked(run, k, d);
      if (!plant.step(u, d) || !within_bound(plant.state(), s.plant.divergence_bound)) {
        status = "diverged";
        message = "state diverged at step " + std::to_string(k + 1);
        return false;
      }
      u_applied = u;
      d_applied = d;
      const auto now = Clock::now();
      period.add(micros(now - last_tick));
      last_tick = now;
      ++k;
      return publish_step(true);
    };

    if (!lockstep) {
      for (;; ++k) {
        if (k > 0) {
          // Real time: tick k at t0 + k * period; first step the plant from k-1 with the held command.
          std::this_thread::sleep_until(t0 + k * tick);
          const auto now = Clock::now();
          period.add(micros(now - last_tick));
          jitter.add(std::abs(micros(now - (t0 + k * tick))));
          std::unique_lock lock(run.mutex);
          const auto it = run.commands.find(static_cast<std::uint64_t>(k - 1));
          if (it == run.commands.end()) {
            ++missing;  // zero-order hold of the last command
          } else {
            take_command(it->second.sample, k - 1);
            if (it->second.arrival - published[static_cast<std::size_t>(k - 1)] > deadline) {
              run.late_commands.fetch_add(1);
            }
          }
          run.commands.erase(run.commands.begin(), run.commands.upper_bound(static_cast<std::uint64_t>(k - 1)));
          lock.unlock();
          std::fill(d.begin(), d.end(), 0.0);
          add_disturbance(run, k - 1, d);
          if (!plant.step(u, d) || !within_bound(plant.state(), s.plant.divergence_bound)) {
            status = "diverged";
            message = "state diverged at step " + std::to_string(k);
            break;
          }
          u_applied = u;
          d_applied = d;
          last_tick = now;
        }
        if (!publish_step(false)) break;
      }
    } else if (publish_step(false)) {
      std::unique_lock lock(run.mutex);
      if (pace <= 0.0) {
        // The command callback takes the steps (see Run::step_on_command); this thread waits for the end, for a
        // stop, or until no command came for command_timeout.
        bool running = true;
        run.last_step_time = Clock::now();
        run.step_on_command = [&](const msg::Command& c) {
          if (!running) return;
          try {
            running = lockstep_step(c);
          } catch (const std::exception& ex) {
            status = "failed";
            message = ex.what();
            running = false;
          }
          run.last_step_time = Clock::now();
          if (!running) {
            run.loop_over = true;
            run.changed.notify_all();
          }
        };
        while (!run.loop_over && !run.stop.load()) {
          // A command the callback left to this thread: one that came before the callback took over, or while
          // another run's end held the state writer (see on_command).
          if (const auto it = run.commands.find(static_cast<std::uint64_t>(k)); it != run.commands.end()) {
            const msg::Command held = it->second.sample;
            run.commands.erase(run.commands.begin(), run.commands.upper_bound(static_cast<std::uint64_t>(k)));
            run.step_on_command(held);
            continue;
          }
          const auto until = run.last_step_time + options.command_timeout;
          if (Clock::now() >= until) {
            status = "failed";
            message = "no command for step " + std::to_string(k) + " within " +
                      std::to_string(options.command_timeout.count()) + " ms";
            break;
          }
          run.changed.wait_until(lock, until);
        }
        run.step_on_command = nullptr;  // under the lock: no callback is in it, and none enters it again
      } else {
        // Paced: this thread waits for each command and sleeps to the pace.
        for (;;) {
          const bool got = run.changed.wait_for(lock, options.command_timeout, [&] {
            return run.stop.load() || run.commands.count(static_cast<std::uint64_t>(k)) != 0;
          });
          if (run.stop.load()) break;
          if (!got) {
            status = "failed";
            message = "no command for step " + std::to_string(k) + " within " +
                      std::to_string(options.command_timeout.count()) + " ms";
            break;
          }
          const msg::Command cmd = run.commands[static_cast<std::uint64_t>(k)].sample;
          run.commands.erase(run.commands.begin(), run.commands.upper_bound(static_cast<std::uint64_t>(k)));
          if (!lockstep_step(cmd)) break;
          lock.unlock();
          std::this_thread::sleep_until(t0 + std::chrono::duration_cast<Clock::duration>(
                                                 std::chrono::duration<double>(static_cast<double>(k) / pace)));
          lock.lock();
        }
      }
    }
    if (run.stop.load() && status == "ok" && k < s.steps) {
      status = "stopped";
      message = "stopped at step " + std::to_string(k);
    }

    const Metrics m = metrics.result();
    msg::EpisodeSummary summary;
    summary.run_id(run.id);
    summary.status(net::to_msg(runtime::run_status_from_string(status)));
    summary.message(net::bounded(message, 256));
    summary.steps(static_cast<std::uint64_t>(k));
    summary.ise(m.ise);
    summary.ise_axis(m.ise_axis);
    summary.iae(m.iae);
    summary.itae(m.itae);
    summary.final_error(m.final_error);
    summary.max_error(m.max_error);
    fill(summary.loop(), period.summary(), jitter.summary(), exec.summary());
    summary.loop().late_commands(run.late_commands.load());
    summary.loop().missing_commands(missing);
    summary.rejected_samples(run.rejected_samples.load());
    summary.rejected_injections(run.rejected_injections.load());
    summary.controller_faults(controller_faults);
    summary.wall_time_s(std::chrono::duration<double>(Clock::now() - wall_start).count());
    return summary;
  }
};

PlantNode::PlantNode(PlantNodeOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
PlantNode::~PlantNode() = default;

void PlantNode::serve() {
  std::atomic<bool> never{false};
  net::wait_for_shutdown(never);
  spdlog::info("plant: shutting down (peak RSS {:.1f} MiB)", net::peak_rss_mib());
}

}  // namespace pma
