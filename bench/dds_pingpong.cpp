/// @file
/// dds_pingpong: a bare Fast DDS 2.9.1 round-trip baseline for the lockstep loop, written against the raw
/// DomainParticipant / DataWriter / DataReader API (not pma::net::DdsNode), so it measures the middleware alone.
/// By default it uses what the project uses: the topics, sample types and QoS profiles of the project
/// (transport/topics.hpp, transport/qos_profiles.xml as built into pma::transport, loaded here with the raw API),
/// a shared-memory-only transport with a 2 MiB segment, and listeners that take and write from on_data_available.
///
/// Topics (each with its kind's profiles; --depth and --heartbeat-ms change them for experiments, on both sides
/// alike):
///   topics::kState      PlantState       ping -> pong   the sample to echo
///   topics::kCommand    Command          pong -> ping   the echo (its run id and step), written from the pong's
///                                                       listener thread, as the controller answers
///   topics::kReference  ReferenceSample  ping -> pong   with --extra-writes E: E samples per round trip, written
///                                                       before the ping (as the real-time plant writes a
///                                                       ReferenceSample before each PlantState), after it, or
///                                                       after its echo
///   topics::kSummary    EpisodeSummary   (summary only) the plant's summary of a `pma run`, read to print its
///                                                       loop statistics (`pma run` prints no period p50)
///
///   dds_pingpong pong --domain D [--timeout S]
///   dds_pingpong ping --domain D --samples N --warmup W [--extra-writes E [--extra-at before|after|echoed]]
///                     [--send-from main|listener]
///     prints `pingpong samples=N rate=<round trips/s> p50_us=.. p99_us=.. max_us=..` (nearest-rank
///     percentiles, as monitor/loop_statistics.cpp)
///   dds_pingpong summary --domain D --run RUN [--timeout S]
///     prints `summary run=.. status=.. steps=.. rate=<steps/s> mean_us=.. p50_us=.. p99_us=.. max_us=..`
///
/// One pong serves one ping: in Fast DDS 2.9.1 a second ping on the same pong (its TRANSIENT_LOCAL writer then
/// holds two instances whose history has wrapped) makes the writer's heartbeat spend the whole CPU in
/// StatefulWriter::add_gaps_for_holes_in_history_ and the new reader in StatefulReader::processGapMsg, and the
/// echoes stall (measured; scripts/bench_dds.sh starts a fresh pong on its own domain for every repetition).

#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <CLI/CLI.hpp>

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "idl/pmaPubSubTypes.h"
#include "transport/messages.hpp"
#include "transport/qos_profiles.hpp"
#include "transport/topics.hpp"

