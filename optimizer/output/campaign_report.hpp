#pragma once
/// @file
/// The report of a tuning campaign, read from its store (campaign_store.hpp), complete or still running:
/// `pma campaign report`. A table of the studies and of the algorithms side by side, the same as CSV, each study's
/// best value so far against evaluations (CSV), and a plot comparing the algorithms (gnuplot).
///
/// A finished study (done or failed) shows what finish_study stored; a pending or running one what its stored
/// evaluations say so far (count, failures, best successful value and point). Failed evaluations never enter a best
/// value: their value is the failure penalty.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "optimizer/output/campaign_store.hpp"

namespace pma::optimizer {

/// One study as the report shows it. Text fields are "" when the spec lacks them.
struct CampaignRow {
  std::string study;
  std::string scenario;   ///< spec.scenario.name (else the stem of spec.scenario_file)
  std::string algorithm;  ///< spec.optimizer.algorithm
  std::string seed;       ///< spec.optimizer.seed
  std::string backend;    ///< spec.backend
  StudyStatus status = StudyStatus::pending;
  std::int64_t evaluations = 0;
  std::int64_t failures = 0;
  std::optional<double> best_f;
  /// The best point, named by spec.optimizer.parameters (x0, x1, ... beyond them).
  std::vector<std::pair<std::string, double>> best_gains;
  std::optional<double> wall_time_s;  ///< finished studies only
  std::string stop_reason;
  std::string message;
};

/// The rows of every study, in the store's order.
std::vector<CampaignRow> campaign_rows(const CampaignStore& store);

/// The best values of one algorithm's studies.
struct AlgorithmSummary {
  std::string algorithm;
  std::int64_t studies = 0;
  std::int64_t with_result = 0;       ///< studies with a best value
  std::optional<double> median_best;  ///< median over those studies (mean of the middle two for an even count)
  std::optional<double> best;
};

/// One summary per algorithm, in order of first appearance.
std::vector<AlgorithmSummary> summarize_algorithms(const std::vector<CampaignRow>& rows);

/// A study's best successful value so far, at every stored evaluation from its first successful one on (a failed
/// evaluation repeats the value before it).
struct BestSoFarCurve {
  std::string study;
  std::string algorithm;
  std::vector<std::pair<std::int64_t, double>> points;  ///< (evaluation id, best so far)
};

std::vector<BestSoFarCurve> best_so_far_curves(const CampaignStore& store);

/// One line per study: study, scenario, algorithm, seed, backend, status, evaluations, failures, best ISE (%.4e),
/// best gains as name=value (%.4g), wall time (s), aligned, "-" where there is no value yet; the error of each failed
/// study; then one line per algorithm: studies, how many have a result, median and best of their best ISE.
void print_campaign_table(std::ostream& out, const CampaignStore& store);

/// `study,scenario,algorithm,seed,backend,status,evaluations,failures,best_ise,best_<name>...,wall_time_s,`
/// `stop_reason,message`: one best_<name> column per parameter name of any study (in order of first appearance,
/// empty where a study does not tune it); numbers in shortest round-trip form, empty cells where no value.
void write_studies_csv(std::ostream& out, const std::vector<CampaignRow>& rows);

/// `study,algorithm,evaluation,best`: every point of every curve, numbers in shortest round-trip form.
void write_best_so_far_csv(std::ostream& out, const std::vector<BestSoFarCurve>& curves);

/// The gnuplot script of comparison.png: each curve as a step line (translucent, so that many seeds show their
/// spread), one colour per algorithm, a key listing the algorithms with their study counts, log y.
std::string comparison_plot_script(const std::vector<BestSoFarCurve>& curves, const std::filesystem::path& png,
                                   const std::string& title);

/// Writes into out_dir (created if needed) studies.csv, best_so_far.csv, report.txt (print_campaign_table) and, with
/// `plots`, comparison.png. All files are staged and moved into place together, so a failure leaves out_dir's
/// previous files untouched. Throws std::runtime_error with gnuplot's message when gnuplot fails.
void write_campaign_report(const CampaignStore& store, const std::filesystem::path& out_dir, bool plots);

}  // namespace pma::optimizer
