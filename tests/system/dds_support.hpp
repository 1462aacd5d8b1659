#pragma once
// For system tests that play a participant themselves (orchestrator, controller) against real processes.

#include "idl/pmaPubSubTypes.h"
#include "scenario/scenario.hpp"
#include "transport/dds_node.hpp"
#include "transport/messages.hpp"

namespace pma::system_test {

inline msg::EpisodeControl start_message(const std::string& run_id, const Scenario& s, double pace_steps_per_s = 0) {
  return net::episode_start(run_id, scenario_to_json(s).dump(), true, 1.0, 1.0, pace_steps_per_s);
}

}  // namespace pma::system_test
