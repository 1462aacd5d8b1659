#include "controller/node/controller_node.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>
#include <thread>

#include "controller/core/pma.hpp"
#include "idl/pmaPubSubTypes.h"
#include "runtime/peer_gone.hpp"
#include "runtime/run_table.hpp"
#include "runtime/sample_check.hpp"
#include "runtime/state_intake.hpp"
#include "scenario/gains_check.hpp"
#include "scenario/scenario.hpp"
#include "transport/health.hpp"
#include "transport/messages.hpp"

namespace pma {
namespace {

struct PendingGains {
  std::int64_t from_step;
  std::vector<PmaGains> gains;
  std::uint32_t request_id;
};

struct ControllerRun {
  Scenario scenario;
  std::unique_ptr<Controller> controller;
  std::int64_t next_step = 0;
  std::map<std::int64_t, std::vector<double>> references;
  std::map<std::int64_t, std::vector<double>> states;
  std::vector<PendingGains> pending;  // accepted, waiting for their step
  std::vector<double> u;
  msg::Command command;
  std::uint64_t token = 0;                     // of this controller's claim: carried in every command
  bool granted = false;                        // the plant took the claim: answer from next_step on
  bool local_reference = false;                // lockstep: xi*_k from the scenario, not from pma/reference
  std::set<std::uint32_t> acked_requests;      // each ack is an instance of pma/gains_ack, unregistered at the end
  std::optional<runtime::StateIntake> intake;  // states from the run's plant only; the run's bad-input record
  bool silence_logged = false;                 // a deadline missed on its states was logged
  std::chrono::steady_clock::time_point plant_heard{};                        // the plant's last state answered
  [[nodiscard]] bool complete() const { return next_step > scenario.steps; }  // every state 0..N answered
};

/// A state or reference of a served run whose START has not been processed yet: readers run on separate threads,
/// so a state can overtake its START. Held (bounded) and answered once START arrives.
struct EarlySample {
  std::int64_t step;
  std::vector<double> values;
  bool is_reference;
  SourceId from;  // a state's writer
};

/// Asks for the participant's scheduling before it starts any thread, and says what it got.
LoopSchedulingOutcome schedule_participant(const LoopScheduling& wanted) {
  LoopSchedulingOutcome got = apply_loop_scheduling(wanted);
  if (const std::string warning = got.warning(); !warning.empty()) {
    spdlog::warn("controller: {}", warning);
  } else if (wanted.rt_priority > 0 || wanted.cpu >= 0) {
    spdlog::info("controller: loop threads under {}", got.describe());
  }
  return got;
}

}  // namespace

struct ControllerNode::Impl {
  ControllerNodeOptions options;
  const std::string scheduling;  // what this participant's threads run under; asked for before the DDS node's
  net::DdsNode node;
  net::Writer<msg::Command>& command_writer;
  net::Writer<msg::GainsAck>& ack_writer;
  net::Writer<msg::RunClaim>& claim_writer;
  const std::string participant;  // this participant's GUID prefix: names its claims
  net::HealthReporter health;
  std::mutex mutex;  // one lock for every run: callbacks of different readers may run concurrently
  // Live runs, the samples of runs not started yet, the finished ones (their START, states and summaries are
  // ignored).
  RunTable<ControllerRun, EarlySample> runs;
  FinishedRuns unknown_logged{kRememberedRuns};        // unknown runs whose states were logged
  StrayAcks<msg::GainsAck> stray_acks{kMaxStrayAcks};  // acks for runs not live here, the oldest unregistered first
  // Unregisters wait for acknowledgments that arrive on the middleware's receive threads, where the callbacks run:
  // they run on a thread of their own. While a run's command instance waits to be unregistered, no command is
  // written (the writer must be quiet for a moment, see net::Writer::unregister): states wait in their runs.
  int commands_held = 0;
  net::UnregisterQueue unregisters;
  static constexpr std::size_t kMaxEarlyRuns = 64;
  static constexpr std::size_t kMaxEarlySamples = 2 * 4096;  // a run's states and references (stream depth each)
  static constexpr std::size_t kRememberedRuns = 4096;
  static constexpr std::size_t kMaxStrayAcks = 64;

