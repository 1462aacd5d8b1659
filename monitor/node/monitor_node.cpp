#include "monitor/node/monitor_node.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <limits>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>
#include <variant>
#include <vector>

#include "idl/pmaPubSubTypes.h"
#include "monitor/node/run_files.hpp"
#include "monitor/node/status_line.hpp"
#include "runtime/peer_gone.hpp"
#include "runtime/run_recorder.hpp"
#include "runtime/run_table.hpp"
#include "scenario/scenario.hpp"
#include "transport/health.hpp"
#include "transport/messages.hpp"

namespace pma {
namespace {

using Clock = std::chrono::steady_clock;

/// The CSV is flushed (and the status line refreshed) this often: a killed monitor loses at most one period.
constexpr auto kFlushPeriod = std::chrono::milliseconds(500);
/// Samples of a run whose START never arrives (e.g. a START that a STOP replaced) are dropped after this.
constexpr auto kPendingLifetime = std::chrono::seconds(30);
/// The run table's bounds: a run waiting for its START holds as many samples as EarlySamples would (both streams),
/// plus its few acks and claims.
constexpr RunTableLimits kRunTableLimits{
    .finished = 4096, .early_runs = 64, .early_samples = 2 * EarlySamples::kMaxPerTopic + 1024};
constexpr auto kPlantMatchWait = std::chrono::milliseconds(30000);  // MonitorNodeOptions::ready_after_plant
/// A gone plant's summary is waited for this long before its run's record ends without it.
constexpr auto kGoneGrace = std::chrono::seconds(1);
/// Rejected samples of one run logged individually; later ones are only counted.
constexpr std::uint64_t kLoggedRejections = 10;

/// A live run's phase; before its START a run is only its held samples in the run table, and once closed it is
/// finished there (every further sample is ignored).
enum class Phase {
  starting,   // START being parsed (outside the lock)
  recording,  // the recorder and the CSV exist
  closed,     // finished, or skipped: leaves the run table once the call that closed it returns
};

/// What the monitor takes of each topic for a run, held in the run table when it comes before the run's START and
/// applied, once the run starts, in arrival order as if it had just come.
struct SeenState {
  ObservedState state;
  SourceId from;
};
struct SeenReference {
  ObservedReference reference;
};
struct SeenSummary {
  msg::EpisodeSummary summary;
  SourceId from;
};
struct SeenClaimAck {  // the plant's answer to this monitor's claim
  SourceId from;
};
struct SeenControllerClaim {
  std::string participant;
  bool take_over = false;
};
struct SeenAck {
  bool gains = false;  // else a disturbance ack
};
using RunSample = std::variant<SeenState, SeenReference, SeenSummary, SeenClaimAck, SeenControllerClaim, SeenAck>;

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};

/// The monitor's bookkeeping of one live run: the samples that came before the recorder exists, then the run's
/// recorder and trajectory file. Its lifecycle (filter, samples before START, finished ids) is the run table's.
struct MonitorRun {
  std::string id;
  Phase phase = Phase::starting;
  EarlySamples early;  // until the recorder exists
  bool overflow_logged = false;
  std::optional<msg::EpisodeSummary> summary;
  std::uint64_t gains_acks = 0;
  std::uint64_t disturbance_acks = 0;
  // Recording.
  std::shared_ptr<const Scenario> scenario;
  std::unique_ptr<TrajectoryFile> csv;
  bool csv_failed = false;
  std::unique_ptr<RunRecorder> recorder;
  // Its peers (docs/dds.md, "Lost peers"). The plant: the writer of the plant's answer to this monitor's claim (or,
  // when that never came, of the run's summary); only its states are recorded.
  std::optional<SourceId> plant_source;
  std::string plant;                                         // plant_source in hexadecimal
  std::vector<std::pair<ObservedState, SourceId>> unplaced;  // states that came before the plant was known
  std::uint64_t not_from_plant = 0;  // states of the run written by another participant: never recorded
  std::string controller;            // the participant whose controller claim came first
  std::vector<LostPeer> lost_peers;
  std::uint64_t silences = 0;   // deadlines missed on its state stream
  bool silence_logged = false;  // its first silence was logged
  std::int64_t last_state = -1;
  std::optional<Clock::time_point> plant_gone_at;
  Clock::time_point plant_heard{};  // its plant's last state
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

}  // namespace

struct MonitorNode::Impl {
  MonitorNodeOptions options;
  StatusLine status;

