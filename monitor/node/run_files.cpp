#include "monitor/node/run_files.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <stdexcept>
#include <system_error>
#include <utility>

#include "output/report.hpp"
#include "transport/messages.hpp"

namespace pma {
namespace {

/// A CSV field, quoted when it holds a separator, a quote or a line break (RFC 4180).
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + '"';
}

nlohmann::json plant_summary_to_json(const msg::EpisodeSummary& p) {
  const msg::LoopStatistics& l = p.loop();
  return {{"status", std::string(net::to_string(p.status()))},
          {"message", p.message().to_string()},
          {"steps", p.steps()},
          {"ise", p.ise()},
          {"ise_axis", p.ise_axis()},
          {"iae", p.iae()},
          {"itae", p.itae()},
          {"final_error", p.final_error()},
          {"max_error", p.max_error()},
          {"loop",
           {{"period_mean_us", l.period_mean_us()},
            {"period_p50_us", l.period_p50_us()},
            {"period_p99_us", l.period_p99_us()},
            {"period_max_us", l.period_max_us()},
            {"jitter_mean_us", l.jitter_mean_us()},
            {"jitter_p99_us", l.jitter_p99_us()},
            {"jitter_max_us", l.jitter_max_us()},
            {"exec_mean_us", l.exec_mean_us()},
            {"exec_p99_us", l.exec_p99_us()},
            {"exec_max_us", l.exec_max_us()},
            {"late_commands", l.late_commands()},
            {"missing_commands", l.missing_commands()}}},
          {"rejected_samples", p.rejected_samples()},
          {"rejected_injections", p.rejected_injections()},
          {"controller_faults", p.controller_faults()},
          {"wall_time_s", p.wall_time_s()}};
}

}  // namespace

TrajectoryFile::TrajectoryFile(std::filesystem::path dir, std::size_t dim, double h)
    : path_(dir / "trajectory.csv"), h_(h) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir.string() + ": " + ec.message());
  for (const char* stale : {"summary.json", "time.png", "phase.png"}) std::filesystem::remove(dir / stale, ec);
  out_.open(path_, std::ios::out | std::ios::trunc);
  if (!out_) throw std::runtime_error("cannot open " + path_.string() + " for writing");
  write_trajectory_header(out_, dim);
}

void TrajectoryFile::write(const RecordedRow& row) {
  write_trajectory_row(out_, row.k, h_, row.xi, row.reference, row.u, row.d);
}

bool TrajectoryFile::flush() { return static_cast<bool>(out_.flush()); }

bool TrajectoryFile::close() {
  out_.close();
  return static_cast<bool>(out_);
}

void write_run_summary(const FinishedRun& run) {
  const Scenario& s = *run.scenario;
  const nlohmann::json summary = {
      {"scenario", s.name},
      {"status", std::string(net::to_string(run.plant.status()))},
      {"controller", controller_type(s.controller)},
      {"steps", s.steps},
      {"h", s.h},
      {"metrics", metrics_to_json(run.metrics)},
      {"controller_faults", run.plant.controller_faults()},
      {"config", scenario_to_json(s)},
      {"plant_summary", plant_summary_to_json(run.plant)},
      {"monitor",
       {{"rejected_samples", run.rejected_samples},
        {"gains_acks", run.gains_acks},
        {"disturbance_acks", run.disturbance_acks},
        {"ise_matches_plant", run.ise_matches_plant()},
        {"rows", run.rows}}},
  };
  StagedOutput staged(run.dir);
  std::ofstream out(staged.dir() / "summary.json");
  // replace: the plant's message is text from the wire; never let a bad byte lose the summary.
  out << summary.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  if (!out.flush()) throw std::runtime_error("summary.json: write failed");
  out.close();
  staged.commit();
}

void write_run_plots(const FinishedRun& run) {
  const Scenario& s = *run.scenario;
  StagedOutput staged(run.dir);
  PlotRequest request{run.dir / "trajectory.csv",
                      staged.dir(),
                      run.id == s.name ? s.name : run.id + " (" + s.name + ")",
                      s.dim(),
                      s.xi0,
                      s.target,
                      {}};
  for (const auto& e : s.schedule->events()) {
    request.shaded_windows.emplace_back(static_cast<double>(e.window.first) * s.h,
                                        static_cast<double>(e.window.last) * s.h);
  }
  render_plots(request);
  staged.commit();
}

bool append_runs_csv(const std::filesystem::path& path, const FinishedRun& run) {
  std::error_code ec;
  const bool fresh = !std::filesystem::exists(path, ec) || std::filesystem::file_size(path, ec) == 0;
  const Metrics& m = run.metrics;
  const msg::LoopStatistics& l = run.plant.loop();
  std::string text = fresh ? "run_id,status,controller,steps,ise,iae,itae,final_error,max_error,late_commands,"
                             "missing_commands,rejected_samples\n"
                           : "";
  // Shortest round-trip numbers, like trajectory.csv.
  text +=
      fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\n", csv_field(run.id),
                  csv_field(std::string(net::to_string(run.plant.status()))),
                  csv_field(controller_type(run.scenario->controller)), run.plant.steps(), m.ise, m.iae, m.itae,
                  m.final_error, m.max_error, l.late_commands(), l.missing_commands(), run.plant.rejected_samples());
  std::ofstream out(path, std::ios::app);
  out << text;
  return static_cast<bool>(out.flush());
}

std::string ResultsTable::next(const FinishedRun& run) {
  std::string text;
  if (!header_written_) {
    text = fmt::format("{:<28} {:<9} {:<10} {:>7} {:>12} {:>12} {:>12} {:>12} {:>12} {:>6} {:>7} {:>8}\n", "run",
                       "status", "controller", "steps", "ISE", "IAE", "ITAE", "final error", "max error", "late",
                       "missing", "rejected");
    header_written_ = true;
  }
  const Metrics& m = run.metrics;
  const msg::LoopStatistics& l = run.plant.loop();
  text += fmt::format("{:<28} {:<9} {:<10} {:>7} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e} {:>6} {:>7} {:>8}\n",
                      run.id, std::string(net::to_string(run.plant.status())),
                      controller_type(run.scenario->controller), run.plant.steps(), m.ise, m.iae, m.itae, m.final_error,
                      m.max_error, l.late_commands(), l.missing_commands(), run.plant.rejected_samples());
  return text;
}

}  // namespace pma
