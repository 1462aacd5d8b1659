#pragma once
/// @file
/// The one place that touches Fast DDS entities: a participant with its transport, typed writers that validate
/// before writing, and typed readers that hand every valid sample to a callback. Participants (plant, controller,
/// injector, monitor, orchestrator) are built from these and contain no other DDS code.
///
/// QoS, by topic kind: every writer and reader takes all of its QoS from its kind's profile, pma_<kind>_writer or
/// pma_<kind>_reader of transport/qos_profiles.xml (built in, loaded once per process after the user's XML files,
/// so that a deployment may redefine a profile by name; docs/dds.md, "QoS"). All RELIABLE and TRANSIENT_LOCAL,
/// KEEP_LAST with a depth per instance (a run, or a participant for health):
///   stream  4096  state, reference, command: a reader that matches late still gets the run from its start;
///                 lockstep has one sample in flight, so nothing is ever overwritten unread.
///   queue     32  disturbance injections, gains updates: every request of a run reaches a late joiner.
///   latest     1  episode control, summary, acks, health: only the current state matters (a late joiner must
///                 not replay a START that a STOP replaced). Readers keep 4, so that an unregister arriving with
///                 the instance's last sample never replaces it unread.
/// Each writer holds at most 256 instances (resource_limits.max_instances), and KEEP_LAST keeps an instance's samples
/// for late joiners until it is unregistered (Writer::unregister). So whoever writes per-run instances unregisters
/// them when the run ends: the plant, the controller and the orchestrators do; a long-lived participant then
/// serves any number of consecutive runs in bounded memory (measured: 6000 back-to-back 5-step runs through one
/// plant and controller, flat RSS). A late joiner gets the runs still live, not the finished ones. An unregister
/// waits until every reader acknowledged the writer's history (a Fast DDS 2.9.1 bug otherwise; and on a `latest`
/// topic the unregister replaces the instance's one sample, which must have arrived first).
/// Known limit: with several runs live at once on one long-lived pair, a stress of 4 concurrent 5-step runs at a
/// time degraded after 800 to 4500 runs into GAP storms between the participants' receive threads (2.9.1 processes
/// a GAP sequence number by sequence number); one run at a time, as a tuning worker runs them, did not.
/// Writers use dynamic history memory, so the large bounded types cost only what a sample really holds; readers
/// use preallocated-with-realloc memory, the one pool of Fast DDS 2.9.1 that accepts an unregister (a change
/// without payload; docs/dds.md). Writers heartbeat every 5 ms, readers acknowledge a heartbeat at once.

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <iterator>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "runtime/source_id.hpp"
#include "transport/topics.hpp"
#include "transport/transport_options.hpp"

namespace pma::net {

/// Runs jobs (unregisters) in order on a thread of its own. Writer::unregister waits for the readers'
/// acknowledgments, which arrive on the participant's listener thread: a reader callback that waited for them itself
/// would only time out. Jobs still queued at destruction are dropped (deleting the writers frees everything).
class UnregisterQueue {
 public:
  UnregisterQueue() : thread_([this] { run(); }) {}
  ~UnregisterQueue() { stop(); }
  UnregisterQueue(const UnregisterQueue&) = delete;
  UnregisterQueue& operator=(const UnregisterQueue&) = delete;

  void post(std::function<void()> job) {
    {
      std::lock_guard lock(mutex_);
      if (stop_) return;
      jobs_.push_back(std::move(job));
    }
    wake_.notify_all();
  }

  /// Lets the job in progress finish, drops the others and ignores later posts; before the writers go away.
  void stop() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
      jobs_.clear();
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

 private:
  void run() {
    std::unique_lock lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return stop_ || !jobs_.empty(); });
      if (stop_) return;
      std::function<void()> job = std::move(jobs_.front());
      jobs_.pop_front();
      lock.unlock();
      job();
      lock.lock();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> jobs_;
  bool stop_ = false;
  std::thread thread_;  // last: starts once the members above exist
};