  std::mutex mutex;  // every run, the stop flag and the finish queue: callbacks of different readers may overlap
  RunTable<MonitorRun, RunSample> runs;
  std::vector<std::string> retiring;  // live runs closed during the current call: finished in `runs` at its end
  std::set<std::string> early_overflow_logged;  // runs waiting for START whose dropped samples were logged
  bool stopping = false;
  std::condition_variable housekeeper_wake;
  std::deque<FinishedRun> finish_queue;
  std::condition_variable finish_ready;
  ResultsTable results;  // the finisher's (and, once it is joined, the destructor's)

  std::thread housekeeper;  // flushes CSVs, refreshes the status line, closes runs whose grace expired
  std::thread finisher;     // writes summary.json, plots, runs.csv (slow: gnuplot), outside the lock

  // Each run's claim is an instance of pma/run_claim: unregistered once the run is closed (a writer holds at most
  // 256), on a thread of its own (an unregister waits for acknowledgments, which the callbacks' threads receive).
  net::UnregisterQueue unregisters;

  // Declared last so they are destroyed first: no callback runs once the node is gone.
  std::unique_ptr<net::DdsNode> node;
  std::unique_ptr<net::HealthReporter> health;
  net::Writer<msg::RunClaim>* claim_writer = nullptr;
  double state_deadline_s = 0.0;  // the state stream's deadline, from its reader's QoS

  explicit Impl(MonitorNodeOptions o)
      : options(std::move(o)),
        status(options.status_line && ::isatty(STDERR_FILENO) == 1),
        runs(RunFilter{options.runs, {}}, kRunTableLimits) {
    for (const std::string& id : options.runs) validate_run_folder(id);
    node = std::make_unique<net::DdsNode>(options.domain, "pma-monitor", options.transport);
    health = std::make_unique<net::HealthReporter>(*node, msg::ROLE_MONITOR);
    claim_writer = &node->make_writer(net::topics::kRunClaim);
    node->make_reader(net::topics::kEpisode, [this](const msg::EpisodeControl& e) { on_episode(e); });
    auto& state_reader = node->make_reader_with_origin(
        net::topics::kState, [this](const msg::PlantState& s, const net::SampleOrigin& from) { on_state(s, from); });
    state_reader.on_writer_gone([this](const net::SampleOrigin& from) { on_peer_gone(from, true); });
    state_reader.on_deadline_missed([this](const msg::PlantState& key) { on_silent(key.run_id().to_string()); });
    state_deadline_s = std::chrono::duration<double>(state_reader.deadline()).count();
    // A run's controller claims it: the claim names it, and its claim writer's liveliness is the controller's.
    auto& claim_reader = node->make_reader_with_origin(
        net::topics::kRunClaim, [this](const msg::RunClaim& c, const net::SampleOrigin& from) { on_claim(c, from); });
    claim_reader.on_writer_gone([this](const net::SampleOrigin& from) { on_peer_gone(from, false); });
    node->make_reader(net::topics::kReference, [this](const msg::ReferenceSample& r) { on_reference(r); });
    auto& summary_reader = node->make_reader_with_origin(
        net::topics::kSummary,
        [this](const msg::EpisodeSummary& s, const net::SampleOrigin& from) { on_summary(s, from); });
    node->make_reader_with_origin(
        net::topics::kClaimAck,
        [this](const msg::ClaimAck& a, const net::SampleOrigin& from) { on_claim_ack(a, from); });
    node->make_reader(net::topics::kGainsAck, [this](const msg::GainsAck& a) { on_gains_ack(a); });
    node->make_reader(net::topics::kDisturbanceAck, [this](const msg::DisturbanceAck& a) { on_disturbance_ack(a); });
    // Threads last: nothing below can throw, so a failed construction never leaves a joinable thread behind.
    housekeeper = std::thread([this] { housekeep(); });
    finisher = std::thread([this] { finish_loop(); });
    // In slices: a stop request (SIGTERM) ends the wait at once.
    const auto plant_matched = [&] {
      const auto until = std::chrono::steady_clock::now() + kPlantMatchWait;
      while (state_reader.matches().count() < 1 || summary_reader.matches().count() < 1) {
        if (net::shutdown_requested() || std::chrono::steady_clock::now() >= until) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      return true;
    };
    if (options.ready_after_plant && !plant_matched() && !net::shutdown_requested()) {
      spdlog::warn(
          "monitor: no plant matched within {} s; ready anyway (a run that ends before one matches is not "
          "recorded)",
          kPlantMatchWait.count() / 1000);
    }
    health->serves(RunFilter{options.runs, {}});
    health->report(runtime::ParticipantState::ready, options.runs.size() == 1 ? *options.runs.begin() : "");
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
      for (auto& [id, run] : runs.live()) {
        if (run.phase == Phase::recording && run.recorder->summary_arrived()) run.recorder->close_now();
      }
      retire_closed_locked();
    }
    finish_ready.notify_all();
    finisher.join();
    // The finisher may have left before the runs just closed were queued: every run whose summary arrived gets
    // all its files.
    for (; !finish_queue.empty(); finish_queue.pop_front()) write_outputs_or_log(finish_queue.front());
    health->report(runtime::ParticipantState::stopping);
    unregisters.stop();  // before the writers go
    health.reset();
    node.reset();
    {
      // What is left has no summary: its CSV keeps the rows so far.
      std::lock_guard lock(mutex);
      for (auto& [id, run] : runs.live()) {
        if (run.phase == Phase::recording) run.recorder->close_now();
      }
      retire_closed_locked();
    }
    status.clear();
  }

