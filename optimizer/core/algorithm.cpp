#include "optimizer/core/algorithm.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace pma::optimizer {

std::string_view to_string(Algorithm a) {
  switch (a) {
    case Algorithm::multistart_bfo: return "multistart_bfo";
    case Algorithm::bfo: return "bfo";
    case Algorithm::ln_sbplx: return "LN_SBPLX";
    case Algorithm::ln_bobyqa: return "LN_BOBYQA";
    case Algorithm::ln_cobyla: return "LN_COBYLA";
    case Algorithm::ln_neldermead: return "LN_NELDERMEAD";
    case Algorithm::gn_direct_l: return "GN_DIRECT_L";
    case Algorithm::gn_crs2_lm: return "GN_CRS2_LM";
    case Algorithm::g_mlsl_lds: return "G_MLSL_LDS";
  }
  return "?";
}

const std::vector<Algorithm>& all_algorithms() {
  static const std::vector<Algorithm> all{Algorithm::multistart_bfo, Algorithm::bfo,        Algorithm::ln_sbplx,
                                          Algorithm::ln_bobyqa,      Algorithm::ln_cobyla,  Algorithm::ln_neldermead,
                                          Algorithm::gn_direct_l,    Algorithm::gn_crs2_lm, Algorithm::g_mlsl_lds};
  return all;
}

std::string algorithm_list() {
  std::string out;
  for (const Algorithm a : all_algorithms()) out += (out.empty() ? "" : ", ") + std::string(to_string(a));
  return out;
}

Algorithm parse_algorithm(std::string_view name) {
  const auto same = [](std::string_view a, std::string_view b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
             return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
           });
  };
  for (const Algorithm a : all_algorithms()) {
    if (same(name, to_string(a))) return a;
  }
  throw std::invalid_argument("unknown algorithm '" + std::string(name) + "'; expected one of: " + algorithm_list());
}

bool is_nlopt_local(Algorithm a) {
  return a == Algorithm::ln_sbplx || a == Algorithm::ln_bobyqa || a == Algorithm::ln_cobyla ||
         a == Algorithm::ln_neldermead;
}

bool is_nlopt(Algorithm a) { return a != Algorithm::multistart_bfo && a != Algorithm::bfo; }

}  // namespace pma::optimizer