namespace pma::bench {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace topics = pma::net::topics;
using Clock = std::chrono::steady_clock;

class BenchError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

template <class T>
T* require(T* entity, const std::string& what) {
  if (entity == nullptr) throw BenchError("DDS: cannot create " + what);
  return entity;
}

/// Experiments on top of the profiles: 0 keeps the profile's value.
struct QosOverrides {
  int depth = 0;            // KEEP_LAST depth, with max_samples_per_instance and max_samples to match
  double heartbeat_ms = 0;  // writers' heartbeat period
};

template <class Qos>
void apply_depth(Qos& qos, int depth) {
  if (depth <= 0) return;
  qos.history().depth = depth;
  qos.resource_limits().max_samples_per_instance = depth;
  qos.resource_limits().max_samples = qos.resource_limits().max_instances * depth;
}

/// The project's QoS profiles, loaded once per process. 2.9.1's load_XML_profiles_string reports only a text that
/// does not parse; a profile it did not take shows when the endpoint asks for it (BenchParticipant).
void load_project_profiles() {
  static const bool loaded = [] {
    const std::string_view xml = pma::net::shipped_qos_profiles();
    return fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_string(xml.data(), xml.size()) ==
           ReturnCode_t::RETCODE_OK;
  }();
  if (!loaded) throw BenchError("Fast DDS refused the project's QoS profiles (transport/qos_profiles.xml)");
}

/// Counts the matches of one endpoint; a thread can wait (bounded) for the first one.
class MatchCounter {
 public:
  void update(int current) {
    {
      std::lock_guard lock(mutex_);
      count_ = current;
    }
    changed_.notify_all();
  }
  bool wait_for_match(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] { return count_ > 0; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  int count_ = 0;
};

class WriterMatches final : public fdds::DataWriterListener {
 public:
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& status) override {
    matches.update(status.current_count);
  }
  MatchCounter matches;
};

/// One participant (SHM-only transport, no participant listener), one publisher, one subscriber. The listeners
/// given to writer() and reader() must outlive this object.
class BenchParticipant {
 public:
  BenchParticipant(int domain, const std::string& name) {
    fdds::Log::SetVerbosity(fdds::Log::Error);
    load_project_profiles();
    fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
    qos.name(name);
    // Shared memory only: no UDP transport at all, so nothing leaves this process's machine, not even discovery.
    qos.transport().use_builtin_transports = false;
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    shm->segment_size(2 * 1024 * 1024);
    qos.transport().user_transports.push_back(shm);
    participant_ = require(factory->create_participant(static_cast<fdds::DomainId_t>(domain), qos),
                           "a participant on domain " + std::to_string(domain));
    publisher_ = require(participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT), "a publisher");
    subscriber_ = require(participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT), "a subscriber");
  }
  ~BenchParticipant() {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  BenchParticipant(const BenchParticipant&) = delete;
  BenchParticipant& operator=(const BenchParticipant&) = delete;

  template <class PubSubType>
  fdds::DataWriter* writer(const pma::net::Topic<PubSubType>& topic, const QosOverrides& e,
                           fdds::DataWriterListener* listener) {
    const char* profile = pma::net::writer_profile(topic.kind);
    fdds::DataWriterQos qos;
    if (publisher_->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
      throw BenchError(std::string("no QoS profile ") + profile);
    }
    apply_depth(qos, e.depth);
    if (e.heartbeat_ms > 0) {
      const auto heartbeat_ns = static_cast<std::int64_t>(std::llround(e.heartbeat_ms * 1e6));
      qos.reliable_writer_qos().times.heartbeatPeriod =
          eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(heartbeat_ns / 1'000'000'000),
                                         static_cast<std::uint32_t>(heartbeat_ns % 1'000'000'000));
    }
    return require(publisher_->create_datawriter(make_topic<PubSubType>(topic.name), qos, listener),
                   std::string("a writer on ") + topic.name);
  }

  template <class PubSubType>
  fdds::DataReader* reader(const pma::net::Topic<PubSubType>& topic, const QosOverrides& e,
                           fdds::DataReaderListener* listener) {
    const char* profile = pma::net::reader_profile(topic.kind);
    fdds::DataReaderQos qos;
    if (subscriber_->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
      throw BenchError(std::string("no QoS profile ") + profile);
    }
    apply_depth(qos, e.depth);
    return require(subscriber_->create_datareader(make_topic<PubSubType>(topic.name), qos, listener),
                   std::string("a reader on ") + topic.name);
  }

 private:
  template <class PubSubType>
  fdds::Topic* make_topic(const std::string& name) {
    fdds::TypeSupport support(new PubSubType());
    if (participant_->find_type(support.get_type_name()).empty() &&
        support.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw BenchError("DDS: cannot register type " + support.get_type_name());
    }
    return require(participant_->create_topic(name, support.get_type_name(), fdds::TOPIC_QOS_DEFAULT), "topic " + name);
  }

  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
};

/// Blocks SIGINT/SIGTERM in this thread and in every thread it creates after (the middleware's), so that
/// wait_for_signal() receives them synchronously.
sigset_t block_shutdown_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return set;
}

/// True when a signal arrived, false when the timeout passed first (timeout_s <= 0: wait for a signal only).
/// Afterwards the signals are unblocked in this thread again, so a second one terminates the process.
bool wait_for_signal(const sigset_t& set, double timeout_s) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  bool signalled = false;
  for (;;) {
    timespec slice{1, 0};
    if (timeout_s > 0) {
      const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
      if (left <= 0) break;
      const double s = std::min(left, 1.0);
      slice.tv_sec = static_cast<time_t>(s);
      slice.tv_nsec = static_cast<long>((s - std::floor(s)) * 1e9);
    }
    if (sigtimedwait(&set, nullptr, &slice) > 0) {
      signalled = true;
      break;
    }
  }
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  return signalled;
}