/// Lets a participant stop its reader callbacks before it takes itself apart: a callback may otherwise run on a
/// middleware thread while the members it uses are being destroyed (DdsNode deletes the entities last).
class CallbackGate {
 public:
  class Pass;
  bool enter() {
    std::lock_guard lock(mutex_);
    if (closed_) return false;
    ++in_flight_;
    return true;
  }
  void leave() {
    {
      std::lock_guard lock(mutex_);
      --in_flight_;
    }
    idle_.notify_all();
  }
  /// From now on callbacks return at once; waits for those in flight.
  void close() {
    std::unique_lock lock(mutex_);
    closed_ = true;
    idle_.wait(lock, [&] { return in_flight_ == 0; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable idle_;
  int in_flight_ = 0;
  bool closed_ = false;
};

/// One callback let through a gate (or no gate at all) for as long as it lives; false when the gate is closed.
class CallbackGate::Pass {
 public:
  explicit Pass(CallbackGate* gate) : gate_(gate), open_(gate == nullptr || gate->enter()) {}
  ~Pass() {
    if (gate_ != nullptr && open_) gate_->leave();
  }
  Pass(const Pass&) = delete;
  Pass& operator=(const Pass&) = delete;
  explicit operator bool() const { return open_; }

 private:
  CallbackGate* gate_;
  bool open_;
};

/// Counts matches of one endpoint and lets a thread wait for them.
class MatchCounter {
 public:
  void update(int current);
  [[nodiscard]] int count() const { return count_.load(); }
  /// True when at least n matches exist within the timeout.
  bool wait_for(int n, std::chrono::milliseconds timeout) const;

 private:
  std::atomic<int> count_{0};
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
};

template <class T>
class Writer final : public eprosima::fastdds::dds::DataWriterListener {
 public:
  Writer() = default;
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Writes one sample; false (never a silent drop) when the middleware refuses it.
  bool write(const T& sample) {
    if (writer_ == nullptr) return false;
    std::lock_guard lock(write_mutex_);
    return writer_->write(const_cast<T*>(&sample));
  }

  /// Unregisters the instance whose key fields are those of key_sample (its other fields are ignored): readers
  /// already matched get everything written before, then the instance's NOT_ALIVE state; once they all
  /// acknowledged it, the writer drops the instance's samples and frees its slot (max_instances), so a late joiner
  /// no longer gets them. False when there is nothing to unregister (an instance never written, or already
  /// unregistered: not worth a loud log) or the middleware refuses.
  ///
  /// Fast DDS 2.9.1 (StatefulWriter::check_acked_status) loops forever, holding the writer's lock, when an
  /// unregister is acknowledged in the same pass as older changes not yet acknowledged by every reader: the pass
  /// walks the history backwards and the removal of the instance's samples invalidates its iterator (measured: a
  /// plant spinning at 45 % CPU that never published again, after a few back-to-back runs). So the unregister is
  /// written only at a moment when every reader has acknowledged everything this writer wrote, with writes held off
  /// between that check and the unregister, one unregister at a time. This call waits for such a moment without
  /// holding writes off (a few ms: one heartbeat period); when none comes within kAcknowledgeWait (a reader that
  /// stopped answering, or a writer that never pauses), the unregister stays pending and is retried, oldest first,
  /// at the next call (still true: it will happen). Never call it from a reader callback (the acknowledgments
  /// arrive on that thread): post it to an UnregisterQueue.
  bool unregister(const T& key_sample) { return unregister_with(key_sample, false); }

  /// The same, for a writer that does not pause by itself (several runs writing it): holds off this writer's
  /// writes, from every thread, while it waits for the acknowledgments (a few ms). Only when no reader callback
  /// writes it: the callback would block the very thread that receives the acknowledgments.
  bool unregister_quiescing(const T& key_sample) { return unregister_with(key_sample, true); }

  /// True while an unregister_quiescing holds this writer's writes off: a reader callback that would write it then
  /// hands the write to a thread of its own instead (it would block the thread the acknowledgments arrive on).
  [[nodiscard]] bool writes_held() const { return writes_held_.load(); }

  [[nodiscard]] const MatchCounter& matches() const { return matches_; }
  /// The QoS the middleware holds for this writer: its topic kind's profile (docs/dds.md, "QoS").
  [[nodiscard]] eprosima::fastdds::dds::DataWriterQos qos() const { return writer_->get_qos(); }

  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& status) override {
    matches_.update(status.current_count);
  }

  static constexpr std::chrono::milliseconds kAcknowledgeWait{100};

 private:
  enum class Unregistered { now, later, refused };

  /// Whether this writer holds the instance (2.9.1's lookup_instance always answers HANDLE_NIL; get_key_value works).
  bool registered(const T& key_sample) {
    eprosima::fastdds::dds::InstanceHandle_t handle;
    if (!writer_->get_type()->getKey(const_cast<T*>(&key_sample), &handle, false)) return false;
    T holder;
    return writer_->get_key_value(&holder, handle) == ReturnCode_t::RETCODE_OK;
  }

  bool unregister_with(const T& key_sample, bool hold_writes) {
    if (writer_ == nullptr) return false;
    std::lock_guard serial(unregister_mutex_);
    if (!registered(key_sample)) return false;
    pending_.push_back(key_sample);
    bool refused = false;
    while (!pending_.empty()) {
      const Unregistered result = unregister_when_acknowledged(pending_.front(), hold_writes);
      if (result == Unregistered::later) break;
      if (result == Unregistered::refused && pending_.size() == 1) refused = true;  // this call's own instance
      pending_.pop_front();
    }
    return !refused;
  }

  Unregistered unregister_when_acknowledged(const T& key_sample, bool hold_writes) {
    using Clock = std::chrono::steady_clock;
    const auto deadline = Clock::now() + kAcknowledgeWait;
    std::unique_lock held(write_mutex_, std::defer_lock);
    struct Flag {
      std::atomic<bool>& flag;
      ~Flag() { flag.store(false); }
    };
    std::optional<Flag> holding;
    if (hold_writes) {
      writes_held_.store(true);  // before the lock: a callback that sees it false may still take the lock first
      holding.emplace(Flag{writes_held_});
      held.lock();
    }
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - Clock::now());
      if (left.count() <= 0) return Unregistered::later;
      writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(
          static_cast<int32_t>(left.count() / 1'000'000'000), static_cast<uint32_t>(left.count() % 1'000'000'000)));
      std::unique_lock checked(write_mutex_, std::defer_lock);
      if (!hold_writes) checked.lock();
      if (writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0, 0)) != ReturnCode_t::RETCODE_OK) {
        continue;  // a write came in between, or not acknowledged yet
      }
      const ReturnCode_t result =
          writer_->unregister_instance(const_cast<T*>(&key_sample), eprosima::fastdds::dds::HANDLE_NIL);
      if (result == ReturnCode_t::RETCODE_OK) return Unregistered::now;
      // Not registered (any more): nothing to do. Anything else (the writer's lock not had within its
      // max_blocking_time, ...) is worth another try: dropping it would leave the instance registered for good.
      return result == ReturnCode_t::RETCODE_PRECONDITION_NOT_MET || result == ReturnCode_t::RETCODE_BAD_PARAMETER
                 ? Unregistered::refused
                 : Unregistered::later;
    }
  }

  friend class DdsNode;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  MatchCounter matches_;
  std::mutex write_mutex_;  // no write between "all acknowledged" and the unregister
  std::atomic<bool> writes_held_{false};
  std::mutex unregister_mutex_;  // one unregister at a time (each must find the previous one acknowledged)
  std::deque<T> pending_;        // under unregister_mutex_; registered instances only, so at most max_instances
};

