#pragma once
/// @file
/// Conversions between the IDL types and the cores, with the size checks Fast DDS does not make (a sequence
/// longer than its bound makes `write` fail silently), and the participant health helper.

#include <Eigen/Core>
#include <cmath>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "idl/pma.h"

namespace pma::net {

inline constexpr std::size_t kMaxDim = msg::MAX_DIM;
inline constexpr std::size_t kMaxRunId = 64;

/// Throws std::invalid_argument unless the run id is 1..64 characters of [A-Za-z0-9_.-].
void validate_run_id(std::string_view run_id);

/// Whether a participant told to serve `runs` and the runs starting with one of `prefixes` serves run `id` (both
/// empty: every run).
bool serves_run(const std::set<std::string>& runs, const std::vector<std::string>& prefixes,
                const std::string& id);

/// The START of a run: lockstep (time_scale and deadline_fraction unused) or real time; pace 0: as fast as possible.
msg::EpisodeControl episode_start(const std::string& run_id, const std::string& scenario_json, bool lockstep = true,
                                  double time_scale = 1.0, double deadline_fraction = 1.0, double pace = 0.0);

/// Copies values into a bounded sequence; throws std::invalid_argument when there are more than `bound`.
void to_sequence(std::span<const double> values, std::vector<double>& out, std::size_t bound = kMaxDim);
inline Eigen::Map<const Eigen::VectorXd> as_vector(const std::vector<double>& v) {
  return {v.data(), static_cast<Eigen::Index>(v.size())};
}

/// Why a received vector must be rejected ("" when it is fine): wrong dimension or a non-finite entry.
std::string check_sample(const std::vector<double>& values, std::size_t dim, std::string_view what);

/// Copies a string into a bounded IDL string, cutting it to `bound` characters.
std::string bounded(std::string_view text, std::size_t bound);

}  // namespace pma::net