  // ---- reader callbacks (middleware threads) ----

  /// A sample of run `id`: applied to the live run, held until the run's START while it is unknown, ignored once it
  /// is finished (or skipped). Requires the lock.
  void deliver_locked(const std::string& id, RunSample sample) {
    if (MonitorRun* run = runs.find(id)) {
      apply_locked(*run, std::move(sample));
      retire_closed_locked();
      return;
    }
    if (runs.standing(id) != RunStanding::unknown) return;
    if (runs.hold_early(id, std::move(sample), Clock::now()) || !early_overflow_logged.insert(id).second) return;
    status.log(spdlog::level::warn,
               fmt::format("run {}: no START yet and {} samples held: dropping more", id, runs.limits().early_samples));
  }

  /// A sample of the live `run` (under the lock); one of a closed run is ignored.
  void apply_locked(MonitorRun& run, RunSample sample) {
    if (run.phase == Phase::closed) return;
    std::visit(Overloaded{
                   [&](SeenState& s) { take_or_hold_state_locked(run, std::move(s.state), s.from); },
                   [&](SeenReference& r) { take_reference_locked(run, std::move(r.reference)); },
                   [&](SeenSummary& s) { take_summary_locked(run, s.summary, s.from); },
                   [&](SeenClaimAck& a) { know_plant_locked(run, a.from); },
                   [&](SeenControllerClaim& c) {
                     // A take-over's claim names the controller that serves the run from then on.
                     if (run.controller.empty() || c.take_over) run.controller = std::move(c.participant);
                   },
                   [&](SeenAck& a) { ++(a.gains ? run.gains_acks : run.disturbance_acks); },
               },
               sample);
  }

  /// Runs closed during this call leave the live runs: finished in the table, so that their later samples and a
  /// re-delivered START are ignored. Not from within a recorder's call, which the run owns. Requires the lock.
  void retire_closed_locked() {
    for (const std::string& id : retiring) runs.finish(id);
    retiring.clear();
  }

  void on_episode(const msg::EpisodeControl& e) {
    const std::string id = e.run_id().to_string();
    if (!runs.serves(id)) return;
    if (e.command() == msg::EPISODE_STOP) {
      std::lock_guard lock(mutex);
      const MonitorRun* run = runs.find(id);
      if (!stopping && run != nullptr && run->phase == Phase::recording) {
        status.log(spdlog::level::info, fmt::format("run {}: STOP requested, waiting for the plant's summary", id));
      }
      return;
    }
    {
      std::lock_guard lock(mutex);
      if (stopping) return;
      if (runs.standing(id) != RunStanding::unknown) {
        status.log(spdlog::level::warn,
                   fmt::format("run {}: a second START ignored (the run is already recorded)", id));
        return;
      }
      // Starting (samples keep being buffered in the run while the scenario is built): what came before START is
      // applied to it now.
      MonitorRun fresh;
      fresh.id = id;
      auto started = runs.start(id, std::move(fresh));
      early_overflow_logged.erase(id);
      for (RunSample& sample : started.early) apply_locked(started.run, std::move(sample));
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
        scenario = std::make_shared<const Scenario>(load_start_scenario(e.scenario_json(), id));
      } catch (const std::exception& ex) {
        error = std::string("its scenario is invalid: ") + ex.what();
      }
    }
    std::lock_guard lock(mutex);
    MonitorRun* run = runs.find(id);
    if (stopping || run == nullptr) return;  // a starting run leaves the table only when skipped, here
    if (!error.empty()) {
      skip_locked(*run, error);
    } else {
      start_recording_locked(*run, std::move(scenario), e.mode() == msg::LOOP_LOCKSTEP);
    }
    retire_closed_locked();
  }