/// Who wrote a sample: the participant of its writer (the GUID prefix SampleInfo names), for a reader that must know
/// its sample's source (the plant takes claims and commands only from the participant that claimed the run).
struct SampleOrigin {
  std::array<std::uint8_t, 12> participant{};
  /// 24 hexadecimal digits, as DdsNode::guid writes a participant.
  [[nodiscard]] std::string participant_text() const;
  /// The cores' view of it: the participant's GUID prefix, compared and shown, never looked into.
  [[nodiscard]] SourceId source() const {
    SourceId id;
    std::copy(participant.begin(), participant.end(), id.bytes.begin());
    id.size = static_cast<std::uint8_t>(participant.size());
    return id;
  }
};

template <class T>
class Reader final : public eprosima::fastdds::dds::DataReaderListener {
 public:
  using Callback = std::function<void(const T&)>;
  using OriginCallback = std::function<void(const T&, const SampleOrigin&)>;
  explicit Reader(Callback callback) : callback_(std::move(callback)) {}
  explicit Reader(OriginCallback callback) : origin_callback_(std::move(callback)) {}
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  [[nodiscard]] const MatchCounter& matches() const { return matches_; }
  /// The QoS the middleware holds for this reader: its topic kind's profile (docs/dds.md, "QoS").
  [[nodiscard]] eprosima::fastdds::dds::DataReaderQos qos() const { return reader_->get_qos(); }
  /// Its writers' liveliness lease and its deadline per instance, from that QoS (docs/dds.md, "Lost peers").
  [[nodiscard]] std::chrono::nanoseconds lease() const {
    return std::chrono::nanoseconds(qos().liveliness().lease_duration.to_ns());
  }
  [[nodiscard]] std::chrono::nanoseconds deadline() const {
    return std::chrono::nanoseconds(qos().deadline().period.to_ns());
  }

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    const CallbackGate::Pass pass(gate_);
    if (!pass) return;
    eprosima::fastdds::dds::SampleInfo info;
    // valid_data is false for a change of instance state (an unregistered run): nothing for the callback.
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (origin_callback_) {
        SampleOrigin origin;
        const auto& prefix = info.sample_identity.writer_guid().guidPrefix.value;
        std::copy(std::begin(prefix), std::end(prefix), origin.participant.begin());
        origin_callback_(sample_, origin);
      } else {
        callback_(sample_);
      }
    }
  }
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override {
    matches_.update(status.current_count);
  }

  /// What a reader learns of its writers from the liveliness and deadline QoS (docs/dds.md, "Lost peers"): a writer
  /// gone (no longer alive: its participant left, or no sign of its life came within the lease, as when its process
  /// was killed or stalls; Fast DDS 2.9.1 reports both alike), and an instance (a run) that no writer wrote within
  /// the deadline, by its key fields. Set them before the peers matter.
  void on_writer_gone(std::function<void(const SampleOrigin&)> callback) {
    std::lock_guard lock(events_mutex_);
    writer_gone_ = std::move(callback);
  }
  void on_deadline_missed(std::function<void(const T& key)> callback) {
    std::lock_guard lock(events_mutex_);
    deadline_missed_ = std::move(callback);
  }

  void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                             const eprosima::fastdds::dds::LivelinessChangedStatus& status) override {
    const CallbackGate::Pass pass(gate_);
    if (!pass) return;
    // The handle of a writer is its GUID: its first 12 bytes are its participant's prefix.
    SampleOrigin origin;
    for (std::size_t i = 0; i < origin.participant.size(); ++i) {
      origin.participant[i] = status.last_publication_handle.value[i];
    }
    std::function<void(const SampleOrigin&)> call;
    {
      std::lock_guard lock(events_mutex_);
      if (status.alive_count_change < 0) call = writer_gone_;
    }
    if (call) call(origin);
  }

  void on_requested_deadline_missed(eprosima::fastdds::dds::DataReader* reader,
                                    const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& status) override {
    const CallbackGate::Pass pass(gate_);
    if (!pass) return;
    std::function<void(const T&)> call;
    {
      std::lock_guard lock(events_mutex_);
      call = deadline_missed_;
    }
    T key;
    if (call && reader->get_key_value(&key, status.last_instance_handle) == ReturnCode_t::RETCODE_OK) call(key);
  }

 private:
  friend class DdsNode;
  Callback callback_;
  OriginCallback origin_callback_;
  std::mutex events_mutex_;
  std::function<void(const SampleOrigin&)> writer_gone_;
  std::function<void(const T&)> deadline_missed_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  T sample_;  // reused: no allocation per sample once its sequences have grown
  MatchCounter matches_;
  CallbackGate* gate_ = nullptr;
};

