#include "common/dds/dds_node.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include <cstdlib>
#include <iomanip>
#include <sstream>

namespace pma::net {

namespace fdds = eprosima::fastdds::dds;

Transport parse_transport(std::string_view name) {
  if (name == "shm") return Transport::shm;
  if (name == "loopback") return Transport::loopback;
  if (name == "network") return Transport::network;
  throw std::invalid_argument("transport: expected shm | loopback | network, got '" + std::string(name) + "'");
}

std::string_view transport_name(Transport transport) {
  switch (transport) {
    case Transport::shm: return "shm";
    case Transport::loopback: return "loopback";
    case Transport::network: return "network";
  }
  return "?";
}

void MatchCounter::update(int current) {
  {
    std::lock_guard lock(mutex_);
    count_.store(current);
  }
  changed_.notify_all();
}

bool MatchCounter::wait_for(int n, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] { return count_.load() >= n; });
}

namespace {

fdds::DomainParticipantQos participant_qos(const std::string& name, Transport transport) {
  fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
  qos.name(name);
  if (std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE") != nullptr) return qos;  // deployment: the XML decides
  // Discovery that recovers fast when an announcement is lost (seen on loaded 2-core machines): more initial
  // announcements, then one per second instead of every 3 s; a vanished participant is dropped after 10 s.
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  discovery.initial_announcements.count = 10;
  discovery.initial_announcements.period = eprosima::fastrtps::Duration_t(0, 50'000'000);
  discovery.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(1, 0);
  discovery.leaseDuration = eprosima::fastrtps::Duration_t(10, 0);
  if (transport == Transport::network) return qos;
  qos.transport().use_builtin_transports = false;
  if (transport == Transport::shm) {
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    shm->segment_size(2 * 1024 * 1024);
    qos.transport().user_transports.push_back(shm);
  } else {
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    qos.transport().user_transports.push_back(udp);
  }
  return qos;
}

/// `latest` keeps one sample per instance in the writer (what a late joiner gets), but 4 in a reader: a sample and
/// the unregister that ends its instance can reach the reader before its callback takes them (the middleware
/// hands changes over in order, several at once after a repair), and with one the unregister would replace the
/// sample unread (the likely cause of a summary an orchestrator missed once, on a loaded machine). The callback
/// takes them in order.
template <class Qos>
void apply_history(Qos& qos, TopicKind kind, bool reader) {
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  const int depth = kind == TopicKind::stream ? 4096 : kind == TopicKind::queue ? 32 : reader ? 4 : 1;
  qos.history().depth = depth;
  qos.resource_limits().max_instances = 256;
  qos.resource_limits().max_samples_per_instance = depth;
  qos.resource_limits().max_samples = 256 * depth;
  qos.resource_limits().allocated_samples = 16;
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
}

}  // namespace

DdsNode::DdsNode(int domain, const std::string& name, Transport transport, const std::string& partition)
    : domain_(domain) {
  fdds::Log::SetVerbosity(fdds::Log::Error);
  fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
  // 2.9.1: a participant listener with data_on_readers swallows reader data; we install none.
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain), participant_qos(name, transport));
  if (participant_ == nullptr) {
    throw DdsError("DDS: cannot create a participant on domain " + std::to_string(domain) + " with transport " +
                   std::string(transport_name(transport)));
  }
  fdds::PublisherQos pqos = fdds::PUBLISHER_QOS_DEFAULT;
  fdds::SubscriberQos sqos = fdds::SUBSCRIBER_QOS_DEFAULT;
  if (!partition.empty()) {
    pqos.partition().push_back(partition.c_str());
    sqos.partition().push_back(partition.c_str());
  }
  publisher_ = participant_->create_publisher(pqos);
  subscriber_ = participant_->create_subscriber(sqos);
  if (publisher_ == nullptr || subscriber_ == nullptr) throw DdsError("DDS: cannot create publisher/subscriber");
}

DdsNode::~DdsNode() {
  if (participant_ == nullptr) return;
  // Stop callbacks first: listeners must outlive their entities.
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

std::string DdsNode::guid() const {
  std::ostringstream s;
  for (const auto b : participant_->guid().guidPrefix.value) s << std::hex << std::setw(2) << std::setfill('0') << int(b);
  return s.str();
}

fdds::Topic* DdsNode::topic(const std::string& name, fdds::TopicDataType* type) {
  fdds::TypeSupport support(type);
  if (const auto it = topics_.find(name); it != topics_.end()) return it->second;
  if (support.register_type(participant_) != ReturnCode_t::RETCODE_OK &&
      participant_->find_type(support.get_type_name()).empty()) {
    throw DdsError("DDS: cannot register type " + support.get_type_name());
  }
  fdds::Topic* t = participant_->create_topic(name, support.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw DdsError("DDS: cannot create topic " + name);
  topics_.emplace(name, t);
  return t;
}

fdds::DataWriter* DdsNode::create_writer(fdds::Topic* t, TopicKind kind, fdds::DataWriterListener* listener) {
  fdds::DataWriterQos qos = publisher_->get_default_datawriter_qos();
  apply_history(qos, kind, false);
  // Fast resend of lost fragments (FASTDDS_NOTES: the default heartbeat stalls reliable writers for seconds).
  qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 5'000'000);
  fdds::DataWriter* w = publisher_->create_datawriter(t, qos, listener);
  if (w == nullptr) throw DdsError("DDS: cannot create a writer on " + t->get_name());
  return w;
}

fdds::DataReader* DdsNode::create_reader(fdds::Topic* t, TopicKind kind, fdds::DataReaderListener* listener) {
  fdds::DataReaderQos qos = subscriber_->get_default_datareader_qos();
  apply_history(qos, kind, true);
  // 2.9.1: a reader with a dynamic payload pool cannot store a change without payload, which is what an unregister
  // (or dispose) is on the wire; it refuses it without acknowledging ("Problem copying CacheChange, received data
  // is: 0 bytes"), the writer resends it forever and every later sample of that writer is stuck behind it. The
  // preallocated-with-realloc pool stores it (measured: the reader then gets the NOT_ALIVE sample and goes on).
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  // Acknowledge a heartbeat at once (default: after 5 ms): an unregister waits for every reader's acknowledgment,
  // and a finished run's unregisters are on the path to the next run (net::Writer::unregister).
  qos.reliable_reader_qos().times.heartbeatResponseDelay = eprosima::fastrtps::Duration_t(0, 0);
  fdds::DataReader* r = subscriber_->create_datareader(t, qos, listener);
  if (r == nullptr) throw DdsError("DDS: cannot create a reader on " + t->get_name());
  return r;
}

}  // namespace pma::net
