// The shipped Fast DDS profiles (profiles/*.xml) load and hold what their headers say, and ROS_DISCOVERY_SERVER
// makes a participant a discovery-server client that finds its peers through the server only. Each case runs in a
// process of its own: profiles load once per process.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <gtest/gtest.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "process/child_process.hpp"
#include "transport/dds_node.hpp"

namespace pma::net {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastdds::rtps;
using namespace std::chrono_literals;

// Domain ids: 116 and 117 for this file. The discovery server listens on 6000 + 116 (below every RTPS port).
constexpr int kDomain = 116;
constexpr int kNoServerDomain = 117;
constexpr int kServerPort = 6000 + kDomain;

std::string shipped(const char* name) {
  std::string path = PMA_SOURCE_DIR;
  path.append("/profiles/").append(name).append(".xml");
  return path;
}

int fail(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "%s %s\n", what, detail.c_str());
  return 1;
}

/// The participant QoS that the file's default profile gives, through profile_choice as a participant gets it.
fdds::DomainParticipantQos default_profile_qos(const std::string& file, std::string* name) {
  ::setenv(kProfilesFileEnv, file.c_str(), 1);
  ::setenv("SKIP_DEFAULT_XML_FILE", "1", 1);
  const ProfileChoice choice = profile_choice();
  *name = choice.participant_profile;
  fdds::DomainParticipantQos qos;
  if (fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
          choice.participant_profile, qos) != ReturnCode_t::RETCODE_OK) {
    std::fprintf(stderr, "no participant profile %s\n", choice.participant_profile.c_str());
    std::_Exit(1);
  }
  return qos;
}

template <class Descriptor>
int count_of(const fdds::DomainParticipantQos& qos) {
  int n = 0;
  for (const auto& t : qos.transport().user_transports) n += dynamic_cast<const Descriptor*>(t.get()) != nullptr;
  return n;
}

/// The announcements of the program's own discovery (docs/dds.md, "Transports"), which profiles without a server
/// repeat: with Fast DDS's defaults a newcomer across hosts often heard a peer after `pma start`'s 2 s window.
int check_announcements(const fdds::DomainParticipantQos& qos) {
  using eprosima::fastrtps::Duration_t;
  const auto& discovery = qos.wire_protocol().builtin.discovery_config;
  if (!(discovery.leaseDuration_announcementperiod == Duration_t(1, 0))) return fail("not one announcement a second");
  if (discovery.initial_announcements.count != 10 ||
      !(discovery.initial_announcements.period == Duration_t(0, 50'000'000))) {
    return fail("not 10 initial announcements 50 ms apart");
  }
  if (!(discovery.leaseDuration == Duration_t(10, 0))) return fail("not a 10 s lease");
  return 0;
}

int check_local() {
  std::string name;
  const auto qos = default_profile_qos(shipped("local"), &name);
  if (name != "pma_local") return fail("default profile", name);
  if (qos.transport().use_builtin_transports) return fail("built-in transports on");
  if (count_of<rtps::SharedMemTransportDescriptor>(qos) != 1 || count_of<rtps::UDPv4TransportDescriptor>(qos) != 1) {
    return fail("not one shared-memory and one UDP transport");
  }
  return 0;
}

int check_udp_only() {
  std::string name;
  const auto qos = default_profile_qos(shipped("udp_only"), &name);
  if (name != "pma_udp_only") return fail("default profile", name);
  if (qos.transport().use_builtin_transports || qos.transport().user_transports.size() != 1 ||
      count_of<rtps::UDPv4TransportDescriptor>(qos) != 1) {
    return fail("not UDP only");
  }
  if (check_announcements(qos) != 0) return 1;
  fdds::DomainParticipantQos loopback;
  fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile("pma_udp_loopback", loopback);
  const auto* udp =
      dynamic_cast<const rtps::UDPv4TransportDescriptor*>(loopback.transport().user_transports.at(0).get());
  if (udp == nullptr || udp->interfaceWhiteList.size() != 1 || udp->interfaceWhiteList[0] != "127.0.0.1") {
    return fail("pma_udp_loopback is not UDP on 127.0.0.1");
  }
  return 0;
}

