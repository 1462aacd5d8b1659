#pragma once
/// @file
/// The one place that touches Fast DDS entities: a participant with its transport, typed writers that validate
/// before writing, and typed readers that hand every valid sample to a callback. Participants (plant, controller,
/// injector, monitor, orchestrator) are built from these and contain no other DDS code.
///
/// QoS, by topic kind (set explicitly: Fast DDS defaults differ between readers and writers); all RELIABLE and
/// TRANSIENT_LOCAL, KEEP_LAST with a depth per instance (a run, or a participant for health):
///   stream  4096  state, reference, command: a reader that matches late still gets the run from its start;
///                 lockstep has one sample in flight, so nothing is ever overwritten unread.
///   queue     32  disturbance injections, gains updates: every request of a run reaches a late joiner.
///   latest     1  episode control, summary, acks, health: only the current state matters (a late joiner must
///                 not replay a START that a STOP replaced).
/// All endpoints use dynamic history memory, so the large bounded types cost only what a sample really holds.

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

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <vector>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>

namespace pma::net {

/// How participants reach each other. `shm`: shared memory only (this machine, no network traffic at all);
/// `loopback`: UDP on 127.0.0.1 only; `network`: Fast DDS's built-in UDP + SHM on every interface (several
/// machines). When FASTRTPS_DEFAULT_PROFILES_FILE is set, its default participant profile is used instead.
enum class Transport { shm, loopback, network };
Transport parse_transport(std::string_view name);
std::string_view transport_name(Transport transport);

enum class TopicKind { stream, queue, latest };

/// Topic names (one place, so every participant agrees).
namespace topic {
inline constexpr const char* kState = "pma/plant_state";
inline constexpr const char* kReference = "pma/reference";
inline constexpr const char* kCommand = "pma/command";
inline constexpr const char* kDisturbance = "pma/disturbance";
inline constexpr const char* kDisturbanceAck = "pma/disturbance_ack";
inline constexpr const char* kGains = "pma/gains";
inline constexpr const char* kGainsAck = "pma/gains_ack";
inline constexpr const char* kEpisode = "pma/episode";
inline constexpr const char* kSummary = "pma/summary";
inline constexpr const char* kHealth = "pma/health";
inline constexpr const char* kStudy = "pma/study";
inline constexpr const char* kEvaluationRequest = "pma/evaluation_request";
inline constexpr const char* kEvaluationResult = "pma/evaluation_result";
inline constexpr const char* kWorkerStatus = "pma/worker_status";
}  // namespace topic

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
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
  bool write(const T& sample) { return writer_ != nullptr && writer_->write(const_cast<T*>(&sample)); }
  [[nodiscard]] const MatchCounter& matches() const { return matches_; }

  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& status) override {
    matches_.update(status.current_count);
  }

 private:
  friend class DdsNode;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  MatchCounter matches_;
};

template <class T>
class Reader final : public eprosima::fastdds::dds::DataReaderListener {
 public:
  using Callback = std::function<void(const T&)>;
  explicit Reader(Callback callback) : callback_(std::move(callback)) {}
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  [[nodiscard]] const MatchCounter& matches() const { return matches_; }

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) callback_(sample_);
    }
  }
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override {
    matches_.update(status.current_count);
  }

 private:
  Callback callback_;
  T sample_;  // reused: no allocation per sample once its sequences have grown
  MatchCounter matches_;
};

/// One DomainParticipant with one publisher and one subscriber. Entities are deleted in the destructor.
class DdsNode {
 public:
  /// Throws DdsError when the participant cannot be created (and names the domain and transport).
  DdsNode(int domain, const std::string& name, Transport transport);
  ~DdsNode();
  DdsNode(const DdsNode&) = delete;
  DdsNode& operator=(const DdsNode&) = delete;

  /// The writer lives as long as this node (the node deletes the DDS entity before its listener).
  template <class PubSubType>
  Writer<typename PubSubType::type>& make_writer(const std::string& topic_name, TopicKind kind) {
    auto writer = std::make_shared<Writer<typename PubSubType::type>>();
    eprosima::fastdds::dds::Topic* t = topic(topic_name, new PubSubType());
    writer->writer_ = create_writer(t, kind, writer.get());
    listeners_.push_back(writer);
    return *writer;
  }

  /// The callback runs on a middleware thread, one sample at a time per reader. Lives as long as this node.
  template <class PubSubType>
  Reader<typename PubSubType::type>& make_reader(const std::string& topic_name, TopicKind kind,
                                                 typename Reader<typename PubSubType::type>::Callback callback) {
    auto reader = std::make_shared<Reader<typename PubSubType::type>>(std::move(callback));
    eprosima::fastdds::dds::Topic* t = topic(topic_name, new PubSubType());
    create_reader(t, kind, reader.get());
    listeners_.push_back(reader);
    return *reader;
  }

  [[nodiscard]] int domain() const { return domain_; }
  /// This participant's GUID prefix, as text (identifies the process on the wire).
  [[nodiscard]] std::string guid() const;

 private:
  eprosima::fastdds::dds::Topic* topic(const std::string& name, eprosima::fastdds::dds::TopicDataType* type);
  eprosima::fastdds::dds::DataWriter* create_writer(eprosima::fastdds::dds::Topic* topic, TopicKind kind,
                                                    eprosima::fastdds::dds::DataWriterListener* listener);
  eprosima::fastdds::dds::DataReader* create_reader(eprosima::fastdds::dds::Topic* topic, TopicKind kind,
                                                    eprosima::fastdds::dds::DataReaderListener* listener);

  int domain_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::vector<std::shared_ptr<void>> listeners_;  // freed only after every entity was deleted
};

}  // namespace pma::net
