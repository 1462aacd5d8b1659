#include "transport/dds_node.hpp"

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/ChainingTransport.h>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>
#include <fastdds/rtps/transport/TransportInterface.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <tinyxml2.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>

#include <charconv>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <iomanip>
#include <mutex>
#include <random>
#include <regex>
#include <sstream>
#include <thread>

#include "transport/qos_profiles.hpp"
#include "transport/shm_reclaim.hpp"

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

std::chrono::microseconds emulated_latency() {
  const char* text = std::getenv(kEmulatedLatencyEnv);
  if (text == nullptr || *text == '\0') return std::chrono::microseconds(0);
  const std::string_view value(text);
  long us = -1;
  const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), us);
  if (error != std::errc() || end != value.data() + value.size() || us < 0 || us > kMaxEmulatedLatencyUs) {
    throw DdsError(std::string(kEmulatedLatencyEnv) + ": expected microseconds, an integer from 0 to " +
                   std::to_string(kMaxEmulatedLatencyUs) + ", got '" + std::string(value) + "'");
  }
  return std::chrono::microseconds(us);
}

void set_emulated_latency(std::chrono::microseconds latency) {
  ::setenv(kEmulatedLatencyEnv, std::to_string(latency.count()).c_str(), 1);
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

namespace rtps = eprosima::fastdds::rtps;

/// Wraps a transport and delays what it receives, as a link would (see emulated_latency): a received message is
/// copied into a queue and handed on by the transport's own delivery thread once `latency` has passed since it
/// arrived, in arrival order (so delays do not add up behind each other). Sends are untouched.
class DelayedTransport final : public rtps::ChainingTransport {
 public:
  struct Descriptor final : rtps::ChainingTransportDescriptor {
    Descriptor(std::shared_ptr<rtps::TransportDescriptorInterface> low, std::chrono::microseconds l)
        : ChainingTransportDescriptor(std::move(low)), latency(l) {}
    rtps::TransportInterface* create_transport() const override { return new DelayedTransport(*this); }
    std::chrono::microseconds latency;
  };

  explicit DelayedTransport(const Descriptor& d) : ChainingTransport(d), descriptor_(d) {}
  ~DelayedTransport() override {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
      queue_.clear();
    }
    changed_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  DelayedTransport(const DelayedTransport&) = delete;
  DelayedTransport& operator=(const DelayedTransport&) = delete;

  rtps::TransportDescriptorInterface* get_configuration() override { return &descriptor_; }

  bool send(eprosima::fastrtps::rtps::SenderResource* low, const eprosima::fastrtps::rtps::octet* buffer, uint32_t size,
            eprosima::fastrtps::rtps::LocatorsIterator* begin, eprosima::fastrtps::rtps::LocatorsIterator* end,
            const std::chrono::steady_clock::time_point& timeout) override {
    return low->send(buffer, size, begin, end, timeout);
  }

  void receive(rtps::TransportReceiverInterface* next, const eprosima::fastrtps::rtps::octet* buffer, uint32_t size,
               const eprosima::fastrtps::rtps::Locator_t& local,
               const eprosima::fastrtps::rtps::Locator_t& remote) override {
    {
      std::lock_guard lock(mutex_);
      if (stop_) return;
      if (!thread_.joinable()) thread_ = std::thread([this] { deliver(); });
      queue_.push_back(Message{std::chrono::steady_clock::now() + descriptor_.latency, next, local, remote,
                               std::vector<eprosima::fastrtps::rtps::octet>(buffer, buffer + size)});
    }
    changed_.notify_all();
  }

  /// The channel's receiver goes away with it: its queued messages are dropped, and one being handed on finishes
  /// first.
  bool CloseInputChannel(const eprosima::fastrtps::rtps::Locator_t& locator) override {
    {
      std::lock_guard lock(mutex_);
      std::erase_if(queue_, [&](const Message& m) { return m.local == locator; });
    }
    { std::lock_guard wait_for_delivery(delivering_); }
    return ChainingTransport::CloseInputChannel(locator);
  }

 private:
  struct Message {
    std::chrono::steady_clock::time_point due;
    rtps::TransportReceiverInterface* next;
    eprosima::fastrtps::rtps::Locator_t local;
    eprosima::fastrtps::rtps::Locator_t remote;
    std::vector<eprosima::fastrtps::rtps::octet> bytes;
  };

  void deliver() {
    std::unique_lock lock(mutex_);
    for (;;) {
      changed_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      const auto due = queue_.front().due;
      if (std::chrono::steady_clock::now() < due) {
        changed_.wait_until(lock, due, [&] { return stop_; });
        continue;  // the queue may have changed meanwhile (a channel closed)
      }
      std::lock_guard delivering(delivering_);  // taken before the queue lock is released
      Message m = std::move(queue_.front());
      queue_.pop_front();
      lock.unlock();
      m.next->OnDataReceived(m.bytes.data(), static_cast<uint32_t>(m.bytes.size()), m.local, m.remote);
      lock.lock();
    }
  }

  Descriptor descriptor_;
  std::mutex mutex_;
  std::mutex delivering_;
  std::condition_variable changed_;
  std::deque<Message> queue_;
  bool stop_ = false;
  std::thread thread_;
};

eprosima::fastrtps::rtps::Locator_t udp_locator(eprosima::fastrtps::rtps::octet a, eprosima::fastrtps::rtps::octet b,
                                                eprosima::fastrtps::rtps::octet c, eprosima::fastrtps::rtps::octet d) {
  eprosima::fastrtps::rtps::Locator_t locator;  // UDPv4, port 0
  eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, a, b, c, d);
  return locator;
}

