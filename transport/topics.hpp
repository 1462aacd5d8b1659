#pragma once
/// @file
/// The topic table: every topic of the system, defined once with its name, its IDL type and its QoS kind. Writers and
/// readers are made from these entries only (DdsNode::make_writer / make_reader), so two participants can never
/// disagree on a topic's type or QoS. docs/dds.md explains each topic and each QoS kind.

#include "idl/pmaPubSubTypes.h"

namespace pma::net {

/// QoS kinds (docs/dds.md, "QoS"): all RELIABLE and TRANSIENT_LOCAL, KEEP_LAST per instance.
///   stream  a run's per-step samples, kept whole for a reader that matches late;
///   queue   a run's requests (injections, gains, evaluations), every one reaching a late joiner;
///   latest  the current state only (control, summary, acks, health, run claims).
enum class TopicKind { stream, queue, latest };

/// One row of the table: the topic's name and QoS kind, its sample type carried by PubSubType.
template <class PubSubType>
struct Topic {
  using pubsub_type = PubSubType;
  using sample_type = typename PubSubType::type;
  const char* name;
  TopicKind kind;
};

namespace topics {
// clang-format off
//                                                          name                        kind
inline constexpr Topic<msg::PlantStatePubSubType>         kState             {"pma/plant_state",          TopicKind::stream};
inline constexpr Topic<msg::ReferenceSamplePubSubType>    kReference         {"pma/reference",            TopicKind::stream};
inline constexpr Topic<msg::CommandPubSubType>            kCommand           {"pma/command",              TopicKind::stream};
inline constexpr Topic<msg::DisturbanceInjectionPubSubType> kDisturbance     {"pma/disturbance",          TopicKind::queue};
inline constexpr Topic<msg::DisturbanceAckPubSubType>     kDisturbanceAck    {"pma/disturbance_ack",      TopicKind::latest};
inline constexpr Topic<msg::GainsUpdatePubSubType>        kGains             {"pma/gains",                TopicKind::queue};
inline constexpr Topic<msg::GainsAckPubSubType>           kGainsAck          {"pma/gains_ack",            TopicKind::latest};
inline constexpr Topic<msg::EpisodeControlPubSubType>     kEpisode           {"pma/episode",              TopicKind::latest};
inline constexpr Topic<msg::EpisodeSummaryPubSubType>     kSummary           {"pma/summary",              TopicKind::latest};
inline constexpr Topic<msg::ParticipantHealthPubSubType>  kHealth            {"pma/health",               TopicKind::latest};
inline constexpr Topic<msg::RunClaimPubSubType>           kRunClaim          {"pma/run_claim",            TopicKind::latest};
inline constexpr Topic<msg::ClaimAckPubSubType>           kClaimAck          {"pma/claim_ack",            TopicKind::latest};
inline constexpr Topic<msg::StudySpecPubSubType>          kStudy             {"pma/study",                TopicKind::latest};
inline constexpr Topic<msg::EvaluationRequestPubSubType>  kEvaluationRequest {"pma/evaluation_request",   TopicKind::queue};
inline constexpr Topic<msg::EvaluationResultPubSubType>   kEvaluationResult  {"pma/evaluation_result",    TopicKind::queue};
inline constexpr Topic<msg::WorkerStatusPubSubType>       kWorkerStatus      {"pma/worker_status",        TopicKind::latest};
// clang-format on
}  // namespace topics

}  // namespace pma::net
