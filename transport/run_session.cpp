#include "transport/run_session.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <utility>

#include "transport/dds_node.hpp"
#include "transport/health.hpp"
#include "transport/messages.hpp"

namespace pma::net {
namespace {

using Orchestrator = runtime::Orchestrator;

/// How often a wait looks at what no event reports: a child that exited, the summary reader's matches, a signal.
constexpr std::chrono::milliseconds kPoll{20};

}  // namespace

/// The orchestrator's Waiter: a wait ends when a reader fed an event, or after kPoll to look at the rest.
struct RunSession::Impl final : Orchestrator::Waiter {
  Impl(RunSessionOptions o, RunParticipants p)
      : options(std::move(o)),
        participants(std::move(p)),
        orchestrator(options.protocol, hooks(), *this),
        node(options.domain, options.name, options.transport, options.partition) {
    if (!participants.start) {
      throw std::invalid_argument("RunSession: expected a function that starts the participants");
    }
    episode = &node.make_writer(topics::kEpisode);
    summary_reader = &node.make_reader(topics::kSummary, [this](const msg::EpisodeSummary& s) {
      orchestrator.on_summary(from_msg(s));
      wake();
    });
    node.make_reader(topics::kHealth, [this](const msg::ParticipantHealth& h) {
      const std::string participant = h.participant().to_string();
      orchestrator.on_health(h.pid(), from_msg(h.state()), h.run_id().to_string(), participant);
      if (participants.heard) {
        participants.heard(HeardHealth{participant, std::string(to_string(h.role())), h.pid(), from_msg(h.state()),
                                       h.run_id().to_string(), h.serves().to_string()});
      }
      wake();
    });
  }

  ~Impl() override { node.close_callbacks(); }

  Orchestrator::Hooks hooks() {
    Orchestrator::Hooks h;
    h.start_participants = [this] { return participants.start(); };
    h.publish_start = [this](const std::string&) { return episode->write(start); };
    h.publish_stop = [this](const std::string&, runtime::RunStatus status) {
      msg::EpisodeControl stop = start;
      stop.command(msg::EPISODE_STOP);
      stop.stop_status(to_msg(status));
      stop.scenario_json("");
      episode->write(stop);
      if (options.unregister_finished_runs) episode->unregister(stop);
    };
    if (participants.vet) h.vet_start = [this](const std::string& run_id) { return participants.vet(run_id); };
    if (participants.failed) {
      h.on_failure = [this](const Orchestrator::Result& failure) { participants.failed(failure); };
    }
    return h;
  }

  Orchestrator::Clock::time_point now() override { return Orchestrator::Clock::now(); }

  void wait_until(Orchestrator::Clock::time_point deadline) override {
    {
      std::unique_lock lock(mutex);
      woken.wait_until(lock, std::min(deadline, Orchestrator::Clock::now() + kPoll), [this] { return fed; });
      fed = false;
    }
    poll();
  }

  void wake() {
    {
      std::lock_guard lock(mutex);
      fed = true;
    }
    woken.notify_all();
  }

  /// Feeds what no reader reports.
  void poll() {
    if (participants.exited) {
      if (const std::optional<ExitedParticipant> gone = participants.exited()) {
        orchestrator.on_participant_exited(gone->role, gone->pid, gone->how);
      }
    }
    orchestrator.on_summary_writer_matched(summary_reader->matches().count() > 0);
    if (shutdown_requested()) orchestrator.on_interrupted();
  }

  RunSessionOptions options;
  RunParticipants participants;
  std::mutex mutex;
  std::condition_variable woken;
  bool fed = false;  // an event arrived since the last wait
  Orchestrator orchestrator;
  msg::EpisodeControl start;  // the run in progress; read by the hooks, on the thread that calls run()
  Writer<msg::EpisodeControl>* episode = nullptr;
  Reader<msg::EpisodeSummary>* summary_reader = nullptr;
  DdsNode node;  // last: destroyed first, so no callback runs into the members above
};

RunSession::RunSession(RunSessionOptions options, RunParticipants participants)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(participants))) {}

RunSession::~RunSession() = default;

void RunSession::interrupt() {
  impl_->orchestrator.on_interrupted();
  impl_->wake();
}

Orchestrator::Result RunSession::run(const msg::EpisodeControl& start, Orchestrator::Duration summary_timeout,
                                     std::vector<std::string> await_done) {
  impl_->start = start;
  impl_->poll();  // a participant that exited since the last run is replaced before this one
  return impl_->orchestrator.run(Orchestrator::Run{start.run_id().to_string(), summary_timeout, std::move(await_done)});
}

}  // namespace pma::net