/// One DomainParticipant with one publisher and one subscriber. Entities are deleted in the destructor.
class DdsNode {
 public:
  /// Its transports and discovery: the environment's profile choice (profile_choice, transport_options.hpp), else
  /// `transport`. Throws DdsError when that choice is wrong (the first node of a process checks it) or the
  /// participant cannot be created (and names the domain and the transport or profile). A non-empty
  /// `partition` puts every endpoint in that DDS partition: they match only endpoints of the same partition (a
  /// tuning worker keeps its private plant and controller traffic apart from the rest of the domain this way).
  DdsNode(int domain, const std::string& name, Transport transport, const std::string& partition = "");
  ~DdsNode();
  DdsNode(const DdsNode&) = delete;
  DdsNode& operator=(const DdsNode&) = delete;

  /// A writer of one topic of the table (topics.hpp). It lives as long as this node (the node deletes the DDS entity
  /// before its listener).
  template <class PubSubType>
  Writer<typename PubSubType::type>& make_writer(const Topic<PubSubType>& entry) {
    auto writer = std::make_shared<Writer<typename PubSubType::type>>();
    eprosima::fastdds::dds::Topic* t = topic(entry.name, new PubSubType());
    writer->writer_ = create_writer(t, entry.kind, writer.get());
    listeners_.push_back(writer);
    return *writer;
  }

