#pragma once
/// @file
/// The disturbance profiles of docs/math.md §5 as plain structs. Every formula below uses
///     k  the absolute step index, t_k = k h,
///     j = k - window.first  the index inside the window (the first value applied in the window is d_0).
/// A profile is only data; DisturbanceSchedule validates it and precomputes its values.

#include <cstdint>
#include <string_view>
#include <variant>
#include <vector>

namespace pma {

/// Paper case 1: d_0 = initial, d_j = increment + d_{j-1} (the recurrence itself, as the paper's MATLAB runs it;
/// 0.1, 0.2, 0.30000000000000004, ...).
struct LinearProfile {
  double initial = 0.1;
  double increment = 0.1;
};

/// How the log profile stays real once the sequence turns negative.
enum class LogSemantics {
  abs,     ///< d_j = ln|d_{j-1}| (default)
  strict,  ///< the log of a negative number is refused with the step that would apply it
};

/// Paper case 2: d_0 = initial, d_j = ln(d_{j-1}): 1.1, 0.0953102, -2.35062, then ln of a negative number
/// (MATLAB goes complex). ln(0) is refused in both semantics.
struct LogProfile {
  double initial = 1.1;
  LogSemantics semantics = LogSemantics::abs;
};

/// d_j = amplitude over the whole window.
struct StepProfile {
  double amplitude = 1.0;
};

/// d_j = amplitude when (j mod period_steps) < width_steps, else 0; 1 <= width_steps <= period_steps.
struct PulseProfile {
  double amplitude = 1.0;
  std::int64_t width_steps = 1;
  std::int64_t period_steps = 2;
};

/// d_j = offset + slope (t_k - t_first) = offset + slope j h.
struct RampProfile {
  double slope = 1.0;
  double offset = 0.0;
};

/// d_k = amplitude sin(2 pi frequency_hz t_k + phase), on the absolute time t_k = k h (not the window time).
struct SinusoidProfile {
  double amplitude = 1.0;
  double frequency_hz = 1.0;
  double phase = 0.0;
};

/// d_k[i] = stddev z(seed, k, i): white Gaussian noise, independent per axis i and step k, the same on every
/// platform for a given seed (see white_noise.hpp for the generator).
struct NoiseProfile {
  double stddev = 1.0;
  std::uint64_t seed = 1;
};

/// Given values: row j is applied at window step j. A row holds 1 value (broadcast to the masked axes) or one
/// value per axis of the plant (only the masked axes take theirs). Rows beyond the window are ignored.
struct ValuesProfile {
  std::vector<std::vector<double>> rows;
};

using DisturbanceProfile = std::variant<LinearProfile, LogProfile, StepProfile, PulseProfile, RampProfile,
                                        SinusoidProfile, NoiseProfile, ValuesProfile>;

/// "linear", "log", "step", "pulse", "ramp", "sinusoid", "noise" or "values".
[[nodiscard]] std::string_view profile_name(const DisturbanceProfile& profile);

}  // namespace pma