/// A shared-memory data locator of this machine (the transport itself writes its host id) on a port number that no
/// process uses or used since /dev/shm was last cleaned: random, above every RTPS well-known port (at most
/// 7400 + 250 x 232 + 249 < 65 536), and without a port file. A restarted participant then never takes over the port
/// of the one it replaces, which its peers' transports still hold open, unlinked (docs/dds.md).
eprosima::fastrtps::rtps::Locator_t shm_data_locator(const rtps::SharedMemTransportDescriptor& shm) {
  const std::unique_ptr<rtps::TransportInterface> transport(shm.create_transport());  // not initialised: opens nothing
  eprosima::fastrtps::rtps::LocatorList_t locators;
  transport->getDefaultUnicastLocators(locators, 0);
  if (locators.size() != 1) throw DdsError("DDS: the shared-memory transport gave no data locator");
  eprosima::fastrtps::rtps::Locator_t locator = *locators.begin();
  std::random_device random;
  std::uniform_int_distribution<std::uint32_t> port(kShmDataPortMin, kShmDataPortMax);
  for (int attempt = 0; attempt < 32; ++attempt) {
    locator.port = port(random);
    std::error_code error;
    if (!std::filesystem::exists("/dev/shm/fastrtps_port" + std::to_string(locator.port), error) && !error) {
      return locator;
    }
  }
  throw DdsError("DDS: no free shared-memory port number in /dev/shm after 32 random tries");
}

/// A discovery-server client of exactly these servers (kDiscoveryServerEnv's syntax, checked by profile_choice):
/// Fast DDS 2.9.1 applies the variable itself only to SIMPLE discovery over its built-in transports.
void use_discovery_servers(fdds::DomainParticipantQos& qos, const std::string& servers) {
  if (servers.empty()) return;
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  discovery.m_DiscoveryServers.clear();
  if (!rtps::load_environment_server_info(servers, discovery.m_DiscoveryServers)) {
    throw DdsError(std::string(kDiscoveryServerEnv) + ": cannot parse '" + servers + "'");
  }
  discovery.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
}