  std::mt19937_64 tokens{std::random_device{}()};
  double state_deadline_s = 0.0;                // the state stream's deadline, from its reader's QoS
  std::chrono::milliseconds plant_lease{2000};  // the liveliness lease of the claim acks' writers, from the QoS

  /// A take-over's progress (options.take_over), under `mutex`; serve() waits for `ended`.
  struct TakeOver {
    std::chrono::steady_clock::time_point since = std::chrono::steady_clock::now();  // the wait in progress began
    bool started = false;  // its START arrived and the claim went out
    bool granted = false;
    std::optional<std::string> failure;
    std::atomic<bool> ended{false};
  } take_over;

  explicit Impl(ControllerNodeOptions o)
      : options(std::move(o)),
        scheduling(schedule_participant(options.scheduling).describe()),
        node(options.domain, "pma-controller", options.transport, options.partition),
        command_writer(node.make_writer(net::topics::kCommand)),
        ack_writer(node.make_writer(net::topics::kGainsAck)),
        claim_writer(node.make_writer(net::topics::kRunClaim)),
        participant(node.guid()),
        health(node, msg::ROLE_CONTROLLER),
        runs(RunFilter{options.runs, options.run_prefixes},
             RunTableLimits{
                 .finished = kRememberedRuns, .early_runs = kMaxEarlyRuns, .early_samples = kMaxEarlySamples}) {
    node.make_reader(net::topics::kEpisode, [this](const msg::EpisodeControl& e) { on_episode(e); });
    node.make_reader(net::topics::kReference, [this](const msg::ReferenceSample& r) {
      on_sample(r.run_id().to_string(), static_cast<std::int64_t>(r.step()), r.xi_ref(), true);
    });
    auto& states = node.make_reader_with_origin(
        net::topics::kState, [this](const msg::PlantState& s, const net::SampleOrigin& from) {
          on_sample(s.run_id().to_string(), static_cast<std::int64_t>(s.step()), s.xi(), false, from.source());
        });
    state_deadline_s = std::chrono::duration<double>(states.deadline()).count();
    states.on_deadline_missed([this](const msg::PlantState& key) { on_silent(key.run_id().to_string()); });
    node.make_reader(net::topics::kGains, [this](const msg::GainsUpdate& g) { on_gains(g); });
    auto& acks = node.make_reader_with_origin(
        net::topics::kClaimAck,
        [this](const msg::ClaimAck& a, const net::SampleOrigin& from) { on_claim_ack(a, from.source()); });
    // The plant that granted a claim writes claim acks: that writer's liveliness is the plant's.
    plant_lease = std::chrono::duration_cast<std::chrono::milliseconds>(acks.lease());
    acks.on_writer_gone([this](const net::SampleOrigin& from) { on_plant_gone(from.source()); });
    // The plant's summary ends a run it finished early (failed, stopped, diverged) or whose last state never came.
    node.make_reader(net::topics::kSummary, [this](const msg::EpisodeSummary& s) {
      const std::string id = s.run_id().to_string();
      if (!serves(id)) return;
      std::lock_guard lock(mutex);
      if (taking_over(id) && !take_over.granted) {
        end_take_over("run '" + id + "' has ended (" + std::string(net::to_string(s.status())) + ")");
      }
      end_run(id);
    });
    health.serves(RunFilter{options.runs, options.run_prefixes});
    health.report(runtime::ParticipantState::ready, options.runs.size() == 1 ? *options.runs.begin() : "");
  }

  ~Impl() {
    node.close_callbacks();  // none may run while the members below go away
    unregisters.stop();      // the job in progress may still write commands: the writers are alive
  }

  bool serves(const std::string& id) const { return runs.serves(id); }  // the filter never changes: no lock
  bool taking_over(const std::string& id) const { return !options.take_over.empty() && id == options.take_over; }

  /// The take-over is over (under `mutex`): refused or timed out with `failure`, else its run ended.
  void end_take_over(std::optional<std::string> failure = std::nullopt) {
    if (take_over.ended.load()) return;
    if (failure) spdlog::error("take-over of run {} refused: {}", options.take_over, *failure);
    take_over.failure = std::move(failure);
    take_over.ended.store(true);
  }

