#include "transport/messages.hpp"

#include <stdexcept>

namespace pma::net {

void validate_run_id(std::string_view run_id) {
  if (run_id.empty() || run_id.size() > kMaxRunId ||
      run_id.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-") !=
          std::string_view::npos) {
    throw std::invalid_argument("run id: expected 1 to 64 characters of letters, digits, '_', '.' and '-', got '" +
                                std::string(run_id) + "'");
  }
}

bool serves_run(const std::set<std::string>& runs, const std::vector<std::string>& prefixes,
                const std::string& id) {
  if (runs.empty() && prefixes.empty()) return true;
  if (runs.count(id) != 0) return true;
  for (const std::string& prefix : prefixes) {
    if (id.starts_with(prefix)) return true;
  }
  return false;
}

msg::EpisodeControl episode_start(const std::string& run_id, const std::string& scenario_json, bool lockstep,
                                  double time_scale, double deadline_fraction, double pace) {
  msg::EpisodeControl start;
  start.run_id(run_id);
  start.command(msg::EPISODE_START);
  start.mode(lockstep ? msg::LOOP_LOCKSTEP : msg::LOOP_REALTIME);
  start.time_scale(time_scale);
  start.deadline_fraction(deadline_fraction);
  start.pace_steps_per_s(pace);
  start.scenario_json(scenario_json);
  return start;
}

void to_sequence(std::span<const double> values, std::vector<double>& out, std::size_t bound) {
  if (values.size() > bound) {
    throw std::invalid_argument("sample: " + std::to_string(values.size()) + " values exceed the bound of " +
                                std::to_string(bound));
  }
  out.assign(values.begin(), values.end());
}

std::string check_sample(const std::vector<double>& values, std::size_t dim, std::string_view what) {
  if (values.size() != dim) {
    return std::string(what) + " has dimension " + std::to_string(values.size()) + ", expected " +
           std::to_string(dim);
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      return std::string(what) + "[" + std::to_string(i) + "] is not finite (" + std::to_string(values[i]) + ")";
    }
  }
  return {};
}

std::string bounded(std::string_view text, std::size_t bound) {
  return std::string(text.substr(0, bound));
}

}  // namespace pma::net