  void on_state(const msg::PlantState& s, const net::SampleOrigin& from) {
    const std::string id = s.run_id().to_string();
    if (!runs.serves(id)) return;
    std::lock_guard lock(mutex);
    if (stopping) return;
    deliver_locked(id,
                   SeenState{ObservedState{as_step(s.step()), s.xi(), s.u_applied(), s.d_applied()}, from.source()});
  }

  /// A state of the run: held while its plant is not known, then taken (under the lock).
  void take_or_hold_state_locked(MonitorRun& run, ObservedState observed, const SourceId& from) {
    if (!run.plant_source) {
      if (run.unplaced.size() < EarlySamples::kMaxPerTopic) run.unplaced.emplace_back(std::move(observed), from);
      return;
    }
    take_state_locked(run, std::move(observed), from);
  }

  /// A state of the run, once its plant is known: the plant's is recorded, anyone else's counted (under the lock).
  void take_state_locked(MonitorRun& run, ObservedState observed, const SourceId& from) {
    if (!(from == *run.plant_source)) {
      if (run.not_from_plant++ < kLoggedRejections) {
        status.log(spdlog::level::warn,
                   fmt::format("run {}: state {} rejected: written by {}, not by the run's plant {}{}", run.id,
                               observed.k, from.hex(), run.plant_source->hex(),
                               run.not_from_plant == kLoggedRejections ? " (further ones are only counted)" : ""));
      }
      return;
    }
    run.last_state = std::max(run.last_state, observed.k);
    run.plant_heard = Clock::now();
    if (run.phase == Phase::recording) {
      run.recorder->add_state(std::move(observed));
    } else {
      keep_early_locked(run, run.early.add_state(std::move(observed)));
    }
  }

  /// The run's plant is known (the first answer names it): the states held until now are sorted out.
  void know_plant_locked(MonitorRun& run, const SourceId& plant) {
    if (run.plant_source || run.phase == Phase::closed) return;
    run.plant_source = plant;
    auto unplaced = std::move(run.unplaced);
    run.unplaced.clear();
    for (auto& [state, from] : unplaced) take_state_locked(run, std::move(state), from);
  }

  /// The plant's answer to this monitor's claim of a run: its writer is the run's plant.
  void on_claim_ack(const msg::ClaimAck& a, const net::SampleOrigin& from) {
    const std::string id = a.run_id().to_string();
    if (!runs.serves(id) || a.participant().to_string() != node->guid()) return;
    std::lock_guard lock(mutex);
    if (stopping) return;
    deliver_locked(id, SeenClaimAck{from.source()});
  }

  void on_claim(const msg::RunClaim& c, const net::SampleOrigin& from) {
    const std::string id = c.run_id().to_string();
    if (c.role() != msg::ROLE_CONTROLLER || !runs.serves(id)) return;
    std::lock_guard lock(mutex);
    if (stopping) return;
    deliver_locked(id, SeenControllerClaim{from.participant_text(), c.take_over()});
  }

