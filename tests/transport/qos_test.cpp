// The QoS of every topic kind as DdsNode's writers and readers get it from the shipped profiles
// (transport/qos_profiles.xml), field by field against docs/dds.md ("QoS"), and a user's XML file that redefines one
// profile by name.
#include <gtest/gtest.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "transport/dds_node.hpp"
#include "transport/qos_profiles.hpp"

namespace pma::net {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::Duration_t;

// Domain ids: 101 and 102 for this file.
constexpr int kDomain = 101;
constexpr int kOverrideDomain = 102;

/// What docs/dds.md ("QoS") gives an endpoint of a kind: all RELIABLE, TRANSIENT_LOCAL, KEEP_LAST, at most 256
/// instances of `depth` samples, 16 samples allocated up front.
template <class Qos>
void set_kind_qos(Qos& qos, int depth) {
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = depth;
  qos.resource_limits().max_instances = 256;
  qos.resource_limits().max_samples_per_instance = depth;
  qos.resource_limits().max_samples = 256 * depth;
  qos.resource_limits().allocated_samples = 16;
}

/// Fast DDS's default writer QoS with exactly the fields the project sets: anything else the profile changed
/// would make the comparison fail.
/// Liveliness on every kind (a 2 s lease, manual by topic); a 1 s deadline on the stream kind.
template <class Qos>
void set_peer_qos(Qos& qos, int depth) {
  qos.liveliness().lease_duration = Duration_t(2, 0);
  if (depth == 4096) qos.deadline().period = Duration_t(1, 0);
}

fdds::DataWriterQos expected_writer(int depth) {
  fdds::DataWriterQos qos;
  set_kind_qos(qos, depth);
  set_peer_qos(qos, depth);
  qos.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  qos.endpoint().history_memory_policy = rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  qos.reliable_writer_qos().times.heartbeatPeriod = Duration_t(0, 5'000'000);
  return qos;
}

fdds::DataReaderQos expected_reader(int depth) {
  fdds::DataReaderQos qos;
  set_kind_qos(qos, depth);
  set_peer_qos(qos, depth);
  qos.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  qos.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  qos.reliable_reader_qos().times.heartbeatResponseDelay = Duration_t(0, 0);
  return qos;
}

template <class Qos>
void expect_kind_fields(const Qos& qos, int depth) {
  EXPECT_EQ(qos.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(qos.durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(qos.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(qos.history().depth, depth);
  EXPECT_EQ(qos.resource_limits().max_instances, 256);
  EXPECT_EQ(qos.resource_limits().max_samples_per_instance, depth);
  EXPECT_EQ(qos.resource_limits().max_samples, 256 * depth);
  EXPECT_EQ(qos.resource_limits().allocated_samples, 16);
  EXPECT_EQ(qos.liveliness().lease_duration, Duration_t(2, 0));
  EXPECT_EQ(qos.deadline().period, depth == 4096 ? Duration_t(1, 0) : eprosima::fastrtps::c_TimeInfinite);
}

void expect_writer(const fdds::DataWriterQos& qos, int depth) {
  SCOPED_TRACE("writer, depth " + std::to_string(depth));
  expect_kind_fields(qos, depth);
  EXPECT_EQ(qos.endpoint().history_memory_policy, rtps::DYNAMIC_REUSABLE_MEMORY_MODE);
  EXPECT_EQ(qos.reliable_writer_qos().times.heartbeatPeriod, Duration_t(0, 5'000'000));
  EXPECT_EQ(qos.liveliness().kind, fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS);
  // Fast DDS's defaults, which the profile must leave alone.
  EXPECT_EQ(qos.reliability().max_blocking_time, Duration_t(0, 100'000'000));
  EXPECT_EQ(qos.reliable_writer_qos().times.initialHeartbeatDelay, Duration_t(0, 12'000'000));
  EXPECT_EQ(qos.reliable_writer_qos().times.nackResponseDelay, Duration_t(0, 5'000'000));
  EXPECT_TRUE(qos == expected_writer(depth)) << "a field the project does not set differs from Fast DDS's default";
}

void expect_reader(const fdds::DataReaderQos& qos, int depth) {
  SCOPED_TRACE("reader, depth " + std::to_string(depth));
  expect_kind_fields(qos, depth);
  EXPECT_EQ(qos.endpoint().history_memory_policy, rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE);
  EXPECT_EQ(qos.reliable_reader_qos().times.heartbeatResponseDelay, Duration_t(0, 0));
  EXPECT_EQ(qos.liveliness().kind, fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS);
  EXPECT_EQ(qos.reliability().max_blocking_time, Duration_t(0, 100'000'000));
  EXPECT_EQ(qos.reliable_reader_qos().times.initialAcknackDelay, Duration_t(0, 70'000'000));
  EXPECT_TRUE(qos == expected_reader(depth)) << "a field the project does not set differs from Fast DDS's default";
}

TEST(Qos, EveryKindGetsItsQosFromTheShippedProfiles) {
  ASSERT_EQ(std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"), nullptr) << "this test checks the shipped profiles alone";
  DdsNode node(kDomain, "qos-test", Transport::shm);
  static_assert(topics::kState.kind == TopicKind::stream);
  static_assert(topics::kDisturbance.kind == TopicKind::queue);
  static_assert(topics::kEpisode.kind == TopicKind::latest);
  expect_writer(node.make_writer(topics::kState).qos(), 4096);
  expect_reader(node.make_reader(topics::kState, [](const msg::PlantState&) {}).qos(), 4096);
  expect_writer(node.make_writer(topics::kDisturbance).qos(), 32);
  expect_reader(node.make_reader(topics::kDisturbance, [](const msg::DisturbanceInjection&) {}).qos(), 32);
  // latest: one sample per instance in the writer, 4 in a reader (an unregister never replaces a sample unread).
  expect_writer(node.make_writer(topics::kEpisode).qos(), 1);
  expect_reader(node.make_reader(topics::kEpisode, [](const msg::EpisodeControl&) {}).qos(), 4);
}

TEST(Qos, TheLibraryEmbedsTheProfileFileOfTheSourceTree) {
  std::ifstream in(std::filesystem::path(PMA_SOURCE_DIR) / "transport" / "qos_profiles.xml");
  ASSERT_TRUE(in) << "transport/qos_profiles.xml not found";
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(shipped_qos_profiles(), text.str()) << "the build embedded another version of the file";
}

TEST(Qos, ProfileNamesFollowTheTopicKinds) {
  EXPECT_STREQ(writer_profile(TopicKind::stream), "pma_stream_writer");
  EXPECT_STREQ(reader_profile(TopicKind::stream), "pma_stream_reader");
  EXPECT_STREQ(writer_profile(TopicKind::queue), "pma_queue_writer");
  EXPECT_STREQ(reader_profile(TopicKind::queue), "pma_queue_reader");
  EXPECT_STREQ(writer_profile(TopicKind::latest), "pma_latest_writer");
  EXPECT_STREQ(reader_profile(TopicKind::latest), "pma_latest_reader");
}

/// A deployment file: shared memory only for the participant (nothing leaves the machine), and its own
/// pma_stream_writer (depth 100, Fast DDS's default heartbeat: the user's profile replaces the shipped one whole).
constexpr const char* kUserProfiles = R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>test_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="test_participant" is_default_profile="true">
      <rtps>
        <userTransports><transport_id>test_shm</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <data_writer profile_name="pma_stream_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>100</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>25600</max_samples>
          <max_instances>256</max_instances>
          <max_samples_per_instance>100</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_writer>
  </profiles>
</dds>
)";

/// In a process of its own (profiles load once per process): the user's file through FASTRTPS_DEFAULT_PROFILES_FILE,
/// then a node. Exit code 0 when the user's participant profile and pma_stream_writer were used and every other
/// endpoint kept the shipped profile; a failure says which on stderr.
int node_with_user_profiles(const std::filesystem::path& file) {
  ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", file.c_str(), 1);
  ::setenv("SKIP_DEFAULT_XML_FILE", "1", 1);
  const auto fail = [](const char* what) {
    std::fprintf(stderr, "%s\n", what);
    return 1;
  };
  DdsNode node(kOverrideDomain, "qos-test-user", Transport::shm);
  const fdds::DomainParticipant* participant = fdds::DomainParticipantFactory::get_instance()->lookup_participant(
      static_cast<fdds::DomainId_t>(kOverrideDomain));
  if (participant == nullptr || participant->get_qos().transport().use_builtin_transports) {
    return fail("the user's default participant profile was not used");
  }
  const fdds::DataWriterQos stream_writer = node.make_writer(topics::kState).qos();
  if (stream_writer.history().depth != 100 || stream_writer.resource_limits().max_samples_per_instance != 100) {
    return fail("the user's pma_stream_writer was not used");
  }
  if (stream_writer.reliable_writer_qos().times.heartbeatPeriod != Duration_t(3, 0)) {
    return fail("the user's pma_stream_writer was merged with the shipped one");
  }
  if (!(node.make_reader(topics::kState, [](const msg::PlantState&) {}).qos() == expected_reader(4096))) {
    return fail("pma_stream_reader is not the shipped one");
  }
  if (!(node.make_writer(topics::kEpisode).qos() == expected_writer(1))) {
    return fail("pma_latest_writer is not the shipped one");
  }
  return 0;
}

TEST(Qos, AUserProfileFileRedefinesAProfileByName) {
  const auto file = std::filesystem::temp_directory_path() / ("pma_qos_test_" + std::to_string(::getpid()) + ".xml");
  std::ofstream(file) << kUserProfiles;
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // a fresh process: the parent's profiles are loaded already
  EXPECT_EXIT(std::_Exit(node_with_user_profiles(file)), ::testing::ExitedWithCode(0), "");
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace pma::net
