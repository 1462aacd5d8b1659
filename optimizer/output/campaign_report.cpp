#include "optimizer/output/campaign_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "output/report.hpp"

namespace pma::optimizer {
namespace {

const std::array<const char*, 10> kAlgorithmColors{"1f77b4", "d62728", "2ca02c", "9467bd", "ff7f0e",
                                                   "17becf", "8c564b", "e377c2", "7f7f7f", "bcbd22"};

/// A string or a number of the spec as text; "" when absent or of another type.
std::string field_text(const nlohmann::json& j, const char* key) {
  if (!j.is_object()) return "";
  const auto it = j.find(key);
  if (it == j.end()) return "";
  if (it->is_string()) return it->get<std::string>();
  if (it->is_number()) return it->dump();
  return "";
}

const nlohmann::json& optimizer_spec(const nlohmann::json& spec) {
  static const nlohmann::json kNone = nlohmann::json::object();
  if (!spec.is_object()) return kNone;
  const auto it = spec.find("optimizer");
  return it != spec.end() && it->is_object() ? *it : kNone;
}

std::string scenario_name(const nlohmann::json& spec) {
  std::string name = spec.is_object() && spec.contains("scenario") ? field_text(spec["scenario"], "name") : "";
  if (name.empty()) {
    const std::string file = field_text(spec, "scenario_file");
    if (!file.empty()) name = std::filesystem::path(file).stem().string();
  }
  return name;
}

std::vector<std::string> parameter_names(const nlohmann::json& spec) {
  std::vector<std::string> names;
  const nlohmann::json& opt = optimizer_spec(spec);
  const auto it = opt.find("parameters");
  if (it == opt.end() || !it->is_array()) return names;
  for (const nlohmann::json& p : *it) names.push_back(field_text(p, "name"));
  return names;
}

std::vector<std::pair<std::string, double>> named(const std::vector<std::string>& names, const std::vector<double>& x) {
  std::vector<std::pair<std::string, double>> out;
  for (std::size_t i = 0; i < x.size(); ++i) {
    out.emplace_back(i < names.size() && !names[i].empty() ? names[i] : "x" + std::to_string(i), x[i]);
  }
  return out;
}

std::string number(double x) {
  std::array<char, 32> buf{};
  const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  return {buf.data(), end};
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string optional_number(const std::optional<double>& x) { return x ? number(*x) : ""; }

std::string or_dash(const std::string& s) { return s.empty() ? "-" : s; }

/// Columns padded to their widest cell, two spaces apart; `right` marks the right-aligned (numeric) ones.
void print_aligned(std::ostream& out, const std::vector<std::string>& header, const std::vector<bool>& right,
                   const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> width(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) width[c] = header[c].size();
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  const auto line = [&](const std::vector<std::string>& cells) {
    std::string text;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (c > 0) text += "  ";
      text += right[c] ? fmt::format("{:>{}}", cells[c], width[c]) : fmt::format("{:<{}}", cells[c], width[c]);
    }
    text.erase(text.find_last_not_of(' ') + 1);
    out << text << '\n';
  };
  line(header);
  for (const auto& row : rows) line(row);
}

std::string ise_text(const std::optional<double>& f) { return f ? fmt::format("{:.4e}", *f) : "-"; }

}  // namespace

std::vector<CampaignRow> campaign_rows(const CampaignStore& store) {
  std::vector<CampaignRow> rows;
  for (const StudyRecord& s : store.studies()) {
    CampaignRow row;
    row.study = s.id;
    row.scenario = scenario_name(s.spec);
    const nlohmann::json& opt = optimizer_spec(s.spec);
    row.algorithm = field_text(opt, "algorithm");
    row.seed = field_text(opt, "seed");
    row.backend = field_text(s.spec, "backend");
    row.status = s.status;
    row.stop_reason = s.stop_reason;
    row.message = s.message;
    const std::vector<std::string> names = parameter_names(s.spec);
    const bool finished = s.status == StudyStatus::done || s.status == StudyStatus::failed;
    if (finished) {
      row.evaluations = s.evaluations;
      row.failures = s.failures;
      row.wall_time_s = s.wall_time_s;
    } else {
      row.evaluations = store.evaluation_count(s.id);
      row.failures = store.failure_count(s.id);
    }
    if (finished && s.best_f) {
      row.best_f = s.best_f;
      row.best_gains = named(names, s.best_x);
    } else if (const std::optional<StoredEvaluation> best = store.best_evaluation(s.id)) {
      row.best_f = best->f;
      row.best_gains = named(names, best->x);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<AlgorithmSummary> summarize_algorithms(const std::vector<CampaignRow>& rows) {
  std::vector<AlgorithmSummary> out;
  std::vector<std::vector<double>> values;
  for (const CampaignRow& row : rows) {
    auto it =
        std::find_if(out.begin(), out.end(), [&](const AlgorithmSummary& a) { return a.algorithm == row.algorithm; });
    if (it == out.end()) {
      out.push_back({row.algorithm, 0, 0, std::nullopt, std::nullopt});
      values.emplace_back();
      it = out.end() - 1;
    }
    ++it->studies;
    if (row.best_f) values[static_cast<std::size_t>(it - out.begin())].push_back(*row.best_f);
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    std::vector<double>& v = values[i];
    out[i].with_result = static_cast<std::int64_t>(v.size());
    if (v.empty()) continue;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    out[i].median_best = n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    out[i].best = v.front();
  }
  return out;
}

std::vector<BestSoFarCurve> best_so_far_curves(const CampaignStore& store) {
  std::vector<BestSoFarCurve> curves;
  for (const StudyRecord& s : store.studies()) {
    BestSoFarCurve curve{s.id, field_text(optimizer_spec(s.spec), "algorithm"), {}};
    std::optional<double> best;
    for (const StoredEvaluation& e : store.evaluations(s.id)) {
      if (!e.failed && (!best || e.f < *best)) best = e.f;
      if (best) curve.points.emplace_back(e.id, *best);
    }
    curves.push_back(std::move(curve));
  }
  return curves;
}

namespace {

void print_table(std::ostream& out, const CampaignStore& store, const std::vector<CampaignRow>& rows) {
  std::map<StudyStatus, int> by_status;
  for (const CampaignRow& r : rows) ++by_status[r.status];
  std::string statuses;
  for (const StudyStatus status :
       {StudyStatus::done, StudyStatus::running, StudyStatus::pending, StudyStatus::failed}) {
    if (by_status[status] == 0) continue;
    statuses += fmt::format("{}{} {}", statuses.empty() ? "" : ", ", by_status[status], to_string(status));
  }
  const nlohmann::json campaign = store.campaign();
  const std::int64_t evaluations = store.evaluation_count();
  out << fmt::format("campaign {} ({}): {} {}{}, {} evaluation{} stored\n\n", or_dash(field_text(campaign, "name")),
                     store.file().string(), rows.size(), rows.size() == 1 ? "study" : "studies",
                     statuses.empty() ? "" : " (" + statuses + ")", evaluations, evaluations == 1 ? "" : "s");

  std::vector<std::vector<std::string>> cells;
  for (const CampaignRow& r : rows) {
    std::string gains;
    for (const auto& [name, value] : r.best_gains) {
      gains += fmt::format("{}{}={:.4g}", gains.empty() ? "" : " ", name, value);
    }
    cells.push_back({r.study, or_dash(r.scenario), or_dash(r.algorithm), or_dash(r.seed), or_dash(r.backend),
                     std::string(to_string(r.status)), std::to_string(r.evaluations), std::to_string(r.failures),
                     ise_text(r.best_f), or_dash(gains), r.wall_time_s ? fmt::format("{:.3f}", *r.wall_time_s) : "-"});
  }
  print_aligned(out,
                {"study", "scenario", "algorithm", "seed", "backend", "status", "evals", "failed", "best ISE",
                 "best gains", "wall [s]"},
                {false, false, false, true, false, false, true, true, true, false, true}, cells);
  for (const CampaignRow& r : rows) {
    if (r.status == StudyStatus::failed) out << fmt::format("study {} failed: {}\n", r.study, or_dash(r.message));
  }

  out << '\n';
  cells.clear();
  for (const AlgorithmSummary& a : summarize_algorithms(rows)) {
    cells.push_back({or_dash(a.algorithm), std::to_string(a.studies), std::to_string(a.with_result),
                     ise_text(a.median_best), ise_text(a.best)});
  }
  print_aligned(out, {"algorithm", "studies", "with result", "median best ISE", "best ISE"},
                {false, true, true, true, true}, cells);
}

}  // namespace

void print_campaign_table(std::ostream& out, const CampaignStore& store) {
  print_table(out, store, campaign_rows(store));
}

void write_studies_csv(std::ostream& out, const std::vector<CampaignRow>& rows) {
  std::vector<std::string> names;
  for (const CampaignRow& r : rows) {
    for (const auto& [name, value] : r.best_gains) {
      if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    }
  }
  out << "study,scenario,algorithm,seed,backend,status,evaluations,failures,best_ise";
  for (const std::string& name : names) out << ",best_" << csv_field(name);
  out << ",wall_time_s,stop_reason,message\n";
  for (const CampaignRow& r : rows) {
    out << csv_field(r.study) << ',' << csv_field(r.scenario) << ',' << csv_field(r.algorithm) << ','
        << csv_field(r.seed) << ',' << csv_field(r.backend) << ',' << csv_field(std::string(to_string(r.status))) << ','
        << r.evaluations << ',' << r.failures << ',' << optional_number(r.best_f);
    for (const std::string& name : names) {
      const auto it =
          std::find_if(r.best_gains.begin(), r.best_gains.end(), [&](const auto& g) { return g.first == name; });
      out << ',' << (it != r.best_gains.end() ? number(it->second) : "");
    }
    out << ',' << optional_number(r.wall_time_s) << ',' << csv_field(r.stop_reason) << ',' << csv_field(r.message)
        << '\n';
  }
}

void write_best_so_far_csv(std::ostream& out, const std::vector<BestSoFarCurve>& curves) {
  out << "study,algorithm,evaluation,best\n";
  for (const BestSoFarCurve& c : curves) {
    const std::string prefix = csv_field(c.study) + ',' + csv_field(c.algorithm) + ',';
    for (const auto& [id, best] : c.points) out << prefix << id << ',' << number(best) << '\n';
  }
}

std::string comparison_plot_script(const std::vector<BestSoFarCurve>& curves, const std::filesystem::path& png,
                                   const std::string& title) {
  std::vector<std::string> algorithms;
  std::vector<int> counts;
  for (const BestSoFarCurve& c : curves) {
    const auto it = std::find(algorithms.begin(), algorithms.end(), c.algorithm);
    if (it == algorithms.end()) {
      algorithms.push_back(c.algorithm);
      counts.push_back(1);
    } else {
      ++counts[static_cast<std::size_t>(it - algorithms.begin())];
    }
  }
  const auto color = [&](const std::string& algorithm) {
    const auto i =
        static_cast<std::size_t>(std::find(algorithms.begin(), algorithms.end(), algorithm) - algorithms.begin());
    return kAlgorithmColors[i % kAlgorithmColors.size()];
  };

  std::ostringstream s;
  s << "set terminal pngcairo size 1000,600 noenhanced font 'sans,10'\n";
  s << "set output " << gnuplot_quoted(png) << "\n";
  s << "set title " << gnuplot_quoted(title) << "\n";
  s << "set key top right\nset grid\nset logscale y\nset format y '%.0e'\n";
  s << "set xlabel 'evaluation'\nset ylabel 'best ISE so far'\n";
  std::vector<std::string> plots;
  for (std::size_t i = 0; i < curves.size(); ++i) {
    if (curves[i].points.empty()) continue;
    s << "$s" << i << " << EOD\n";
    for (const auto& [id, best] : curves[i].points) s << id << ' ' << number(best) << '\n';
    s << "EOD\n";
    // Alpha 0x50 of 0xff transparent: overlapping seeds of one algorithm darken where they agree.
    plots.push_back(
        fmt::format("$s{} using 1:2 with steps lw 1.5 lc rgb '#50{}' notitle", i, color(curves[i].algorithm)));
  }
  if (plots.empty()) {
    // gnuplot cannot autoscale without data: a fixed frame with a note.
    s << "set xrange [0:1]\nset yrange [1e-6:1]\n";
    s << "set label 1 'no successful evaluation yet' at graph 0.5, graph 0.5 center\n";
    plots.emplace_back("1/0 notitle");
  }
  for (std::size_t a = 0; a < algorithms.size(); ++a) {
    const std::string label =
        fmt::format("{} ({} {})", or_dash(algorithms[a]), counts[a], counts[a] == 1 ? "study" : "studies");
    plots.push_back(
        fmt::format("keyentry with lines lw 3 lc rgb '#{}' title {}", color(algorithms[a]), gnuplot_quoted(label)));
  }
  s << "plot ";
  for (std::size_t i = 0; i < plots.size(); ++i) s << (i > 0 ? ", \\\n  " : "") << plots[i];
  s << '\n';
  return s.str();
}

void write_campaign_report(const CampaignStore& store, const std::filesystem::path& out_dir, bool plots) {
  // StagedOutput stages beside its destination, which therefore needs a name ("out/", "." have none).
  std::filesystem::path dest = std::filesystem::absolute(out_dir).lexically_normal();
  if (!dest.has_filename()) dest = dest.parent_path();
  StagedOutput staged(dest);
  const auto write = [&](const char* name, const auto& body) {
    const std::filesystem::path p = staged.dir() / name;
    std::ofstream out(p);
    body(out);
    if (!out.flush()) throw std::runtime_error(p.string() + ": write failed");
  };
  const std::vector<CampaignRow> rows = campaign_rows(store);
  const std::vector<BestSoFarCurve> curves = best_so_far_curves(store);
  write("studies.csv", [&](std::ostream& out) { write_studies_csv(out, rows); });
  write("best_so_far.csv", [&](std::ostream& out) { write_best_so_far_csv(out, curves); });
  // The table from the same rows as studies.csv, even while the campaign is still writing.
  write("report.txt", [&](std::ostream& out) { print_table(out, store, rows); });
  if (plots) {
    const std::string name = field_text(store.campaign(), "name");
    const std::string title = fmt::format("campaign {}: best ISE so far ({} studies, failed evaluations ignored)",
                                          or_dash(name), curves.size());
    const std::filesystem::path log = staged.dir() / ".gnuplot-comparison.log";
    run_gnuplot(comparison_plot_script(curves, staged.dir() / "comparison.png", title), log);
    std::filesystem::remove(log);
  }
  staged.commit();
}

}  // namespace pma::optimizer