  /// A writer of states (the plant) or of claims (a controller) is gone: DDS liveliness says that it left, or that
  /// no sign of its life came within the lease. Every run it served whose summary has not come says so; a gone
  /// plant's run is closed at its last state (the plant stays there) and recorded aborted once its summary did not
  /// follow within kGoneGrace (a plant that leaves cleanly has published it: it may still be on its way).
  void on_peer_gone(const net::SampleOrigin& from, bool writes_states) {
    const std::string who = from.participant_text();
    std::lock_guard lock(mutex);
    if (stopping) return;
    for (auto& [id, run] : runs.live()) {
      if (run.phase != Phase::recording || run.summary) continue;
      // Gone before its answer to this monitor's claim came: the writer of the run's states is the plant (no one
      // else answered), so its states are the record.
      if (writes_states && !run.plant_source &&
          std::any_of(run.unplaced.begin(), run.unplaced.end(),
                      [&](const auto& held) { return held.second == from.source(); })) {
        know_plant_locked(run, from.source());
      }
      const bool plant = writes_states && run.plant_source == from.source();
      if (!plant && (writes_states || run.controller != who)) continue;
      run.lost_peers.push_back(LostPeer{plant ? "plant" : "controller", who, run.last_state});
      if (plant) run.plant_gone_at = Clock::now();
      status.log(spdlog::level::warn,
                 fmt::format("run {}: its {} {} {} after state {}", id, plant ? "plant" : "controller", who,
                             runtime::kPeerGone, run.last_state));
    }
  }

  /// A gone plant's run whose summary did not follow (under the lock).
  void close_if_plant_gone_locked(MonitorRun& run, Clock::time_point now) {
    if (!run.plant_gone_at || run.summary || now - *run.plant_gone_at < kGoneGrace) return;
    if (run.plant_heard > *run.plant_gone_at) {
      // It wrote again after the report (Fast DDS 2.9.1 was seen to name a live writer in a liveliness change).
      status.log(spdlog::level::warn,
                 fmt::format("run {}: its plant {} was reported gone but wrote state {} since: not gone", run.id,
                             run.plant_source->hex(), run.last_state));
      run.plant_gone_at.reset();
      if (!run.lost_peers.empty() && run.lost_peers.back().role == "plant") run.lost_peers.pop_back();
      return;
    }
    status.log(spdlog::level::err,
               fmt::format("run {}: no summary from its gone plant: the record ends at state {}, aborted", run.id,
                           run.last_state));
    run.recorder->close_plant_lost();
  }

  /// A recording run whose plant wrote no state within the stream's deadline: counted, the first one logged (a
  /// lockstep run paced below one step per deadline would otherwise log every step).
  void on_silent(const std::string& id) {
    if (!runs.serves(id)) return;
    std::lock_guard lock(mutex);
    MonitorRun* live = runs.find(id);
    if (stopping || live == nullptr) return;
    MonitorRun& run = *live;
    if (run.phase != Phase::recording || run.summary) return;
    ++run.silences;
    if (run.silence_logged) return;
    run.silence_logged = true;
    status.log(spdlog::level::warn,
               fmt::format("run {}: no state for over {} s after state {} (its plant is alive, but silent; further "
                           "silences are only counted)",
                           id, state_deadline_s, run.last_state));
  }

  void on_reference(const msg::ReferenceSample& r) {
    const std::string id = r.run_id().to_string();
    if (!runs.serves(id)) return;
    std::lock_guard lock(mutex);
    if (stopping) return;
    deliver_locked(id, SeenReference{ObservedReference{as_step(r.step()), r.xi_ref()}});
  }

  void take_reference_locked(MonitorRun& run, ObservedReference observed) {
    if (run.phase == Phase::recording) {
      run.recorder->add_reference(std::move(observed));
    } else {
      keep_early_locked(run, run.early.add_reference(std::move(observed)));
    }
  }

  void on_summary(const msg::EpisodeSummary& s, const net::SampleOrigin& from) {
    const std::string id = s.run_id().to_string();
    if (!runs.serves(id)) return;
    std::lock_guard lock(mutex);
    if (stopping) return;
    deliver_locked(id, SeenSummary{s, from.source()});
  }

  void take_summary_locked(MonitorRun& run, const msg::EpisodeSummary& s, const SourceId& from) {
    if (run.summary) return;
    know_plant_locked(run, from);  // no answer to the claim came (a run that ended before it)
    run.summary = s;
    if (run.phase == Phase::recording) run.recorder->add_summary(as_step(s.steps()));
  }

  void on_gains_ack(const msg::GainsAck& a) {
    const std::string id = a.run_id().to_string();
    if (!runs.serves(id)) return;
    if (a.accepted()) {
      status.log(spdlog::level::info, fmt::format("run {}: gains request {} accepted, applies from step {}", id,
                                                  a.request_id(), a.applied_from_step()));
      if (options.live) options.live->gains_applied(id, a.applied_from_step());
    } else {
      status.log(spdlog::level::warn,
                 fmt::format("run {}: gains request {} refused: {}", id, a.request_id(), a.reason().to_string()));
    }
    std::lock_guard lock(mutex);
    if (stopping) return;
    deliver_locked(id, SeenAck{true});
  }

