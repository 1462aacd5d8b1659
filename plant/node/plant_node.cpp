#include "plant/node/plant_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <optional>
#include <set>
#include <string_view>
#include <thread>
#include <vector>

#include "idl/pmaPubSubTypes.h"
#include "process/pi_mutex.hpp"
#include "runtime/peer_gone.hpp"
#include "runtime/plant_loop.hpp"
#include "runtime/run_table.hpp"
#include "scenario/scenario.hpp"
#include "transport/health.hpp"
#include "transport/messages.hpp"

namespace pma {
namespace {

using Clock = std::chrono::steady_clock;

/// The longest a real-time run's thread sleeps without looking at its loop: a stop reaches it within this.
constexpr auto kLongestTickWait = std::chrono::milliseconds(50);

/// Asks for the participant's scheduling before it starts any thread, and says what it got.
LoopSchedulingOutcome schedule_participant(const LoopScheduling& wanted) {
  LoopSchedulingOutcome got = apply_loop_scheduling(wanted);
  if (const std::string warning = got.warning(); !warning.empty()) {
    spdlog::warn("plant: {}", warning);
  } else if (wanted.rt_priority > 0 || wanted.cpu >= 0) {
    spdlog::info("plant: loop threads under {}", got.describe());
  }
  return got;
}

/// A claim of a served run whose START has not been processed yet (readers run on separate threads).
struct EarlyClaim {
  msg::RunClaim claim;
  net::SampleOrigin origin;
};

std::string_view run_id_of(const auto& sample) { return {sample.run_id().c_str(), sample.run_id().size()}; }

}  // namespace

struct PlantNode::Impl {
  class Session;
  struct Retired {  // a finished run whose instances are unregistered when the next run starts (see retire)
    std::string id;
    std::set<std::uint32_t> acked_injections;
    std::set<std::string> acked_claims;  // participants
  };

  PlantNodeOptions options;
  LoopSchedulingOutcome scheduling;  // before the DDS node: its threads inherit it
  net::DdsNode node;
  net::Writer<msg::ReferenceSample>& reference_writer;
  net::Writer<msg::PlantState>& state_writer;
  net::Writer<msg::DisturbanceAck>& ack_writer;
  net::Writer<msg::EpisodeSummary>& summary_writer;
  net::Writer<msg::ClaimAck>& claim_ack_writer;
  net::HealthReporter health;

  std::mutex runs_mutex;
  std::condition_variable run_ended;
  RunTable<std::shared_ptr<Session>, EarlyClaim> runs;  // under runs_mutex
  FinishedRuns unknown_logged{kRememberedRuns};         // under runs_mutex: unknown runs whose commands were logged
  std::vector<std::thread> exited;                      // threads of finished runs, joined at the next START
  bool closing = false;
  std::mutex stray_mutex;
  StrayAcks<msg::DisturbanceAck> stray_acks{kMaxStrayAcks};
  StrayAcks<msg::ClaimAck> stray_claim_acks{kMaxStrayAcks};
  net::UnregisterQueue unregisters;  // for the callbacks, which must not wait for acknowledgments themselves
  std::mutex retired_mutex;
  std::optional<Retired> retired;

  std::chrono::milliseconds claimant_lease{2000};  // the liveliness lease of the claims' writers, from the QoS

  static constexpr std::size_t kRememberedRuns = 4096;
  static constexpr std::size_t kMaxStrayAcks = 64;
  static constexpr std::size_t kMaxEarlyRuns = 64;
  static constexpr std::size_t kMaxEarlyClaims = 8;

  explicit Impl(PlantNodeOptions o);
  ~Impl();

  void on_episode(const msg::EpisodeControl& e);
  void on_command(const msg::Command& c, const net::SampleOrigin& origin);
  void on_claim(const msg::RunClaim& c, const net::SampleOrigin& origin);
  void on_claimant_lost(const net::SampleOrigin& origin);
  void on_disturbance(const msg::DisturbanceInjection& d);
  std::shared_ptr<Session> find(std::string_view id);
  void join_exited();
  void write_summary(const RunSummary& summary);
  void write_stray_ack(const msg::DisturbanceAck& ack);
  void write_stray_claim_ack(const msg::ClaimAck& ack);
  void finish(Session& session);
  void retire_previous();
  void unregister_run(const Retired& r);
  void unregister_summary(const std::string& id);
};

/// One run: its PlantLoop and what the callbacks and the run's thread share, under one lock. The thread polls the
/// loop when it is due (step 0 once the run's claims came, the ticks, the timeouts); the claim callback hands it the
/// claims, the command callback u_k with its source, and, unpaced in lockstep, lets the loop take the step there
/// (one wake-up less per step: this thread is woken only when the loop's next due time comes earlier). Every call
/// into the loop, and so every write it makes, is made under the lock.
class PlantNode::Impl::Session final : public PlantLoopOutput {
 public:
  Session(Impl& node, std::string id, const msg::EpisodeControl& start);