/// Deleting a writer whose `stream` history (KEEP_LAST 4096) is full, while its reader is still alive, can take more
/// than 30 s in 2.9.1 (measured: 9 of 40 pings): each released sample opens a hole in the history and the heartbeat
/// (StatefulWriter::add_gaps_for_holes_in_history_) walks them all under the writer's mutex, so the deleting
/// thread (RTPSWriter::deinit -> release_change) starves. The results are out by then: after `bound`, leave with
/// `code` without waiting for the middleware.
constexpr std::chrono::seconds kTeardownBound{5};

void exit_if_teardown_hangs(std::chrono::seconds bound, int code) {
  std::thread([bound, code] {
    std::this_thread::sleep_for(bound);
    std::fprintf(stderr, "dds_pingpong: the participant did not shut down within %lld s; exiting (%d)\n",
                 static_cast<long long>(bound.count()), code);
    std::_Exit(code);
  }).detach();
}

// ---------------------------------------------------------------------------------------------------- pong --

/// Answers every ping with a Command of its run id and step from the listener thread (as the controller answers
/// from its listener).
class Echo final : public fdds::DataReaderListener {
 public:
  Echo() { echo_.u({0.0, 0.0}); }  // the controller's command size: d = 2

  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      echo_.run_id(sample_.run_id());
      echo_.step(sample_.step());
      if (!writer->write(&echo_)) failed_writes.fetch_add(1);
      echoed.fetch_add(1);
    }
  }
  fdds::DataWriter* writer = nullptr;
  std::atomic<std::uint64_t> echoed{0};
  std::atomic<std::uint64_t> failed_writes{0};

 private:
  msg::PlantState sample_;  // reused: no allocation per sample once its sequences have grown
  msg::Command echo_;
};

/// Takes and drops the extra samples (a take, like the controller's reference reader).
class Drain final : public fdds::DataReaderListener {
 public:
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
    }
  }

 private:
  msg::ReferenceSample sample_;
};