  void on_disturbance_ack(const msg::DisturbanceAck& a) {
    const std::string id = a.run_id().to_string();
    if (!runs.serves(id)) return;
    if (a.accepted()) {
      status.log(spdlog::level::info, fmt::format("run {}: disturbance {} accepted", id, a.injection_id()));
    } else {
      status.log(spdlog::level::warn,
                 fmt::format("run {}: disturbance {} rejected: {}", id, a.injection_id(), a.reason().to_string()));
    }
    std::lock_guard lock(mutex);
    if (stopping) return;
    deliver_locked(id, SeenAck{false});
  }

  // ---- run life cycle (all with the lock held) ----

  void keep_early_locked(MonitorRun& run, bool kept) {
    if (kept || run.overflow_logged) return;
    status.log(spdlog::level::warn, fmt::format("run {}: no START yet and {} samples buffered: dropping more", run.id,
                                                EarlySamples::kMaxPerTopic));
    run.overflow_logged = true;
  }

  void skip_locked(MonitorRun& run, const std::string& why) {
    status.log(spdlog::level::err, fmt::format("run {}: skipped: {}", run.id, why));
    run.phase = Phase::closed;
    run.early = {};
    retiring.push_back(run.id);
    health->report(runtime::ParticipantState::failed, run.id, net::bounded("monitor: " + why, 256));
  }

  /// The recorder's events for `run`, which owns the recorder (and outlives its calls: a closed run leaves the
  /// table only once they returned, retire_closed_locked). They are called with the lock held.
  RunRecorderEvents events_for(MonitorRun& run) {
    MonitorRun* r = &run;
    RunRecorderEvents events;
    events.on_row = [this, r](const RecordedRow& row) {
      r->csv->write(row);
      if (options.live) options.live->add_row(r->id, row.k, row.xi, row.reference, row.d);
    };
    events.on_rejected = [this, r](const RejectedSample& s) {
      const std::uint64_t count = r->recorder->rejected_samples();
      if (count > kLoggedRejections) return;
      status.log(spdlog::level::warn,
                 fmt::format("run {}: {} {} rejected: {}{}", r->id, to_string(s.kind), s.k, s.reason,
                             count == kLoggedRejections ? " (further rejections are only counted)" : ""));
    };
    events.on_closed = [this, r](const RunClosed& closed) { finish_locked(*r, closed); };
    return events;
  }

  void start_recording_locked(MonitorRun& run, std::shared_ptr<const Scenario> scenario, bool lockstep) {
    const Scenario& s = *scenario;
    const std::filesystem::path dir = options.out / run.id;
    try {
      run.csv = std::make_unique<TrajectoryFile>(dir, s.dim(), s.h);
    } catch (const std::exception& ex) {
      return skip_locked(run, ex.what());
    }
    RunRecorderSetup setup;
    setup.dim = s.dim();
    setup.h = s.h;
    setup.steps = s.steps;
    setup.target = s.target;
    // Lockstep: xi*_k is not published per step; it is the resolved scenario's, like the plant's and controller's.
    if (lockstep) setup.reference = s.reference_samples;
    setup.summary_grace = options.summary_grace;
    try {
      run.recorder = std::make_unique<RunRecorder>(std::move(setup), events_for(run));
    } catch (const std::exception& ex) {
      (void)run.csv->close();
      run.csv.reset();
      return skip_locked(run, ex.what());
    }
    if (options.live) {
      options.live->start({run.id, lockstep ? "lockstep" : "realtime", s.name, s.dim(), s.h, s.steps,
                           std::vector<double>(s.target.data(), s.target.data() + s.target.size())});
    }
    run.scenario = std::move(scenario);
    run.phase = Phase::recording;
    health->report(runtime::ParticipantState::running, run.id);
    // The plant begins a run whose START requires a monitor only once one claimed it (docs/dds.md).
    claim_writer->write(net::run_claim(run.id, msg::ROLE_MONITOR, node->guid(), ::getpid()));
    if (!status.live()) {
      status.log(spdlog::level::info,
                 fmt::format("run {}: recording scenario {} ({} controller, {} steps, d = {}) into {}", run.id, s.name,
                             controller_type(s.controller), s.steps, s.dim(), dir.string()));
    }
    // What arrived before START is validated now that the dimension is known; a summary that overtook START has
    // its grace start now. Either may close the run.
    run.early.replay_into(*run.recorder);
    if (run.summary) run.recorder->add_summary(as_step(run.summary->steps()));
  }

