#pragma once
/// @file
/// The QoS profiles of the topic kinds: transport/qos_profiles.xml, compiled into this library at build time (an
/// installed program needs no path). DdsNode loads them once per process and makes every writer and reader from
/// the profile of its topic's kind; docs/dds.md ("QoS") says what each holds and how a deployment redefines one.

#include <string_view>

#include "transport/topics.hpp"

namespace pma::net {

/// The text of transport/qos_profiles.xml as it was when this library was built.
[[nodiscard]] std::string_view shipped_qos_profiles();

/// The data_writer profile of a topic kind: pma_<kind>_writer.
[[nodiscard]] constexpr const char* writer_profile(TopicKind kind) {
  switch (kind) {
    case TopicKind::stream: return "pma_stream_writer";
    case TopicKind::queue: return "pma_queue_writer";
    case TopicKind::latest: return "pma_latest_writer";
  }
  return "";
}

/// The data_reader profile of a topic kind: pma_<kind>_reader.
[[nodiscard]] constexpr const char* reader_profile(TopicKind kind) {
  switch (kind) {
    case TopicKind::stream: return "pma_stream_reader";
    case TopicKind::queue: return "pma_queue_reader";
    case TopicKind::latest: return "pma_latest_reader";
  }
  return "";
}

}  // namespace pma::net