int run_pong(int domain, double timeout_s, const QosOverrides& qos) {
  const sigset_t signals = block_shutdown_signals();
  Echo echo;
  Drain drain;
  WriterMatches pong_matches;
  {
    BenchParticipant participant(domain, "dds_pingpong-pong");
    echo.writer = participant.writer(topics::kCommand, qos, &pong_matches);
    participant.reader(topics::kReference, qos, &drain);
    participant.reader(topics::kState, qos, &echo);
    std::cerr << "pong: domain " << domain << ", answering " << topics::kState.name << " on " << topics::kCommand.name
              << '\n';
    const bool signalled = wait_for_signal(signals, timeout_s);
    std::cerr << "pong: " << (signalled ? "signal" : "timeout") << ", echoed " << echo.echoed.load() << " samples ("
              << echo.failed_writes.load() << " failed writes)\n";
    exit_if_teardown_hangs(kTeardownBound, echo.failed_writes.load() == 0 ? 0 : 1);
  }
  return echo.failed_writes.load() == 0 ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------------- ping --

/// Where the extra ReferenceSamples go in a round trip: before the ping (what the plant does today), right after
/// it, or after its echo arrived (off the round trip).
enum class ExtraAt { before, after, echoed };
/// Who sends the next ping: the main thread, woken by the echo listener through a condition variable (what the
/// plant's serve_run does), or the echo listener itself (what the controller does with its commands).
enum class SendFrom { main, listener };

struct PingOptions {
  int domain = 200;
  int samples = 10'000;
  int warmup = 1'000;
  int extra_writes = 0;
  ExtraAt extra_at = ExtraAt::before;
  SendFrom send_from = SendFrom::main;
  int match_timeout_ms = 10'000;
  int reply_timeout_ms = 2'000;
  QosOverrides qos;
};

/// Failing mid-run: leave at once (a participant with unanswered traffic can take long to tear down).
[[noreturn]] void fail_now(const std::string& what, int code) {
  std::cerr << "ping: " << what << '\n';
  std::_Exit(code);
}

/// Sends the pings, takes the echoes (only this ping's: the pong's writer is TRANSIENT_LOCAL and may still hold
/// echoes of an earlier ping) and keeps the send and echo time of every round trip.
class PingLoop final : public fdds::DataReaderListener {
 public:
  PingLoop(const PingOptions& o, const std::string& session)
      : o_(o), total_(std::int64_t{o.warmup} + o.samples), session_(session) {
    sent_.resize(static_cast<std::size_t>(total_));
    echoed_.resize(static_cast<std::size_t>(total_));
    ping_.run_id(session);  // the plant's sample sizes: d = 2
    ping_.xi({0.1, 0.2});
    ping_.u_applied({0.3, 0.4});
    ping_.d_applied({0.0, 0.0});
    extra_.run_id(session);
    extra_.xi_ref({0.5, 0.6});
  }

  void set_writers(fdds::DataWriter* ping_writer, fdds::DataWriter* extra_writer) {
    ping_writer_ = ping_writer;
    extra_writer_ = extra_writer;
  }

  /// Runs every round trip; false when an echo did not come within the reply timeout.
  bool run() {
    const std::chrono::milliseconds reply_timeout(o_.reply_timeout_ms);
    if (o_.send_from == SendFrom::listener) {
      send(0);
      for (std::int64_t last = -1; last < total_ - 1; last = last_echo()) {
        if (!wait_for(last + 1, reply_timeout)) return false;  // bounded per round trip, as below
      }
      return true;
    }
    for (std::int64_t k = 0; k < total_; ++k) {
      send(k);
      if (!wait_for(k, reply_timeout)) return false;
      echoed(k);
    }
    return true;
  }

  /// Round-trip times of the measured (post-warm-up) samples, sorted, and the measured round trips per second.
  [[nodiscard]] std::vector<double> round_trips_us() const {
    std::vector<double> out;
    for (auto k = static_cast<std::size_t>(o_.warmup); k < sent_.size(); ++k) {
      out.push_back(std::chrono::duration<double, std::micro>(echoed_[k] - sent_[k]).count());
    }
    std::sort(out.begin(), out.end());
    return out;
  }
  [[nodiscard]] double rate() const {
    return o_.samples /
           std::chrono::duration<double>(echoed_.back() - sent_[static_cast<std::size_t>(o_.warmup)]).count();
  }
  [[nodiscard]] std::int64_t last_echo() {
    std::lock_guard lock(mutex_);
    return last_step_;
  }

  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&echo_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || echo_.run_id() != session_) continue;
      const auto k = static_cast<std::int64_t>(echo_.step());
      if (o_.send_from == SendFrom::listener) {
        echoed(k);
        if (k + 1 < total_) send(k + 1);
      }
      {
        std::lock_guard lock(mutex_);
        last_step_ = k;
      }
      arrived_.notify_all();
    }
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& status) override {
    matches.update(status.current_count);
  }
  MatchCounter matches;

 private:
  void send(std::int64_t k) {
    sent_[static_cast<std::size_t>(k)] = Clock::now();
    if (o_.extra_at == ExtraAt::before) write_extras(k);
    ping_.step(static_cast<std::uint64_t>(k));
    ping_.time(static_cast<double>(k) * 0.01);
    if (!ping_writer_->write(&ping_)) fail_now("write " + std::to_string(k) + " failed", 1);
    if (o_.extra_at == ExtraAt::after) write_extras(k);
  }
  void echoed(std::int64_t k) {
    echoed_[static_cast<std::size_t>(k)] = Clock::now();
    if (o_.extra_at == ExtraAt::echoed) write_extras(k);
  }
  void write_extras(std::int64_t k) {
    extra_.step(static_cast<std::uint64_t>(k));
    for (int e = 0; e < o_.extra_writes; ++e) {
      if (!extra_writer_->write(&extra_)) fail_now("extra write " + std::to_string(k) + " failed", 1);
    }
  }
  bool wait_for(std::int64_t step, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return arrived_.wait_for(lock, timeout, [&] { return last_step_ >= step; });
  }

  const PingOptions o_;
  const std::int64_t total_;
  eprosima::fastrtps::fixed_string<64> session_;
  fdds::DataWriter* ping_writer_ = nullptr;
  fdds::DataWriter* extra_writer_ = nullptr;
  msg::PlantState ping_;
  msg::ReferenceSample extra_;
  msg::Command echo_;
  std::vector<Clock::time_point> sent_;
  std::vector<Clock::time_point> echoed_;
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::int64_t last_step_ = -1;
};