  /// A take-over that waited too long (called by serve(), under `mutex`).
  void check_take_over(std::chrono::steady_clock::time_point now) {
    if (take_over.ended.load() || take_over.granted || now - take_over.since < options.take_over_timeout) return;
    const std::string ms = std::to_string(options.take_over_timeout.count()) + " ms";
    end_take_over(take_over.started
                      ? "no plant answered the take-over claim within " + ms
                      : "no live run '" + options.take_over + "' on the domain (no START of it within " + ms + ")");
    end_run(options.take_over);
  }

  /// Ends a run (under `mutex`): unregisters its instances, after everything it wrote (the plant got every
  /// command), frees its state and remembers its id. Also for a run not live here (its summary came first), so
  /// that a START delivered later does not start a run that nobody will step.
  void end_run(const std::string& id) {
    std::optional<ControllerRun> ended = runs.finish(id);
    if (taking_over(id)) end_take_over(take_over.failure);
    if (!ended) return;
    const std::string record = ended->intake->record();
    spdlog::info("run {}: ended here; {}", id, record);
    ++commands_held;
    unregisters.post([this, id, acked = std::move(ended->acked_requests)] {
      msg::Command command_key;
      command_key.run_id(id);
      command_writer.unregister(command_key);
      msg::RunClaim claim_key;
      claim_key.run_id(id);
      claim_key.participant(participant);
      claim_writer.unregister(claim_key);
      for (const std::uint32_t request : acked) {  // rare, and written by a callback: never held off
        msg::GainsAck ack_key;
        ack_key.run_id(id);
        ack_key.request_id(request);
        ack_writer.unregister(ack_key);
      }
      std::lock_guard lock(mutex);
      if (--commands_held == 0) answer_held();
    });
    health.report(runtime::ParticipantState::done, id, record);  // the run's bad-input record (docs/dds.md)
  }

  /// Answers what arrived while commands were held (under `mutex`).
  void answer_held() {
    std::vector<std::string> complete;
    for (auto& [id, run] : runs.live()) {
      answer_ready(id, run);
      if (run.complete()) complete.push_back(id);
    }
    for (const std::string& id : complete) end_run(id);
  }

  void on_episode(const msg::EpisodeControl& e) {
    const std::string id = e.run_id().to_string();
    if (!serves(id)) return;
    std::lock_guard lock(mutex);
    if (e.command() == msg::EPISODE_STOP) {
      if (taking_over(id) && !take_over.granted) end_take_over("run '" + id + "' has ended (STOP)");
      if (runs.standing(id) == RunStanding::live) {
        end_run(id);
      } else {
        runs.drop_early(id);
      }
      return;
    }
    if (runs.standing(id) != RunStanding::unknown) return;  // being served, or a re-delivered START
    if (taking_over(id) && e.mode() == msg::LOOP_LOCKSTEP) {
      end_take_over("run '" + id + "' is a lockstep run: only a real-time run can be taken over");
      runs.finish(id);
      return;
    }
    try {
      ControllerRun run;
      run.scenario = load_start_scenario(e.scenario_json(), id);
      run.controller = make_controller(run.scenario);
      run.u.assign(run.scenario.dim(), 0.0);
      run.intake.emplace(run.scenario.dim());
      run.local_reference = e.mode() == msg::LOOP_LOCKSTEP;
      run.command.run_id(id);
      do {
        run.token = tokens();
      } while (run.token == 0);
      run.command.claim_token(run.token);
      spdlog::info("run {}: {} controller, d = {}", id, run.controller->name(), run.scenario.dim());
      // The plant takes commands only from the claim it took: the claim goes out once the law exists.
      if (!claim_writer.write(net::run_claim(id, msg::ROLE_CONTROLLER, participant, ::getpid(), run.token,
                                             taking_over(id), scheduling))) {
        spdlog::error("run {}: claim not written", id);
      }
      if (taking_over(id)) {
        take_over.started = true;
        take_over.since = std::chrono::steady_clock::now();
      }
      auto started = runs.start(id, std::move(run));
      health.report(runtime::ParticipantState::running, id);
      for (const EarlySample& sample : started.early) {
        accept(id, started.run, sample.step, sample.values, sample.is_reference, sample.from);
      }
      if (started.run.complete()) end_run(id);
    } catch (const std::exception& ex) {
      spdlog::error("run {}: cannot build the controller: {}", id, ex.what());
      health.report(runtime::ParticipantState::failed, id, ex.what());
      if (taking_over(id)) end_take_over(std::string("cannot build the controller: ") + ex.what());
    }
  }

