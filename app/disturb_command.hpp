#pragma once

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/dds_options.hpp"

namespace pma {

/// `pma disturb`: inject a disturbance into a running run; `pma gains`: send new PMA gains to a live controller.
void add_disturb_command(CLI::App& app);
void add_gains_command(CLI::App& app);

/// A controller's answer to a gains update.
struct GainsAnswer {
  std::uint32_t request_id = 0;
  bool accepted = false;
  long long applied_from_step = -1;
  std::string reason;
};

/// A stop request (SIGINT/SIGTERM, net::shutdown_requested) came while request_gains waited.
class GainsInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Sends `sets` (each kp, ki, k_alpha, k_beta: one for every axis, or one per axis) to the controller of `run`,
/// to apply from `from_step` (-1: the next step), and waits for its answer: `pma gains` and the web view's
/// control. Throws ConfigError for sets of the wrong shape, std::invalid_argument for a bad run id and
/// std::runtime_error when no controller answers within `timeout`, GainsInterrupted on a stop request.
GainsAnswer request_gains(const DdsCliOptions& dds, const std::string& run,
                          const std::vector<std::vector<double>>& sets, long long from_step,
                          std::chrono::milliseconds timeout, std::uint32_t request_id);

}  // namespace pma