double percentile(const std::vector<double>& sorted, double q) {
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::max<std::size_t>(rank, 1) - 1];
}

int run_ping(const PingOptions& o) {
  // SIGINT/SIGTERM keep their default action (terminate); every wait below is bounded.
  const std::string session = "dds_pingpong_" + std::to_string(getpid());  // a key of the plant's run id length
  PingLoop loop(o, session);
  WriterMatches ping_matches;
  WriterMatches extra_matches;
  auto participant = std::make_unique<BenchParticipant>(o.domain, "dds_pingpong-ping");
  fdds::DataWriter* extra_writer = participant->writer(topics::kReference, o.qos, &extra_matches);
  fdds::DataWriter* ping_writer = participant->writer(topics::kState, o.qos, &ping_matches);
  loop.set_writers(ping_writer, extra_writer);
  participant->reader(topics::kCommand, o.qos, &loop);

  const std::chrono::milliseconds match_timeout(o.match_timeout_ms);
  if (!ping_matches.matches.wait_for_match(match_timeout) || !loop.matches.wait_for_match(match_timeout) ||
      (o.extra_writes > 0 && !extra_matches.matches.wait_for_match(match_timeout))) {
    fail_now("no pong matched on domain " + std::to_string(o.domain) + " within " + std::to_string(o.match_timeout_ms) +
                 " ms",
             2);
  }
  if (!loop.run()) {
    fail_now("no echo of sample " + std::to_string(loop.last_echo() + 1) + " within " +
                 std::to_string(o.reply_timeout_ms) + " ms",
             1);
  }

  const std::vector<double> round_trip_us = loop.round_trips_us();
  std::printf("pingpong samples=%d rate=%.0f p50_us=%.1f p99_us=%.1f max_us=%.1f\n", o.samples, loop.rate(),
              percentile(round_trip_us, 0.50), percentile(round_trip_us, 0.99), round_trip_us.back());
  std::fflush(stdout);
  exit_if_teardown_hangs(kTeardownBound, 0);
  const auto teardown_start = Clock::now();
  participant.reset();
  const double teardown_s = std::chrono::duration<double>(Clock::now() - teardown_start).count();
  if (teardown_s > 1.0) std::fprintf(stderr, "ping: the participant took %.1f s to shut down\n", teardown_s);
  return 0;
}

// ------------------------------------------------------------------------------------------------- summary --

/// Keeps the EpisodeSummary of one run.
class SummaryWaiter final : public fdds::DataReaderListener {
 public:
  explicit SummaryWaiter(const std::string& run) : run_(run) {}
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    msg::EpisodeSummary s;
    while (reader->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || s.run_id() != run_) continue;
      {
        std::lock_guard lock(mutex_);
        summary_ = s;
      }
      arrived_.notify_all();
    }
  }
  std::optional<msg::EpisodeSummary> wait(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    arrived_.wait_for(lock, timeout, [&] { return summary_.has_value(); });
    return summary_;
  }

 private:
  eprosima::fastrtps::fixed_string<64> run_;
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::optional<msg::EpisodeSummary> summary_;
};

int run_summary(int domain, const std::string& run, double timeout_s) {
  SummaryWaiter waiter(run);
  BenchParticipant participant(domain, "dds_pingpong-summary");
  participant.reader(topics::kSummary, QosOverrides{}, &waiter);
  const auto summary = waiter.wait(std::chrono::milliseconds(std::llround(timeout_s * 1000)));
  if (!summary) {
    std::cerr << "summary: no EpisodeSummary of run " << run << " on domain " << domain << " within " << timeout_s
              << " s\n";
    std::_Exit(1);
  }
  const msg::EpisodeSummary& s = *summary;
  const double rate = s.wall_time_s() > 0 ? static_cast<double>(s.steps()) / s.wall_time_s() : 0.0;
  std::printf("summary run=%s status=%s steps=%llu rate=%.0f mean_us=%.1f p50_us=%.1f p99_us=%.1f max_us=%.1f\n",
              s.run_id().c_str(), std::string(net::to_string(s.status())).c_str(),
              static_cast<unsigned long long>(s.steps()), rate, s.loop().period_mean_us(), s.loop().period_p50_us(),
              s.loop().period_p99_us(), s.loop().period_max_us());
  std::fflush(stdout);
  exit_if_teardown_hangs(kTeardownBound, 0);
  return 0;
}

