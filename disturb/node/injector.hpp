#pragma once
/// @file
/// The disturbance injector participant: turns profiles into per-step values with the disturbance core and
/// injects them into a running run.
///
/// Reads   pma/episode          EpisodeControl        latest  the run's resolved scenario (h, dimension, steps)
///         pma/plant_state      PlantState            stream  the run's current step (a window in the past is refused)
///         pma/disturbance_ack  DisturbanceAck        latest  the plant's verdict
/// Writes  pma/disturbance      DisturbanceInjection  queue
///
/// Every profile is validated here first (e.g. a strict log of a negative number is refused naming the step);
/// the plant validates every value again.

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

#include "transport/transport_options.hpp"

namespace pma {

struct InjectionResult {
  std::uint32_t injection_id = 0;
  std::string profile;
  std::int64_t first_step = 0;
  std::int64_t last_step = -1;
  bool accepted = false;
  std::string reason;
};

struct InjectorOptions {
  int domain = 0;
  net::Transport transport = net::Transport::shm;
  std::string run_id;
  std::chrono::milliseconds timeout{10000};
};

/// SIGINT/SIGTERM came while the injector waited (for the run, the plant, an acknowledgement).
class InjectionInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Injects each entry of `entries` (the scenario's `disturbances` schema: profile, window, window_mode, axes and
/// the profile's keys) into the run. `label` names the source in messages ("command line", a file name).
/// Throws ConfigError for an invalid entry (nothing is injected then) and std::runtime_error when the run cannot
/// be found or the plant does not answer in time, InjectionInterrupted on SIGINT/SIGTERM (each wait heeds it).
std::vector<InjectionResult> inject_disturbances(const InjectorOptions& options, const YAML::Node& entries,
                                                 const std::string& label);

}  // namespace pma