fdds::DomainParticipantQos builtin_participant_qos(fdds::DomainParticipantQos qos, Transport transport,
                                                   std::chrono::microseconds latency) {
  // Discovery that recovers fast when an announcement is lost (seen on loaded 2-core machines): more initial
  // announcements, then one per second instead of every 3 s; a vanished participant is dropped after 10 s.
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  discovery.initial_announcements.count = 10;
  discovery.initial_announcements.period = eprosima::fastrtps::Duration_t(0, 50'000'000);
  discovery.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(1, 0);
  discovery.leaseDuration = eprosima::fastrtps::Duration_t(10, 0);
  if (latency.count() > 0 && transport == Transport::shm) {
    // Fast DDS 2.9.1 does not recognise a wrapped shared-memory transport as one (discovery finds no peer).
    throw DdsError(std::string(kEmulatedLatencyEnv) +
                   " (--emulate-latency) emulates a network link: use --transport loopback or network, not shm");
  }
  if (transport == Transport::network && latency.count() == 0) return qos;
  qos.transport().use_builtin_transports = false;
  if (transport == Transport::shm) {
    // Data over shared memory, on a port number of this participant's own; discovery over UDP on 127.0.0.1. Fast
    // DDS 2.9.1's shared discovery port and a reused data port stop working after a peer is killed under load
    // (docs/dds.md, "Shared memory and killed peers").
    auto shm = std::make_shared<rtps::SharedMemTransportDescriptor>();
    shm->segment_size(2 * 1024 * 1024);
    qos.transport().user_transports.push_back(shm);
    auto udp = std::make_shared<rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    qos.transport().user_transports.push_back(udp);
    auto& builtin = qos.wire_protocol().builtin;
    builtin.metatrafficUnicastLocatorList.push_back(udp_locator(127, 0, 0, 1));      // port 0: Fast DDS's well-known
    builtin.metatrafficMulticastLocatorList.push_back(udp_locator(239, 255, 0, 1));  // ports of the domain
    qos.wire_protocol().default_unicast_locator_list.push_back(shm_data_locator(*shm));
    return qos;
  }
  // loopback, or network with an emulated latency: UDP only (processes on one machine then talk over UDP too).
  std::shared_ptr<rtps::TransportDescriptorInterface> udp = [&] {
    auto d = std::make_shared<rtps::UDPv4TransportDescriptor>();
    if (transport == Transport::loopback) d->interfaceWhiteList.emplace_back("127.0.0.1");
    return d;
  }();
  if (latency.count() > 0) udp = std::make_shared<DelayedTransport::Descriptor>(udp, latency);
  qos.transport().user_transports.push_back(udp);
  return qos;
}

/// The participant profile when the choice names one (the XML then decides transports and discovery), else the
/// built-in transport; discovery servers on top of either.
fdds::DomainParticipantQos participant_qos(const std::string& name, Transport transport, const ProfileChoice& choice) {
  fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
  const std::chrono::microseconds latency = emulated_latency();
  fdds::DomainParticipantQos qos;
  if (!choice.participant_profile.empty()) {
    if (latency.count() > 0) {
      throw DdsError(std::string(kEmulatedLatencyEnv) + " (--emulate-latency) cannot be combined with participant " +
                     "profile " + choice.participant_profile + " of " + choice.file +
                     ": the XML profile decides the transports");
    }
    if (factory->get_participant_qos_from_profile(choice.participant_profile, qos) != ReturnCode_t::RETCODE_OK) {
      throw DdsError(choice.file + ": Fast DDS has no participant profile " + choice.participant_profile);
    }
  } else {
    qos = builtin_participant_qos(factory->get_default_participant_qos(), transport, latency);
  }
  qos.name(name);
  use_discovery_servers(qos, choice.discovery_servers);
  return qos;
}

/// Whether Fast DDS holds a data_writer (writer) or data_reader profile of this name, from whichever XML.
bool profile_defined(const char* name, bool writer) {
  namespace xml = eprosima::fastrtps::xmlparser;
  if (writer) {
    eprosima::fastrtps::PublisherAttributes attributes;
    return xml::XMLProfileManager::fillPublisherAttributes(name, attributes, false) == xml::XMLP_ret::XML_OK;
  }
  eprosima::fastrtps::SubscriberAttributes attributes;
  return xml::XMLProfileManager::fillSubscriberAttributes(name, attributes, false) == xml::XMLP_ret::XML_OK;
}