void add_qos_options(CLI::App* cmd, QosOverrides& qos) {
  cmd->add_option("--depth", qos.depth, "Experiment: KEEP_LAST depth of the bench topics (0: their profile's)")
      ->check(CLI::Range(0, 65536))
      ->capture_default_str();
  cmd->add_option("--heartbeat-ms", qos.heartbeat_ms, "Experiment: writers' heartbeat period (0: their profile's)")
      ->check(CLI::Range(0.0, 10000.0))
      ->capture_default_str();
}

}  // namespace
}  // namespace pma::bench

int main(int argc, char** argv) {
  using namespace pma::bench;
  CLI::App app{"Bare Fast DDS ping-pong with the project's sample type, QoS and SHM-only transport"};
  app.require_subcommand(1);

  int pong_domain = 200;
  double pong_timeout_s = 0.0;
  QosOverrides pong_qos;
  CLI::App* pong = app.add_subcommand("pong", "Echo every ping until SIGINT/SIGTERM or --timeout");
  pong->add_option("--domain,-d", pong_domain, "DDS domain id")->check(CLI::Range(0, 232))->capture_default_str();
  pong->add_option("--timeout", pong_timeout_s, "Exit after this many seconds (0: only on a signal)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  add_qos_options(pong, pong_qos);

  PingOptions o;
  CLI::App* ping = app.add_subcommand("ping", "Send samples one at a time and time their echoes");
  ping->add_option("--domain,-d", o.domain, "DDS domain id")->check(CLI::Range(0, 232))->capture_default_str();
  ping->add_option("--samples,-n", o.samples, "Measured round trips")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  ping->add_option("--warmup,-w", o.warmup, "Round trips before measuring")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  ping->add_option("--extra-writes", o.extra_writes,
                   "ReferenceSamples written on pma/reference per round trip (the real-time plant writes 1)")
      ->check(CLI::Range(0, 16))
      ->capture_default_str();
  ping->add_option("--extra-at", o.extra_at,
                   "Experiment: write the extra samples before the ping (as the plant), after it, or after its echo")
      ->transform(CLI::CheckedTransformer(std::map<std::string, ExtraAt>{
          {"before", ExtraAt::before}, {"after", ExtraAt::after}, {"echoed", ExtraAt::echoed}}))
      ->capture_default_str();
  ping->add_option("--send-from", o.send_from,
                   "Experiment: the main thread sends each ping, woken by the echo listener (as the plant), or the "
                   "echo listener sends the next one itself")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, SendFrom>{{"main", SendFrom::main}, {"listener", SendFrom::listener}}))
      ->capture_default_str();
  ping->add_option("--match-timeout-ms", o.match_timeout_ms, "Bound on the wait for the pong")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  ping->add_option("--reply-timeout-ms", o.reply_timeout_ms, "Bound on the wait for one echo")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  add_qos_options(ping, o.qos);

  int summary_domain = 200;
  std::string summary_run;
  double summary_timeout_s = 120.0;
  CLI::App* summary = app.add_subcommand(
      "summary", "Wait for the EpisodeSummary of a `pma run` and print its loop statistics (start it before the run)");
  summary->add_option("--domain,-d", summary_domain, "DDS domain id of the run")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  summary->add_option("--run", summary_run, "Run id (the scenario's name by default in pma run)")->required();
  summary->add_option("--timeout", summary_timeout_s, "Seconds to wait for the summary")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();

  CLI11_PARSE(app, argc, argv);
  try {
    if (pong->parsed()) return run_pong(pong_domain, pong_timeout_s, pong_qos);
    if (summary->parsed()) return run_summary(summary_domain, summary_run, summary_timeout_s);
    return run_ping(o);
  } catch (const std::exception& e) {
    std::cerr << "dds_pingpong: " << e.what() << '\n';
    return 1;
  }
}