  /// A plant is gone (DDS liveliness: it left, or no sign of its life came within the lease): its runs end here,
  /// since no state of theirs will come. The plant's side (its safe state, its summary) is the plant's; this controller
  /// stops waiting.
  void on_plant_gone(const SourceId& plant) {
    std::lock_guard lock(mutex);
    std::vector<std::string> lost;
    const auto now = std::chrono::steady_clock::now();
    for (auto& [id, run] : runs.live()) {
      if (!run.intake || !run.intake->is_plant(plant)) continue;
      // A dead plant's lease lapses at least half a lease after its last state (docs/dds.md, "Lost peers").
      if (now - run.plant_heard < plant_lease / 2) {
        spdlog::warn(
            "run {}: its plant {} was reported gone, but a state of it came within half its liveliness "
            "lease: ignored",
            id, plant.hex());
        continue;
      }
      lost.push_back(id);
    }
    for (const std::string& id : lost) {
      spdlog::error("run {}: its plant {} {} after state {}; the run ends here", id, plant.hex(), runtime::kPeerGone,
                    runs.find(id)->next_step - 1);
      end_run(id);
    }
  }

  /// A live run whose plant wrote no state within the stream deadline (docs/dds.md, "Lost peers"): logged once.
  void on_silent(const std::string& id) {
    if (!serves(id)) return;
    std::lock_guard lock(mutex);
    ControllerRun* run = runs.find(id);
    if (run == nullptr || !run->granted || run->silence_logged) return;
    run->silence_logged = true;
    spdlog::warn("run {}: no state from its plant for over {} s after state {} (the plant is alive, but silent)", id,
                 state_deadline_s, run->next_step - 1);
  }

  /// The plant's answer to a claim of this participant: answer from its step on, or stop serving the run. Its
  /// writer is the run's plant: the only participant whose states are answered.
  void on_claim_ack(const msg::ClaimAck& a, const SourceId& plant) {
    const std::string id = a.run_id().to_string();
    if (!serves(id) || a.participant().to_string() != participant) return;
    std::lock_guard lock(mutex);
    ControllerRun* run = runs.find(id);
    if (run == nullptr || run->token != a.token()) return;  // an ack of an earlier claim
    if (!a.accepted()) {
      spdlog::warn("run {}: no longer served here: {}", id, a.reason().to_string());
      if (taking_over(id) && !take_over.granted) end_take_over(a.reason().to_string());
      end_run(id);
      return;
    }
    if (run->granted) return;
    run->granted = true;
    run->intake->know_plant(plant);
    const std::int64_t from = std::max<std::int64_t>(a.from_step(), 0);
    if (taking_over(id)) {
      take_over.granted = true;
      spdlog::info("run {}: taken over at step {}; the {} law starts fresh there (its internal state from zero)", id,
                   from, run->controller->name());
    }
    // States before the handover were answered by the previous controller.
    run->next_step = std::max(run->next_step, from);
    run->states.erase(run->states.begin(), run->states.lower_bound(run->next_step));
    run->references.erase(run->references.begin(), run->references.lower_bound(run->next_step));
    // The states that came before this ack: the plant's are answered, the others counted.
    std::vector<std::string> first_rejections;
    for (const runtime::HeldState& held : run->intake->take_held(first_rejections)) {
      store(*run, held.step, held.xi, false);
    }
    for (const std::string& why : first_rejections) warn_rejected(id, why);
    answer_ready(id, *run);
    if (run->complete()) end_run(id);
  }