/// Loads the shipped profiles (qos_profiles.hpp) after the user's XML files: Fast DDS 2.9.1 keeps the first
/// definition of a profile name, so a deployment's own pma_<kind>_writer / _reader wins, and the shipped ones it
/// redefines are left out (loading them would only log an error). Fails loudly where 2.9.1 would only log: a text
/// that does not parse, a missing profile, a profile Fast DDS did not take.
void load_shipped_profiles() {
  fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
  // The user's file is loaded by profile_choice already; this adds DEFAULT_FASTRTPS_PROFILES.xml when no file is set.
  factory->load_profiles();
  // No intra-process delivery, whatever a user's XML says: in 2.9.1 a write from a reader's callback to a writer
  // that a reader of the same process matched can deadlock with that writer's heartbeat or liveliness assertion
  // (docs/dds.md, "Intra-process delivery"). Samples between entities of one process then go over the transport.
  eprosima::fastrtps::LibrarySettingsAttributes library =
      eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings();
  library.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(library);
  const std::string source = "transport/qos_profiles.xml (built into the program)";
  const std::string_view text = shipped_qos_profiles();
  tinyxml2::XMLDocument document;
  if (document.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    throw DdsError(source + ": " + document.ErrorStr());
  }
  tinyxml2::XMLElement* profiles =
      document.RootElement() == nullptr ? nullptr : document.RootElement()->FirstChildElement("profiles");
  if (profiles == nullptr) throw DdsError(source + ": no <dds><profiles> element");
  struct Profile {
    const char* name;
    bool writer;
  };
  std::vector<Profile> wanted;
  for (const TopicKind kind : {TopicKind::stream, TopicKind::queue, TopicKind::latest}) {
    wanted.push_back({writer_profile(kind), true});
    wanted.push_back({reader_profile(kind), false});
  }
  int left = 0;
  for (const Profile& p : wanted) {
    const char* tag = p.writer ? "data_writer" : "data_reader";
    tinyxml2::XMLElement* element = profiles->FirstChildElement(tag);
    while (element != nullptr && !element->Attribute("profile_name", p.name)) {
      element = element->NextSiblingElement(tag);
    }
    if (element == nullptr) throw DdsError(source + ": no <" + tag + " profile_name=\"" + p.name + "\">");
    if (profile_defined(p.name, p.writer)) {
      profiles->DeleteChild(element);
    } else {
      ++left;
    }
  }
  if (left > 0) {
    tinyxml2::XMLPrinter printer;
    document.Print(&printer);
    if (factory->load_XML_profiles_string(printer.CStr(), std::strlen(printer.CStr())) != ReturnCode_t::RETCODE_OK) {
      throw DdsError(source + ": Fast DDS refused it (its log above says why)");
    }
  }
  for (const Profile& p : wanted) {
    if (!profile_defined(p.name, p.writer)) {
      throw DdsError(source + ": Fast DDS did not take profile " + p.name + " (its log above says why)");
    }
  }
}

/// Once per process, before the first participant (whose creation would load the user's files itself): the user's
/// choice, checked, then the shipped profiles. A failure is remembered and thrown again by every later node.
const ProfileChoice& load_qos_profiles() {
  struct Loaded {
    ProfileChoice choice;
    std::string error;
  };
  static const Loaded loaded = [] {
    Loaded l;
    try {
      l.choice = profile_choice();
      load_shipped_profiles();
    } catch (const DdsError& e) {
      l.error = e.what();
    }
    return l;
  }();
  if (!loaded.error.empty()) throw DdsError(loaded.error);
  return loaded.choice;
}

}  // namespace