  /// A reader of one topic of the table (topics.hpp). The callback runs on a middleware thread, one sample at a time
  /// per reader. Lives as long as this node.
  template <class PubSubType>
  Reader<typename PubSubType::type>& make_reader(const Topic<PubSubType>& entry,
                                                 typename Reader<typename PubSubType::type>::Callback callback) {
    return add_reader(entry, std::move(callback));
  }

  /// The same, for a callback that also gets each sample's origin (its writer's participant).
  template <class PubSubType>
  Reader<typename PubSubType::type>& make_reader_with_origin(
      const Topic<PubSubType>& entry, typename Reader<typename PubSubType::type>::OriginCallback callback) {
    return add_reader(entry, std::move(callback));
  }

  /// Stops every reader callback of this node for good, waiting for those in flight. A participant calls it first
  /// when it shuts down, before the state its callbacks use goes away (the entities are deleted only with the node).
  void close_callbacks() { gate_.close(); }

  [[nodiscard]] int domain() const { return domain_; }
  /// This participant's GUID prefix, as text (identifies the process on the wire).
  [[nodiscard]] std::string guid() const;

 private:
  template <class PubSubType, class AnyCallback>
  Reader<typename PubSubType::type>& add_reader(const Topic<PubSubType>& entry, AnyCallback callback) {
    auto reader = std::make_shared<Reader<typename PubSubType::type>>(std::move(callback));
    reader->gate_ = &gate_;
    eprosima::fastdds::dds::Topic* t = topic(entry.name, new PubSubType());
    reader->reader_ = create_reader(t, entry.kind, reader.get());
    listeners_.push_back(reader);
    return *reader;
  }

  eprosima::fastdds::dds::Topic* topic(const std::string& name, eprosima::fastdds::dds::TopicDataType* type);
  eprosima::fastdds::dds::DataWriter* create_writer(eprosima::fastdds::dds::Topic* topic, TopicKind kind,
                                                    eprosima::fastdds::dds::DataWriterListener* listener);
  eprosima::fastdds::dds::DataReader* create_reader(eprosima::fastdds::dds::Topic* topic, TopicKind kind,
                                                    eprosima::fastdds::dds::DataReaderListener* listener);

  /// Asserts the liveliness of every MANUAL_BY_TOPIC writer a quarter of its lease after the last time, until stopped
  /// (docs/dds.md, "Lost peers": Fast DDS 2.9.1 keeps an AUTOMATIC writer of a killed process alive while any
  /// other AUTOMATIC writer of the domain is).
  void assert_liveliness_loop();
  void stop_liveliness();

  int domain_;
  std::mutex liveliness_mutex_;
  std::condition_variable liveliness_wake_;
  std::vector<eprosima::fastdds::dds::DataWriter*> manual_writers_;  // under liveliness_mutex_
  std::chrono::nanoseconds assert_period_{std::chrono::nanoseconds::max()};
  bool liveliness_stop_ = false;
  std::thread liveliness_thread_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::vector<std::shared_ptr<void>> listeners_;  // freed only after every entity was deleted
  CallbackGate gate_;
};

}  // namespace pma::net