int check_discovery_client() {
  std::string name;
  const auto qos = default_profile_qos(shipped("discovery_client"), &name);
  if (name != "pma_discovery_client") return fail("default profile", name);
  const auto& discovery = qos.wire_protocol().builtin.discovery_config;
  if (discovery.discoveryProtocol != eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT) return fail("no client");
  if (discovery.m_DiscoveryServers.size() != 1) return fail("not one server");
  const auto& server = discovery.m_DiscoveryServers.front();
  if (server.metatrafficUnicastLocatorList.size() != 1 || server.metatrafficUnicastLocatorList.begin()->port != 11811) {
    return fail("the server is not on port 11811");
  }
  // The prefix of `fastdds discovery -i 0`, so that the file and ROS_DISCOVERY_SERVER name the same server.
  eprosima::fastdds::rtps::RemoteServerList_t from_variable;
  eprosima::fastdds::rtps::load_environment_server_info("127.0.0.1:11811", from_variable);
  if (from_variable.size() != 1 || !(from_variable.front().guidPrefix == server.guidPrefix)) {
    return fail("the server's prefix is not that of server id 0");
  }
  return 0;
}

int check_initial_peers() {
  std::string name;
  const auto qos = default_profile_qos(shipped("initial_peers"), &name);
  if (name != "pma_initial_peers") return fail("default profile", name);
  const auto& builtin = qos.wire_protocol().builtin;
  if (builtin.initialPeersList.size() != 1) return fail("not one initial peer");
  if (builtin.metatrafficUnicastLocatorList.size() != 1) return fail("no unicast discovery locator");
  if (!builtin.metatrafficMulticastLocatorList.empty()) return fail("a multicast discovery locator");
  if (qos.transport().use_builtin_transports || count_of<rtps::UDPv4TransportDescriptor>(qos) != 1) {
    return fail("not UDP only");
  }
  return check_announcements(qos);
}

TEST(Profiles, EveryShippedProfileLoadsWithWhatItsHeaderSays) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(std::_Exit(check_local()), ::testing::ExitedWithCode(0), "") << "local.xml";
  EXPECT_EXIT(std::_Exit(check_udp_only()), ::testing::ExitedWithCode(0), "") << "udp_only.xml";
  EXPECT_EXIT(std::_Exit(check_discovery_client()), ::testing::ExitedWithCode(0), "") << "discovery_client.xml";
  EXPECT_EXIT(std::_Exit(check_initial_peers()), ::testing::ExitedWithCode(0), "") << "initial_peers.xml";
}

/// Two loopback participants of `domain` with ROS_DISCOVERY_SERVER on the test's port: exit code 0 when both are
/// clients of that one server and a writer of one matches a reader of the other within `wait` (`expect_match`), or
/// does not (!expect_match).
int clients_of_the_server(int domain, bool expect_match, std::chrono::milliseconds wait) {
  std::string servers = "127.0.0.1:";
  servers += std::to_string(kServerPort);
  ::setenv(kDiscoveryServerEnv, servers.c_str(), 1);
  DdsNode writer_node(domain, "profiles-test-writer", Transport::loopback);
  DdsNode reader_node(domain, "profiles-test-reader", Transport::loopback);
  const fdds::DomainParticipant* any =
      fdds::DomainParticipantFactory::get_instance()->lookup_participant(static_cast<fdds::DomainId_t>(domain));
  if (any == nullptr) return fail("no participant");
  const auto& discovery = any->get_qos().wire_protocol().builtin.discovery_config;
  if (discovery.discoveryProtocol != eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT) {
    return fail("not a discovery-server client");
  }
  if (discovery.m_DiscoveryServers.size() != 1 ||
      discovery.m_DiscoveryServers.front().metatrafficUnicastLocatorList.begin()->port != kServerPort) {
    return fail("not a client of the server on port", std::to_string(kServerPort));
  }
  auto& writer = writer_node.make_writer(topics::kEpisode);
  reader_node.make_reader(topics::kEpisode, [](const msg::EpisodeControl&) {});
  const bool matched = writer.matches().wait_for(1, wait);
  if (matched != expect_match) return fail(matched ? "matched without the server" : "no match through the server");
  return 0;
}

TEST(Profiles, DiscoveryServerVariableMakesClientsThatMeetOnlyThroughTheServer) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  std::string log_name = "pma_profiles_server_";
  log_name += std::to_string(::getpid());
  const auto log = std::filesystem::temp_directory_path() / log_name;
  {
    // The server `fastdds discovery` starts, started directly: stopping that wrapper by PID would leave it running.
    ChildProcess server("/usr/bin/fast-discovery-server",
                        {"-i", "0", "-l", "127.0.0.1", "-p", std::to_string(kServerPort)}, log);
    EXPECT_EXIT(std::_Exit(clients_of_the_server(kDomain, true, 20s)), ::testing::ExitedWithCode(0), "");
    server.stop(2s);
  }
  // No server: the same participants never meet (multicast discovery is off for a client); a wrong match would show
  // within the discovery announcements of the first seconds.
  EXPECT_EXIT(std::_Exit(clients_of_the_server(kNoServerDomain, false, 3s)), ::testing::ExitedWithCode(0), "");
  std::filesystem::remove(log);
}

}  // namespace
}  // namespace pma::net