DdsNode::DdsNode(int domain, const std::string& name, Transport transport, const std::string& partition)
    : domain_(domain) {
  fdds::Log::SetVerbosity(fdds::Log::Error);
  // 2.9.1 reports as an error that a reader's deadline timer found no instance left to watch (every run of the stream
  // ended): nothing is wrong then, and a long-lived service would print it after each run.
  fdds::Log::SetErrorStringFilter(std::regex("^(?!Could not set next deadline in the history)"));
  reclaim_stale_shm();  // what killed processes left in /dev/shm would pile up otherwise (docs/dds.md)
  const ProfileChoice& choice = load_qos_profiles();
  fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
  // 2.9.1: a participant listener with data_on_readers swallows reader data; we install none.
  participant_ =
      factory->create_participant(static_cast<fdds::DomainId_t>(domain), participant_qos(name, transport, choice));
  if (participant_ == nullptr) {
    throw DdsError("DDS: cannot create a participant on domain " + std::to_string(domain) + " with " +
                   (choice.participant_profile.empty()
                        ? "transport " + std::string(transport_name(transport))
                        : "participant profile " + choice.participant_profile + " of " + choice.file));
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
  stop_liveliness();
  if (participant_ == nullptr) return;
  // Fast DDS 2.9.1 releases a writer's samples on deletion without its lock while the writer's periodic heartbeat
  // may still walk that history; a heartbeat that sees a released sample spins forever (upstream fix #4076, not in
  // Debian 12's 2.9.1). Emptying each history first, under the writer's lock, leaves the deletion nothing to race.
  if (publisher_ != nullptr) {
    std::vector<fdds::DataWriter*> writers;
    publisher_->get_datawriters(writers);
    for (fdds::DataWriter* w : writers) {
      std::size_t removed = 0;
      w->clear_history(&removed);
    }
  }
  // Stop callbacks first: listeners must outlive their entities.
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

std::string DdsNode::guid() const {
  SampleOrigin self;
  const auto& prefix = participant_->guid().guidPrefix.value;
  std::copy(std::begin(prefix), std::end(prefix), self.participant.begin());
  return self.participant_text();
}

std::string SampleOrigin::participant_text() const {
  constexpr char kDigits[] = "0123456789abcdef";
  std::string text;
  for (const std::uint8_t b : participant) {
    text += kDigits[b >> 4];
    text += kDigits[b & 0xf];
  }
  return text;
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

// Every QoS value of an endpoint is its kind's profile's (qos_profiles.xml; Fast DDS 2.9.1's XML expresses them all).
fdds::DataWriter* DdsNode::create_writer(fdds::Topic* t, TopicKind kind, fdds::DataWriterListener* listener) {
  fdds::DataWriterQos qos;
  if (publisher_->get_datawriter_qos_from_profile(writer_profile(kind), qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(std::string("DDS: no QoS profile ") + writer_profile(kind) + " for a writer on " + t->get_name());
  }
  fdds::DataWriter* w = publisher_->create_datawriter(t, qos, listener);
  if (w == nullptr) throw DdsError("DDS: cannot create a writer on " + t->get_name());
  if (qos.liveliness().kind == fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS &&
      qos.liveliness().lease_duration != eprosima::fastrtps::c_TimeInfinite) {
    std::lock_guard lock(liveliness_mutex_);
    manual_writers_.push_back(w);
    assert_period_ = std::min(assert_period_, std::chrono::nanoseconds(qos.liveliness().lease_duration.to_ns() / 4));
    if (!liveliness_thread_.joinable()) liveliness_thread_ = std::thread([this] { assert_liveliness_loop(); });
    liveliness_wake_.notify_all();
  }
  return w;
}

void DdsNode::assert_liveliness_loop() {
  std::unique_lock lock(liveliness_mutex_);
  while (!liveliness_stop_) {
    for (fdds::DataWriter* w : manual_writers_) w->assert_liveliness();
    liveliness_wake_.wait_for(lock, assert_period_, [this] { return liveliness_stop_; });
  }
}

void DdsNode::stop_liveliness() {
  {
    std::lock_guard lock(liveliness_mutex_);
    liveliness_stop_ = true;
  }
  liveliness_wake_.notify_all();
  if (liveliness_thread_.joinable()) liveliness_thread_.join();
}

fdds::DataReader* DdsNode::create_reader(fdds::Topic* t, TopicKind kind, fdds::DataReaderListener* listener) {
  fdds::DataReaderQos qos;
  if (subscriber_->get_datareader_qos_from_profile(reader_profile(kind), qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(std::string("DDS: no QoS profile ") + reader_profile(kind) + " for a reader on " + t->get_name());
  }
  fdds::DataReader* r = subscriber_->create_datareader(t, qos, listener);
  if (r == nullptr) throw DdsError("DDS: cannot create a reader on " + t->get_name());
  return r;
}

}  // namespace pma::net
