#pragma once
// For system tests that play a participant themselves (orchestrator, controller) against real processes.

#include <unistd.h>

#include <cstdint>
#include <string>

#include "idl/pmaPubSubTypes.h"
#include "scenario/scenario.hpp"
#include "transport/dds_node.hpp"
#include "transport/messages.hpp"

namespace pma::system_test {

/// The test plays the run's controller: it claims the run as `node`'s participant (the plant begins step 0 only then,
/// and takes commands only from that participant with this token).
inline bool claim_as_controller(net::DdsNode& node, net::Writer<msg::RunClaim>& claims, const std::string& run_id,
                                std::uint64_t token) {
  return claims.write(net::run_claim(run_id, msg::ROLE_CONTROLLER, node.guid(), ::getpid(), token));
}

inline msg::EpisodeControl start_message(const std::string& run_id, const Scenario& s, double pace_steps_per_s = 0) {
  return net::episode_start(run_id, scenario_to_json(s).dump(), true, 1.0, 1.0, pace_steps_per_s);
}

}  // namespace pma::system_test