  [[nodiscard]] const std::string& id() const { return id_; }

  /// The run's thread: runs the loop (or reports why it cannot), then hands the run to Impl::finish.
  void serve();
  void on_command(const msg::Command& c, const net::SampleOrigin& origin);
  void on_claim(const msg::RunClaim& c, const net::SampleOrigin& origin);
  void count_command_for_unknown_run();
  void on_source_lost(const SourceId& source);
  void count_injection_for_unknown_run();
  void on_disturbance(const msg::DisturbanceInjection& d);
  void request_stop(RunStatus as = RunStatus::stopped);
  /// From now on this run's acks are stray ones (Impl::write_stray_ack); returns the run's acknowledged injections
  /// and claims, whose instances are unregistered with the run's.
  Retired close();

  std::thread thread;  // under node.runs_mutex: handed over to be joined when the run ends

  bool publish_state(const PlantStateView& s) override;
  void publish_reference(std::int64_t step, std::span<const double> xi_ref) override;
  void publish_ack(const InjectionAck& ack) override;
  void publish_claim_ack(const ClaimAck& ack) override;
  void publish_summary(const RunSummary& summary) override;
  void note(const LoopNote& note) override;

 private:
  RunSummary run();
  void write_jitter_log(const std::vector<double>& jitter_us) const;

