#pragma once
/// @file
/// The solvers `pma optimize` offers, by name.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pma::optimizer {

enum class Algorithm {
  multistart_bfo,  ///< the default: exploration + BFO-style local searches (multistart.hpp)
  bfo,             ///< one BFO-style search (bfo_search.hpp)
  ln_sbplx,        ///< NLopt: Subplex (Nelder-Mead on subspaces)
  ln_bobyqa,       ///< NLopt: Powell's BOBYQA, quadratic models
  ln_cobyla,       ///< NLopt: Powell's COBYLA, linear models
  ln_neldermead,   ///< NLopt: Nelder-Mead simplex
  gn_direct_l,     ///< NLopt: DIRECT-L, deterministic global
  gn_crs2_lm,      ///< NLopt: controlled random search with local mutation, global
  g_mlsl_lds,      ///< NLopt: multi-level single linkage on a low-discrepancy sequence + a local solver
};

/// Canonical names: "multistart_bfo", "bfo", and NLopt's own ("LN_SBPLX", ...).
std::string_view to_string(Algorithm algorithm);
/// Accepts the canonical names in any letter case. Throws std::invalid_argument listing the known names.
Algorithm parse_algorithm(std::string_view name);
/// Every algorithm, the default first.
const std::vector<Algorithm>& all_algorithms();
/// "multistart_bfo, bfo, LN_SBPLX, ...", for messages and --help.
std::string algorithm_list();
/// True for the NLopt local solvers (LN_*), the ones G_MLSL_LDS accepts as its local solver.
bool is_nlopt_local(Algorithm algorithm);
bool is_nlopt(Algorithm algorithm);

}  // namespace pma::optimizer