  /// The recorder closed the run: closes its CSV and, if its summary arrived, hands it to the finisher thread.
  void finish_locked(MonitorRun& run, const RunClosed& closed) {
    const std::filesystem::path csv_path = run.csv->path();
    if (!run.csv->close() && !run.csv_failed) {
      status.log(spdlog::level::err, fmt::format("run {}: writing {} failed", run.id, csv_path.string()));
    }
    run.csv.reset();
    run.phase = Phase::closed;
    retiring.push_back(run.id);
    unregisters.post([this, id = run.id] {
      msg::RunClaim key;
      key.run_id(id);
      key.participant(node->guid());
      claim_writer->unregister(key);
    });
    const bool plant_lost = closed.end == RunEnd::plant_lost;
    if (plant_lost) {
      // No summary will come: the monitor's account stands in for the plant's.
      msg::EpisodeSummary account;
      account.run_id(run.id);
      account.status(msg::RUN_ABORTED);
      account.steps(static_cast<std::uint64_t>(std::max<std::int64_t>(closed.last_row, 0)));
      account.ise(closed.metrics.ise);
      account.message(net::bounded("aborted after step " + std::to_string(std::max<std::int64_t>(closed.last_row, 0)) +
                                       ": its plant " + run.plant_source->hex() + " " +
                                       std::string(runtime::kPeerGone) +
                                       " and sent no summary; the monitor ended the record at its last state",
                                   256));
      run.summary = account;
    }
    if (!run.summary) {
      if (options.live)
        options.live->finish(run.id, {.status = "no summary",
                                      .steps = closed.last_row,
                                      .ise = closed.metrics.ise,
                                      .faults = faults_of(run, closed.rejected_samples)});
      std::filesystem::path kept = csv_path.parent_path();
      try {
        kept = place_record(kept, run.id, false);
      } catch (const std::exception& ex) {
        status.log(spdlog::level::err, fmt::format("run {}: {}", run.id, ex.what()));
      }
      status.log(spdlog::level::warn,
                 fmt::format("run {}: no summary arrived before shutdown: {} keeps {} rows (the last of step {}), no "
                             "summary.json",
                             run.id, (kept / "trajectory.csv").string(), closed.rows, closed.last_row));
      run.scenario.reset();
      return;
    }
    const std::int64_t reported = as_step(run.summary->steps());
    if (!closed.complete()) {
      std::string missing;
      if (!closed.missing_states.empty()) missing += "states " + describe_steps(closed.missing_states);
      if (!closed.missing_references.empty()) {
        missing +=
            (missing.empty() ? "" : "; ") + std::string("references ") + describe_steps(closed.missing_references);
      }
      status.log(spdlog::level::warn,
                 fmt::format("run {}: record incomplete: trajectory.csv lacks {} of the {} rows the plant's {} run "
                             "has (rows {}): samples were lost or never published ({}{})",
                             run.id, closed.missing_rows.size(), closed.last_step + 1,
                             net::to_string(run.summary->status()), describe_steps(closed.missing_rows),
                             to_string(closed.end), missing.empty() ? "" : "; missing " + missing));
    }
    FinishedRun job;
    job.id = run.id;
    job.scenario = std::move(run.scenario);
    job.dir = csv_path.parent_path();
    job.plant = *run.summary;
    job.metrics = closed.metrics;
    job.rows = closed.rows;
    job.last_row = closed.last_row;
    job.missing_rows = closed.missing_rows;
    job.gains_acks = run.gains_acks;
    job.disturbance_acks = run.disturbance_acks;
    job.rejected_samples = closed.rejected_samples;
    job.lost_peers = run.lost_peers;
    job.silences = run.silences;
    job.states_not_from_plant = run.not_from_plant;
    job.plant_lost = plant_lost;
    if (options.live) {
      const msg::LoopStatistics& loop = run.summary->loop();
      options.live->finish(run.id,
                           {.status = std::string(net::to_string(run.summary->status())) +
                                      (closed.complete() ? "" : " (record incomplete)"),
                            .steps = reported,
                            .ise = closed.metrics.ise,
                            .faults = faults_of(run, closed.rejected_samples) + run.summary->controller_faults(),
                            .late_commands = loop.late_commands(),
                            .missing_commands = loop.missing_commands(),
                            .period_p50_us = loop.period_p50_us(),
                            .period_p99_us = loop.period_p99_us()});
    }
    finish_queue.push_back(std::move(job));
    finish_ready.notify_one();
  }