  void on_sample(const std::string& id, std::int64_t step, const std::vector<double>& values, bool is_reference,
                 const SourceId& from = {}) {
    if (!serves(id)) return;
    std::lock_guard lock(mutex);
    ControllerRun* run = runs.find(id);
    if (run == nullptr) {
      // Held unless the run has finished here (a late sample), or beyond the table's bounds.
      if (runs.standing(id) != RunStanding::unknown) return;
      runs.hold_early(id, EarlySample{step, values, is_reference, from});
      // A run whose START never came is a stray writer's: counted in the runs live meanwhile, as the plant counts
      // commands of unknown runs (its START may also be on its way: then it is answered once it comes).
      if (!is_reference) count_unknown_run_state(id, step, from);
      return;
    }
    accept(id, *run, step, values, is_reference, from);
    // The last state answered: the plant needs nothing more from this run.
    if (run->complete()) end_run(id);
  }

  void accept(const std::string& id, ControllerRun& run, std::int64_t step, const std::vector<double>& values,
              bool is_reference, const SourceId& from) {
    if (!is_reference) {
      // No command from a state the run's plant did not publish: the plant times out or holds (docs/dds.md).
      const runtime::StateAdmission a = run.intake->admit(step, values, from);
      if (a.verdict == runtime::StateVerdict::rejected && a.first_of_kind) warn_rejected(id, a.reason);
      if (a.verdict != runtime::StateVerdict::accepted) return;
      run.plant_heard = std::chrono::steady_clock::now();
    }
    if (is_reference) {
      const std::string bad = check_sample(values, run.scenario.dim(), "reference");
      if (!bad.empty()) {
        spdlog::warn("run {}: sample {} rejected: {}", id, step, bad);
        return;
      }
    }
    store(run, step, values, is_reference);
    answer_ready(id, run);
  }

  /// Keeps a sample that passed every check until its step is answered.
  static void store(ControllerRun& run, std::int64_t step, const std::vector<double>& values, bool is_reference) {
    if (step < run.next_step) return;  // a duplicate (late-joiner history): already answered
    (is_reference ? run.references : run.states)[step] = values;
    if (!is_reference && run.local_reference && step <= run.scenario.steps) {
      const auto col = run.scenario.reference_samples.col(step);
      run.references.try_emplace(step, std::vector<double>(col.data(), col.data() + col.size()));
    }
  }

  void warn_rejected(const std::string& id, const std::string& why) {
    spdlog::warn("run {}: {}; further states rejected for this reason are only counted", id, why);
  }

  /// A state of a run served here whose START did not come (under `mutex`).
  void count_unknown_run_state(const std::string& id, std::int64_t step, const SourceId& from) {
    if (!unknown_logged.contains(id)) {
      unknown_logged.insert(id);
      spdlog::warn(
          "state for unknown run '{}' (step {}, from participant {}) not answered; counted in the live runs' "
          "records, further ones of this run only counted",
          id, step, from.hex());
    }
    for (auto& [live_id, run] : runs.live()) run.intake->count_unknown_run();
  }

  // Answers every step whose state and reference both arrived, in order.
  void answer_ready(const std::string& id, ControllerRun& run) {
    while (commands_held == 0 && run.granted) {
      const auto s = run.states.find(run.next_step);
      const auto r = run.references.find(run.next_step);
      if (s == run.states.end() || r == run.references.end()) return;
      apply_due_gains(id, run);
      const auto start = std::chrono::steady_clock::now();
      const UpdateStatus status = run.controller->update(run.next_step, r->second, s->second, run.u);
      const double exec_us =
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
      if (status == UpdateStatus::held_non_finite) {
        spdlog::warn("run {}: non-finite command at step {}: holding the last finite value", id, run.next_step);
      }
      run.command.step(static_cast<std::uint64_t>(run.next_step));
      run.command.u(run.u);
      run.command.exec_time_us(exec_us);
      run.command.held_non_finite(status == UpdateStatus::held_non_finite);
      if (!command_writer.write(run.command)) spdlog::error("run {}: command {} not written", id, run.next_step);
      run.states.erase(s);
      run.references.erase(r);
      ++run.next_step;
    }
  }

  void apply_due_gains(const std::string& id, ControllerRun& run) {
    auto* pma = dynamic_cast<PmaController*>(run.controller.get());
    for (auto it = run.pending.begin(); it != run.pending.end();) {
      if (it->from_step > run.next_step) {
        ++it;
        continue;
      }
      pma->set_gains(it->gains);  // validated when accepted
      spdlog::info("run {}: gains of request {} applied at step {}", id, it->request_id, run.next_step);
      it = run.pending.erase(it);
    }
  }

