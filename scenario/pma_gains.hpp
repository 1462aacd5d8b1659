#pragma once
/// @file
/// The PMA gains {K_p, K_i, k_alpha, k_beta} (docs/math.md §2) in one list: their keys (in a scenario file's PMA
/// controller, `--param`, `optimizer.parameters`), the field of PmaGains each names, and the values the law allows.
/// The scenario table of the gains, the tuning objective, the optimizer's parameter table and its check of the
/// search box all derive from it. It lives in the composition layer because its ranges are schema::Range, which a
/// core cannot include.

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "config/schema.hpp"
#include "controller/core/pma.hpp"

namespace pma {

enum class PmaGain { kp, ki, k_alpha, k_beta };

/// One PMA gain as files and messages name it.
struct PmaGainInfo {
  PmaGain gain;
  std::string_view key;       ///< "kp", "ki", "k_alpha", "k_beta"
  double PmaGains::*field;    ///< the member of PmaGains it names
  std::string_view describe;  ///< the description of the scenario key (docs/parameters.md)
  schema::Range allowed;      ///< the values the law allows
};

// Every PMA gain is > 0 (docs/math.md §2, §6): u = S U / output_scale is positive feedback when K_p K_i or k_alpha
// is negative, exp(-k_beta s_k) grows when k_beta < 0 (with k_beta = 0, U grows without bound: both diverge), and
// K_p or K_i = 0 is u = 0, the open loop. The optimizer refuses a search box that reaches outside these ranges.
inline constexpr schema::Range kPositive{0.0, std::nullopt, true, false};

/// The gains, in the order of PmaGain, of the documentation and of the messages.
inline constexpr std::array<PmaGainInfo, 4> kPmaGains{{
    {PmaGain::kp, "kp", &PmaGains::kp, "K_p, the gain of the internal recursion U", kPositive},
    {PmaGain::ki, "ki", &PmaGains::ki, "K_i, the gain of the integral term S", kPositive},
    {PmaGain::k_alpha, "k_alpha", &PmaGains::k_alpha, "k_alpha, the amplitude of k_alpha exp(-k_beta s_k)", kPositive},
    {PmaGain::k_beta, "k_beta", &PmaGains::k_beta, "k_beta, the decay rate of that term", kPositive},
}};

static_assert(
    [] {
      for (std::size_t i = 0; i < kPmaGains.size(); ++i) {
        if (static_cast<std::size_t>(kPmaGains[i].gain) != i) return false;
      }
      return true;
    }(),
    "kPmaGains is in the order of PmaGain");

/// The entry of kPmaGains for `gain`.
inline const PmaGainInfo& pma_gain_info(PmaGain gain) { return kPmaGains[static_cast<std::size_t>(gain)]; }

/// "kp", "ki", "k_alpha", "k_beta": the scenario file's keys.
inline std::string_view to_string(PmaGain gain) { return pma_gain_info(gain).key; }

inline std::optional<PmaGain> parse_pma_gain(std::string_view name) {
  for (const PmaGainInfo& g : kPmaGains) {
    if (name == g.key) return g.gain;
  }
  return std::nullopt;
}

/// "kp, ki, k_alpha, k_beta", for messages.
inline std::string pma_gain_names(std::string_view separator = ", ") {
  std::string names;
  for (const PmaGainInfo& g : kPmaGains) names += (names.empty() ? "" : std::string(separator)) + std::string(g.key);
  return names;
}

/// The field of `gains` that `gain` names.
inline double& gain_of(PmaGains& gains, PmaGain gain) { return gains.*pma_gain_info(gain).field; }
inline double gain_of(const PmaGains& gains, PmaGain gain) { return gains.*pma_gain_info(gain).field; }

}  // namespace pma