  /// What the web view counts as a run's faults so far: rejected samples, states not from its plant, lost peers.
  static std::uint64_t faults_of(const MonitorRun& run, std::uint64_t rejected_samples) {
    return rejected_samples + run.not_from_plant + run.lost_peers.size();
  }

  void flush_locked(MonitorRun& run) {
    if (run.csv->flush() || run.csv_failed) return;
    run.csv_failed = true;
    status.log(spdlog::level::err,
               fmt::format("run {}: writing {} failed (disk full?)", run.id, run.csv->path().string()));
  }

  // ---- threads ----

  void housekeep() {
    std::unique_lock lock(mutex);
    while (!stopping) {
      housekeeper_wake.wait_for(lock, kFlushPeriod, [this] { return stopping; });
      if (stopping) break;
      const auto now = Clock::now();
      std::vector<RunProgress> progress;
      for (const std::string& id : runs.expire_early(now - kPendingLifetime)) {
        spdlog::debug("run {}: samples without a START dropped", id);
      }
      std::erase_if(early_overflow_logged, [this](const std::string& id) { return runs.early_count(id) == 0; });
      for (auto& [id, run] : runs.live()) {
        if (run.phase == Phase::recording) {
          flush_locked(run);
          run.recorder->check_grace();
          close_if_plant_gone_locked(run, now);
          if (options.live && run.phase == Phase::recording)
            options.live->set_faults(run.id, faults_of(run, run.recorder->rejected_samples()));
          if (run.phase == Phase::recording && status.live()) {
            progress.push_back({run.id, run.recorder->rows(), run.recorder->steps(), run.recorder->metrics().ise});
          }
        }
      }
      retire_closed_locked();
      lock.unlock();
      status.show(progress);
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
      std::error_code ec;
      if (std::filesystem::exists(job.dir, ec)) {
        try {
          place_record(job.dir, job.id, false);
        } catch (const std::exception&) {
        }
      }
      status.log(spdlog::level::err, fmt::format("run {}: output not written: {}", job.id, ex.what()));
      health->report(runtime::ParticipantState::failed, job.id, net::bounded(ex.what(), 256));
    }
  }

  /// summary.json, the plots, the runs.csv line and the table row; then health "done".
  void write_outputs(const FinishedRun& job) {
    const std::string plant_status(net::to_string(job.plant.status()));
    if (!job.plant_lost && !job.ise_matches_plant()) {
      status.log(spdlog::level::err,
                 fmt::format("run {}: the ISE computed from the observed samples ({:.17g}, {} samples) differs from "
                             "the plant's ({:.17g})",
                             job.id, job.metrics.ise, job.metrics.samples, job.plant.ise()));
    }
    write_run_summary(job);
    if (options.plots && job.rows > 0) {
      try {
        write_run_plots(job);
      } catch (const std::exception& ex) {
        status.log(spdlog::level::err, fmt::format("run {}: plots not written: {}", job.id, ex.what()));
      }
    }
    const std::filesystem::path placed = place_run_files(job);
    const std::filesystem::path runs_csv = options.out / "runs.csv";
    if (!append_runs_csv(runs_csv, job)) {
      status.log(spdlog::level::err, fmt::format("run {}: appending to {} failed", job.id, runs_csv.string()));
    }
    const Metrics& m = job.metrics;
    status.print_finished(fmt::format("{}: step {}/{}  ISE {:.4e}  {}{} -> {}", job.id,
                                      std::max<std::int64_t>(job.last_row, 0), job.scenario->steps, m.ise, plant_status,
                                      job.record_complete() ? "" : " (record incomplete)", placed.string()),
                          fmt::format("run {}: {} after {} steps, ISE {:.6e}; wrote {}", job.id, plant_status,
                                      job.plant.steps(), m.ise, placed.string()),
                          results.next(job));
    health->report(runtime::ParticipantState::done, job.id, plant_status);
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