  Impl& node_;
  const std::string id_;
  std::string refused_;  // START refused: the thread only reports it
  PiMutex mutex_;        // the run's thread ticks under it, at its priority
  std::condition_variable_any wake_;
  std::unique_ptr<PlantLoop> loop_;   // under mutex_
  std::set<std::uint32_t> acked_;     // under mutex_: each ack is an instance of pma/disturbance_ack
  std::set<std::string> claim_acks_;  // under mutex_: the participants acked on pma/claim_ack
  bool closed_ = false;               // under mutex_
  msg::PlantState state_;             // reused: no allocation per step
  msg::ReferenceSample reference_;
};

// --- Session -------------------------------------------------------------------------------------------------------

PlantNode::Impl::Session::Session(Impl& node, std::string id, const msg::EpisodeControl& start)
    : node_(node), id_(std::move(id)) {
  state_.run_id(id_);
  reference_.run_id(id_);
  Scenario s;
  try {
    s = load_start_scenario(start.scenario_json(), id_);
  } catch (const std::exception& ex) {
    refused_ = std::string("invalid scenario: ") + ex.what();
    return;
  }
  try {
    PlantLoopConfig c;
    c.run_id = id_;
    c.mode = start.mode() == msg::LOOP_LOCKSTEP ? LoopMode::lockstep : LoopMode::realtime;
    c.h = s.h;
    c.steps = s.steps;
    c.divergence_bound = s.plant.divergence_bound;
    c.time_scale = start.time_scale();
    c.deadline_fraction = start.deadline_fraction();
    c.pace_steps_per_s = start.pace_steps_per_s();
    c.command_timeout = node_.options.command_timeout;
    c.claim_timeout = node_.options.match_timeout;
    c.peer_lease = node_.claimant_lease;
    c.require_monitor = start.require_monitor();
    c.safety = s.plant.safety;
    c.scheduling = node_.scheduling.describe();
    PlantLoopParts parts{make_plant(s), std::move(s.reference_samples), s.schedule, s.target};
    loop_ = std::make_unique<PlantLoop>(std::move(parts), std::move(c), *this, [] { return Clock::now(); });
  } catch (const std::exception& ex) {
    refused_ = std::string("cannot start the run: ") + ex.what();
  }
}

void PlantNode::Impl::Session::serve() {
  RunSummary summary;
  if (refused_.empty()) {
    node_.retire_previous();  // before step 0: see Impl::retire_previous
    summary = run();
  } else {
    spdlog::error("run {}: {}", id_, refused_);
    summary = RunSummary::failure(id_, refused_);
    node_.write_summary(summary);
  }
  const std::string status(runtime::to_string(summary.status));
  spdlog::info("run {}: {} after {} steps, ISE {:.6e}{}", id_, status, summary.steps, summary.metrics.ise,
               summary.message.empty() ? "" : " (" + summary.message + ")");
  if (summary.status == RunStatus::failed) {
    node_.health.report(runtime::ParticipantState::failed, id_, summary.message);
  } else {
    node_.health.report(runtime::ParticipantState::done, id_, status);
  }
  node_.finish(*this);
}

/// Runs the loop; returns its summary (any status), already published.
RunSummary PlantNode::Impl::Session::run() {
  const PlantLoopConfig& c = loop_->config();  // immutable: read without the lock
  const bool lockstep = c.mode == LoopMode::lockstep;
  node_.health.report(runtime::ParticipantState::running, id_);
  spdlog::info("run {}: {} episode of {} steps (h = {}); waiting for its controller's claim{}", id_,
               lockstep ? "lockstep" : "real-time", c.steps, c.h, c.require_monitor ? " and a monitor's" : "");
  const auto spin = node_.options.spin;
  std::unique_lock lock(mutex_);
  while (!loop_->finished()) {
    if (const auto due = loop_->wake_at(); due > Clock::now()) {
      if (lockstep || !loop_->begun() || loop_->over()) {
        wake_.wait_until(lock, due);
      } else {
        // A tick: its absolute deadline, slept for without the lock, so that commands keep coming in meanwhile.
        const auto until = std::min(due, Clock::now() + kLongestTickWait);
        lock.unlock();
        sleep_until_deadline(until, until == due ? std::chrono::nanoseconds(spin) : std::chrono::nanoseconds::zero());
        lock.lock();
        if (until != due) continue;
      }
    }
    // While another run's end holds the state writer (Impl::finish), a write would wait under this lock, and a
    // callback waiting for the lock would block the thread that receives the acknowledgments the hold waits for.
    if (node_.state_writer.writes_held()) {
      lock.unlock();
      while (node_.state_writer.writes_held()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      lock.lock();
    }
    loop_->poll();
  }
  RunSummary summary = loop_->summary();
  if (!lockstep && !node_.options.jitter_log.empty()) {
    const std::vector<double> jitter = loop_->jitter_samples();
    lock.unlock();
    write_jitter_log(jitter);
  }
  return summary;
}

/// After the run, off its loop: one tick a line, for a histogram (scripts/bench_rt.sh).
void PlantNode::Impl::Session::write_jitter_log(const std::vector<double>& jitter_us) const {
  const std::string& path = node_.options.jitter_log;
  std::ofstream out(path);
  out << "# run " << id_ << ": tick, |tick - its schedule| [us]\n";
  for (std::size_t k = 0; k < jitter_us.size(); ++k) out << k + 1 << ' ' << jitter_us[k] << '\n';
  if (!out.flush()) spdlog::error("run {}: cannot write the jitter log {}", id_, path);
}

void PlantNode::Impl::Session::on_command(const msg::Command& c, const net::SampleOrigin& origin) {
  std::lock_guard lock(mutex_);
  if (!loop_) return;
  const auto due = loop_->wake_at();
  // The step is left to the run's thread while the state writer is held (see run()): this thread must stay free.
  loop_->on_command(PlantCommand{static_cast<std::int64_t>(c.step()), c.u(), c.exec_time_us(), c.held_non_finite(),
                                 origin.source(), c.claim_token()},
                    !node_.state_writer.writes_held());
  if (loop_->wake_at() < due) wake_.notify_all();
}

void PlantNode::Impl::Session::on_claim(const msg::RunClaim& c, const net::SampleOrigin& origin) {
  std::lock_guard lock(mutex_);
  const std::string participant = c.participant().to_string();
  const auto refuse = [&](const std::string& reason) {
    spdlog::warn("run {}: claim of {} (pid {}) refused: {}", id_, participant, c.pid(), reason);
    publish_claim_ack(ClaimAck{participant, c.token(), false, -1, reason});
  };
  // The source is the writer's participant: a claim in another participant's name would hand it that one's run.
  // Not acked: the ack would go to the participant it names, which did not write it.
  if (participant != origin.participant_text()) {
    spdlog::warn("run {}: claim in the name of {} refused: it was written by {}", id_, participant,
                 origin.participant_text());
    return;
  }
  if (!loop_) return refuse("run '" + id_ + "' did not start: " + refused_);
  if (c.role() != msg::ROLE_CONTROLLER && c.role() != msg::ROLE_MONITOR) {
    return refuse("only a controller or a monitor claims a run");
  }
  const auto due = loop_->wake_at();
  loop_->on_claim(PlantClaim{c.role() == msg::ROLE_MONITOR ? ClaimRole::monitor : ClaimRole::controller,
                             origin.source(), participant, c.token(), c.take_over(), c.scheduling().to_string()});
  if (loop_->wake_at() < due) wake_.notify_all();
}

void PlantNode::Impl::Session::on_source_lost(const SourceId& source) {
  std::lock_guard lock(mutex_);
  if (!loop_) return;
  const auto due = loop_->wake_at();
  loop_->on_source_lost(source);
  if (loop_->wake_at() < due) wake_.notify_all();
}

void PlantNode::Impl::Session::count_command_for_unknown_run() {
  std::lock_guard lock(mutex_);
  if (loop_) loop_->count_command_for_unknown_run();
}

void PlantNode::Impl::Session::count_injection_for_unknown_run() {
  std::lock_guard lock(mutex_);
  if (loop_) loop_->count_injection_for_unknown_run();
}

void PlantNode::Impl::Session::on_disturbance(const msg::DisturbanceInjection& d) {
  InjectionAck ack;
  {
    std::lock_guard lock(mutex_);
    if (loop_) {
      ack = loop_->inject(PlantInjection{d.injection_id(), d.first_step(), d.last_step(), d.dim(), d.values()});
    } else {
      ack.injection_id = d.injection_id();
      ack.reason = "run '" + id_ + "' did not start: " + refused_;
      publish_ack(ack);
    }
  }
  if (ack.accepted) {
    spdlog::info("run {}: disturbance {} ({}) accepted for steps {}..{}", id_, d.injection_id(),
                 d.profile().to_string(), d.first_step(), d.last_step());
  } else {
    spdlog::warn("run {}: disturbance {} rejected: {}", id_, d.injection_id(), ack.reason);
  }
}

void PlantNode::Impl::Session::request_stop(RunStatus as) {
  std::lock_guard lock(mutex_);  // under the lock: the run's thread cannot miss the wake-up
  if (!loop_) return;
  loop_->request_stop(as);
  wake_.notify_all();
}

PlantNode::Impl::Retired PlantNode::Impl::Session::close() {
  std::lock_guard lock(mutex_);
  closed_ = true;
  return Retired{id_, std::move(acked_), std::move(claim_acks_)};
}

bool PlantNode::Impl::Session::publish_state(const PlantStateView& s) {
  state_.step(static_cast<std::uint64_t>(s.step));
  state_.time(s.time);
  net::to_sequence(s.xi, state_.xi());
  net::to_sequence(s.u_applied, state_.u_applied());
  net::to_sequence(s.d_applied, state_.d_applied());
  if (node_.state_writer.write(state_)) return true;
  spdlog::error("run {}: state {} not written", id_, s.step);
  return false;
}

void PlantNode::Impl::Session::publish_reference(std::int64_t step, std::span<const double> xi_ref) {
  reference_.step(static_cast<std::uint64_t>(step));
  net::to_sequence(xi_ref, reference_.xi_ref());
  if (!node_.reference_writer.write(reference_)) spdlog::error("run {}: reference {} not written", id_, step);
}

// Under mutex_ (every call into the loop is): close() either finds the injection among the acked ones, to be
// unregistered with the run, or came first, and the ack is a stray one.
void PlantNode::Impl::Session::publish_ack(const InjectionAck& a) {
  msg::DisturbanceAck ack;
  ack.run_id(id_);
  ack.injection_id(a.injection_id);
  ack.accepted(a.accepted);
  ack.reason(net::bounded(a.reason, 256));
  if (closed_) {
    node_.write_stray_ack(ack);
    return;
  }
  acked_.insert(a.injection_id);
  if (!node_.ack_writer.write(ack)) spdlog::error("run {}: ack of disturbance {} not written", id_, a.injection_id);
}

// Under mutex_, as publish_ack.
void PlantNode::Impl::Session::publish_claim_ack(const ClaimAck& a) {
  msg::ClaimAck ack;
  ack.run_id(id_);
  ack.participant(net::bounded(a.participant, 32));
  ack.token(a.token);
  ack.accepted(a.accepted);
  ack.from_step(a.from_step);
  ack.reason(net::bounded(a.reason, 256));
  if (closed_) {
    node_.write_stray_claim_ack(ack);
    return;
  }
  claim_acks_.insert(ack.participant().to_string());
  if (!node_.claim_ack_writer.write(ack))
    spdlog::error("run {}: ack of the claim of {} not written", id_, a.participant);
}

void PlantNode::Impl::Session::publish_summary(const RunSummary& summary) { node_.write_summary(summary); }

void PlantNode::Impl::Session::note(const LoopNote& n) {
  if (n.warning) {
    spdlog::warn("run {}: {}", id_, n.text);
  } else {
    spdlog::info("run {}: {}", id_, n.text);
  }
}

// --- Impl ----------------------------------------------------------------------------------------------------------

PlantNode::Impl::Impl(PlantNodeOptions o)
    : options(std::move(o)),
      scheduling(schedule_participant(options.scheduling)),
      node(options.domain, "pma-plant", options.transport, options.partition),
      reference_writer(node.make_writer(net::topics::kReference)),
      state_writer(node.make_writer(net::topics::kState)),
      ack_writer(node.make_writer(net::topics::kDisturbanceAck)),
      summary_writer(node.make_writer(net::topics::kSummary)),
      claim_ack_writer(node.make_writer(net::topics::kClaimAck)),
      health(node, msg::ROLE_PLANT),
      runs(RunFilter{options.runs, options.run_prefixes},
           RunTableLimits{.finished = kRememberedRuns, .early_runs = kMaxEarlyRuns, .early_samples = kMaxEarlyClaims}) {
  node.make_reader_with_origin(net::topics::kCommand,
                               [this](const msg::Command& c, const net::SampleOrigin& from) { on_command(c, from); });
  auto& claims = node.make_reader_with_origin(
      net::topics::kRunClaim, [this](const msg::RunClaim& c, const net::SampleOrigin& from) { on_claim(c, from); });
  // Whoever claims a run (its controller, its monitor) writes claims: that writer's liveliness is theirs.
  claimant_lease = std::chrono::duration_cast<std::chrono::milliseconds>(claims.lease());
  claims.on_writer_gone([this](const net::SampleOrigin& from) { on_claimant_lost(from); });
  node.make_reader(net::topics::kDisturbance, [this](const msg::DisturbanceInjection& d) { on_disturbance(d); });
  node.make_reader(net::topics::kEpisode, [this](const msg::EpisodeControl& e) { on_episode(e); });
  health.serves(RunFilter{options.runs, options.run_prefixes});
  health.report(runtime::ParticipantState::ready, options.runs.size() == 1 ? *options.runs.begin() : "");
}

PlantNode::Impl::~Impl() {
  node.close_callbacks();  // none may run while the members below go away
  std::vector<std::thread> threads;
  {
    std::unique_lock lock(runs_mutex);
    closing = true;  // no new run from here on
    for (auto& [id, session] : runs.live()) session->request_stop();
    // Each run publishes its summary ("stopped"), unregisters its instances and hands over its thread.
    run_ended.wait(lock, [&] { return runs.live().empty(); });
    threads.swap(exited);
  }
  for (auto& t : threads) t.join();
}

std::shared_ptr<PlantNode::Impl::Session> PlantNode::Impl::find(std::string_view id) {
  std::lock_guard lock(runs_mutex);
  auto* session = runs.find(id);
  return session == nullptr ? nullptr : *session;
}

/// Joins the threads of runs that finished since the last call; they have nothing left to do but return.
void PlantNode::Impl::join_exited() {
  std::vector<std::thread> threads;
  {
    std::lock_guard lock(runs_mutex);
    threads.swap(exited);
  }
  for (auto& t : threads) t.join();
}

void PlantNode::Impl::on_episode(const msg::EpisodeControl& e) {
  const std::string id = e.run_id().to_string();
  if (!runs.serves(id)) return;
  if (e.command() == msg::EPISODE_STOP) {
    if (auto session = find(id)) session->request_stop(net::from_msg(e.stop_status()));
    return;
  }
  join_exited();  // a safe point: never on a run's own thread
  // A START already being served, or one of a finished run (re-delivered to a reader that matched again): no need
  // to read its scenario. Checked again below, as the table may change meanwhile.
  const auto starts = [&] { return !closing && runs.standing(id) == RunStanding::unknown; };
  {
    std::lock_guard lock(runs_mutex);
    if (!starts()) return;
  }
  auto session = std::make_shared<Session>(*this, id, e);
  std::lock_guard lock(runs_mutex);
  if (!starts()) return;
  for (const EarlyClaim& early : runs.start(id, session).early) session->on_claim(early.claim, early.origin);
  try {
    session->thread = std::thread([session] { session->serve(); });
  } catch (const std::system_error& ex) {
    runs.finish(id);
    const std::string message = std::string("cannot start the run's thread: ") + ex.what();
    write_summary(RunSummary::failure(id, message));
    health.report(runtime::ParticipantState::failed, id, message);
    unregisters.post([this, id] { unregister_summary(id); });
  }
}

void PlantNode::Impl::on_command(const msg::Command& c, const net::SampleOrigin& origin) {
  if (auto session = find(run_id_of(c))) {
    session->on_command(c, origin);
    return;
  }
  // A command for a run served here that never started: a stray writer. Finished runs get late commands normally.
  const std::string id = c.run_id().to_string();
  std::vector<std::shared_ptr<Session>> live;
  {
    std::lock_guard lock(runs_mutex);
    if (runs.standing(id) != RunStanding::unknown) return;
    if (!unknown_logged.contains(id)) {
      unknown_logged.insert(id);
      spdlog::warn(
          "command for unknown run '{}' (step {}, from participant {}) rejected; counted in the live runs' "
          "summaries, further ones of this run only counted",
          id, c.step(), origin.participant_text());
    }
    for (auto& [live_id, session] : runs.live()) live.push_back(session);
  }
  for (const auto& session : live) session->count_command_for_unknown_run();
}

void PlantNode::Impl::on_claimant_lost(const net::SampleOrigin& origin) {
  std::vector<std::shared_ptr<Session>> live;
  {
    std::lock_guard lock(runs_mutex);
    for (auto& [id, session] : runs.live()) live.push_back(session);
  }
  spdlog::info("participant {} {}", origin.participant_text(), runtime::kPeerGone);  // its runs say what it meant
  const SourceId source = origin.source();
  for (const auto& session : live) session->on_source_lost(source);
}

void PlantNode::Impl::on_claim(const msg::RunClaim& c, const net::SampleOrigin& origin) {
  const std::string id = c.run_id().to_string();
  if (!runs.serves(id)) return;
  std::shared_ptr<Session> session;
  {
    std::lock_guard lock(runs_mutex);
    if (auto* live = runs.find(id)) {
      session = *live;
    } else if (runs.standing(id) == RunStanding::unknown) {
      runs.hold_early(id, EarlyClaim{c, origin});  // its START may still be on its way
      return;
    }
  }
  if (session) {
    session->on_claim(c, origin);
    return;
  }
  if (c.participant().to_string() != origin.participant_text()) return;  // forged: see Session::on_claim
  msg::ClaimAck ack;
  ack.run_id(c.run_id());
  ack.participant(c.participant());
  ack.token(c.token());
  ack.accepted(false);
  ack.from_step(-1);
  ack.reason("run '" + id + "' has ended");
  spdlog::warn("run {}: claim of {} refused: {}", id, c.participant().to_string(), ack.reason().to_string());
  write_stray_claim_ack(ack);
}

void PlantNode::Impl::on_disturbance(const msg::DisturbanceInjection& d) {
  const std::string id = d.run_id().to_string();
  if (!runs.serves(id)) return;
  if (auto session = find(id)) {
    session->on_disturbance(d);
    return;
  }
  msg::DisturbanceAck ack;
  ack.run_id(d.run_id());
  ack.injection_id(d.injection_id());
  ack.accepted(false);
  std::vector<std::shared_ptr<Session>> live;  // an unknown run's injection counts in the runs live meanwhile
  {
    std::lock_guard lock(runs_mutex);
    const bool finished = runs.standing(id) == RunStanding::finished;
    ack.reason(finished ? "run '" + id + "' has ended" : "unknown run '" + id + "'");
    if (!finished) {
      for (auto& [live_id, session] : runs.live()) live.push_back(session);
    }
  }
  spdlog::warn("run {}: disturbance {} rejected: {}", id, d.injection_id(), ack.reason().to_string());
  write_stray_ack(ack);
  for (const auto& session : live) session->count_injection_for_unknown_run();
}

void PlantNode::Impl::write_summary(const RunSummary& summary) {
  if (!summary_writer.write(net::to_msg(summary))) spdlog::error("run {}: summary not written", summary.run_id);
}

/// Acks for runs not (or no longer) served here: kept for a late-matching injector, the oldest unregistered.
void PlantNode::Impl::write_stray_ack(const msg::DisturbanceAck& ack) {
  std::lock_guard lock(stray_mutex);
  if (!ack_writer.write(ack)) {
    spdlog::error("run {}: ack of disturbance {} not written", ack.run_id().to_string(), ack.injection_id());
  }
  if (auto oldest = stray_acks.push(ack)) unregisters.post([this, key = *oldest] { ack_writer.unregister(key); });
}

void PlantNode::Impl::write_stray_claim_ack(const msg::ClaimAck& ack) {
  std::lock_guard lock(stray_mutex);
  if (!claim_ack_writer.write(ack)) {
    spdlog::error("run {}: ack of the claim of {} not written", ack.run_id().to_string(),
                  ack.participant().to_string());
  }
  if (auto oldest = stray_claim_acks.push(ack)) {
    unregisters.post([this, key = *oldest] { claim_ack_writer.unregister(key); });
  }
}

/// The end of a run, after its summary was written: keeps the run's instances registered until the next run
/// starts (retire_previous), unregisters an older finished run's still kept, and hands the run's thread over to be
/// joined; the session itself is freed when its thread returns.
void PlantNode::Impl::finish(Session& session) {
  Retired ended = session.close();
  // A reader matching late (a monitor whose discovery of this plant lagged) still gets the whole run from the
  // writers' history while no other run has begun.
  std::optional<Retired> previous;
  {
    std::lock_guard lock(retired_mutex);
    previous.swap(retired);
    retired = std::move(ended);
  }
  if (previous) unregister_run(*previous);
  {
    std::lock_guard lock(runs_mutex);
    runs.finish(session.id());
    exited.push_back(std::move(session.thread));  // assigned before this thread could take runs_mutex
  }
  run_ended.notify_all();
}

/// Unregisters the finished run still kept, before a new run writes its first sample. A stream writer keeps the
/// last 4096 samples of each instance: were the finished run's kept on, a new run longer than that would drop its
/// own oldest samples behind them, leaving a hole of sequence numbers that grows with every step, and Fast DDS 2.9.1
/// walks such a hole one sequence number at a time at every heartbeat (docs/dds.md, "Runs longer than a stream's
/// depth").
void PlantNode::Impl::retire_previous() {
  std::optional<Retired> previous;
  {
    std::lock_guard lock(retired_mutex);
    previous.swap(retired);
  }
  if (previous) unregister_run(*previous);
}

/// Unregisters a finished run's instances: the writers drop its samples and free the slots. Holding off the other
/// runs' writes for the few ms an unregister waits for the acknowledgments keeps a writer that several runs share
/// from never pausing (see net::Writer::unregister_quiescing). Run threads write these three, and the command
/// callback the state writer, but not while its writes are held (Session::on_command).
void PlantNode::Impl::unregister_run(const Retired& r) {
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
  for (const std::string& participant : r.acked_claims) {  // written by the claim callback and the run's thread
    msg::ClaimAck claim_key;
    claim_key.run_id(r.id);
    claim_key.participant(participant);
    claim_ack_writer.unregister(claim_key);
  }
}

void PlantNode::Impl::unregister_summary(const std::string& id) {
  msg::EpisodeSummary key;
  key.run_id(id);
  summary_writer.unregister_quiescing(key);  // written by run threads only
}

PlantNode::PlantNode(PlantNodeOptions options) {
  net::watch_for_shutdown();  // first: a signal during the start-up is a stop request too, even as PID 1
  impl_ = std::make_unique<Impl>(std::move(options));
}
PlantNode::~PlantNode() = default;

void PlantNode::serve() {
  std::atomic<bool> never{false};
  net::wait_for_shutdown(never);
  spdlog::info("plant: shutting down (peak RSS {:.1f} MiB)", net::peak_rss_mib());
}

}  // namespace pma
