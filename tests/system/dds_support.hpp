#pragma once
// For system tests that play a participant themselves (orchestrator, controller) against real processes.

#include "common/dds/dds_node.hpp"
#include "common/scenario.hpp"
#include "idl/pmaPubSubTypes.h"

namespace pma::system_test {

inline msg::EpisodeControl start_message(const std::string& run_id, const Scenario& s, double pace_steps_per_s = 0) {
  msg::EpisodeControl start;
  start.run_id(run_id);
  start.command(msg::EPISODE_START);
  start.mode(msg::LOOP_LOCKSTEP);
  start.time_scale(1.0);
  start.deadline_fraction(1.0);
  start.pace_steps_per_s(pace_steps_per_s);
  start.scenario_json(scenario_to_json(s).dump());
  return start;
}

}  // namespace pma::system_test