  void on_gains(const msg::GainsUpdate& g) {
    const std::string id = g.run_id().to_string();
    if (!serves(id)) return;
    std::lock_guard lock(mutex);
    msg::GainsAck ack;
    ack.run_id(g.run_id());
    ack.request_id(g.request_id());
    ack.applied_from_step(-1);
    std::string reason;
    ControllerRun* live = runs.find(id);
    if (live == nullptr) {
      reason = runs.standing(id) == RunStanding::finished ? "run '" + id + "' has ended" : "unknown run '" + id + "'";
    } else if (dynamic_cast<PmaController*>(live->controller.get()) == nullptr) {
      reason = "the run's controller is " + std::string(live->controller->name()) + ", not pma";
    } else {
      ControllerRun& run = *live;
      const std::int64_t from = g.apply_from_step() < 0 ? run.next_step : g.apply_from_step();
      std::vector<PmaGains> gains;
      for (const auto& set : g.gains()) gains.push_back(PmaGains{set.kp(), set.ki(), set.k_alpha(), set.k_beta()});
      if (from < run.next_step) {
        reason =
            "step " + std::to_string(from) + " has passed (the next step is " + std::to_string(run.next_step) + ")";
      } else if (from > run.scenario.steps) {
        reason = "step " + std::to_string(from) + " is after the run's last step " + std::to_string(run.scenario.steps);
      } else {
        try {
          check_pma_gains(run.scenario, gains);  // a scenario file's checks and ranges, without touching the live one
          run.pending.push_back(PendingGains{from, std::move(gains), g.request_id()});
          ack.applied_from_step(from);
        } catch (const std::invalid_argument& e) {
          reason = e.what();
        }
      }
    }
    ack.accepted(reason.empty());
    ack.reason(net::bounded(reason, 256));
    if (reason.empty()) {
      spdlog::info("run {}: gains request {} accepted, applies from step {}", id, g.request_id(),
                   ack.applied_from_step());
    } else {
      spdlog::warn("run {}: gains request {} refused: {}", id, g.request_id(), reason);
    }
    if (!ack_writer.write(ack)) spdlog::error("run {}: ack of gains request {} not written", id, g.request_id());
    if (live != nullptr) {
      if (!reason.empty()) live->intake->count_refused_gains();
      live->acked_requests.insert(g.request_id());
      return;
    }
    if (runs.standing(id) == RunStanding::unknown) {  // counted in the runs live meanwhile, as a state of one is
      for (auto& [live_id, run] : runs.live()) run.intake->count_refused_gains();
    }
    // Kept for a late-matching `pma gains`, but only so many: the oldest is unregistered.
    if (auto oldest = stray_acks.push(ack)) unregisters.post([this, key = *oldest] { ack_writer.unregister(key); });
  }
};

ControllerNode::ControllerNode(ControllerNodeOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
ControllerNode::~ControllerNode() = default;

void ControllerNode::serve() {
  Impl& impl = *impl_;
  std::atomic<bool> never{false};
  if (impl.options.take_over.empty()) {
    net::wait_for_shutdown(never);
  } else {
    spdlog::info("controller: taking over run {}", impl.options.take_over);
    std::thread watch([&impl] {
      while (!impl.take_over.ended.load() && !net::shutdown_requested()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        std::lock_guard lock(impl.mutex);
        impl.check_take_over(std::chrono::steady_clock::now());
      }
    });
    net::wait_for_shutdown(impl.take_over.ended);
    {
      std::lock_guard lock(impl.mutex);
      impl.end_take_over(impl.take_over.failure);  // a signal: the watch thread leaves
    }
    watch.join();
  }
  spdlog::info("controller: shutting down (peak RSS {:.1f} MiB)", net::peak_rss_mib());
  std::lock_guard lock(impl.mutex);
  if (impl.take_over.failure)
    throw std::runtime_error("take-over of run " + impl.options.take_over + " refused: " + *impl.take_over.failure);
}

}  // namespace pma
