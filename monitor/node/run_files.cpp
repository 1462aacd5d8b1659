#include "monitor/node/run_files.hpp"

#include <fmt/format.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <array>
#include <charconv>
#include <ctime>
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

nlohmann::json plant_summary_fields(const msg::EpisodeSummary& p) {
  const msg::LoopStatistics& l = p.loop();
  const msg::RejectedCommands& r = p.rejected();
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
          {"wall_time_s", p.wall_time_s()},
          {"safety",
           {{"abort_step", p.abort_step()},
            {"abort_time_s", p.abort_time_s()},
            {"degraded_steps", p.degraded_steps()},
            {"clipped_commands", p.clipped_commands()},
            {"handovers", p.handovers()},
            {"rejected_commands",
             {{"unauthorised", r.unauthorised()},
              {"not_finite", r.not_finite()},
              {"wrong_dimension", r.wrong_dimension()},
              {"beyond_u_max", r.beyond_u_max()},
              {"duplicate", r.duplicate()},
              {"old_step", r.old_step()},
              {"future_step", r.future_step()},
              {"unknown_run", r.unknown_run()}}}}}};
}

nlohmann::json plant_summary_to_json(const msg::EpisodeSummary& p) {
  nlohmann::json summary = plant_summary_fields(p);
  summary["loop"]["steps_by_policy"] = {
      {"commanded", p.commanded_steps()}, {"held", p.held_steps()}, {"safe", p.safe_steps()}};
  summary["scheduling"] = {{"plant", p.plant_scheduling().to_string()},
                           {"controller", p.controller_scheduling().to_string()}};
  return summary;
}

/// The files of a run's record; an earlier run's that the new record lacks (e.g. its plots) would describe another
/// trajectory, so they go when the new one is placed.
constexpr std::array<const char*, 4> kRunFiles{"trajectory.csv", "summary.json", "time.png", "phase.png"};

constexpr std::string_view kRecording = ".recording-";
constexpr std::string_view kFailed = ".failed-";

/// "20261217T143906Z".
std::string utc_now_text() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  ::gmtime_r(&now, &utc);
  char text[32];
  const std::size_t n = std::strftime(text, sizeof text, "%Y%m%dT%H%M%SZ", &utc);
  return std::string(text, n);
}

/// The pid a recording folder's name ends with; 0 when it does not end with one.
pid_t pid_of_recording(const std::filesystem::path& recording) {
  const std::string name = recording.filename().string();
  const std::size_t dash = name.rfind('-');
  long pid = 0;
  if (dash == std::string::npos) return 0;
  const auto [end, error] = std::from_chars(name.data() + dash + 1, name.data() + name.size(), pid);
  return error == std::errc{} && end == name.data() + name.size() ? static_cast<pid_t>(pid) : 0;
}

/// OUT/<run>.failed-<UTC time>-<pid>, with ".2", ".3", ... when a folder of that name exists.
std::filesystem::path free_failed_dir(const std::filesystem::path& out, const std::string& run_id, pid_t pid) {
  const std::string base = run_id + std::string(kFailed) + utc_now_text() + "-" + std::to_string(pid);
  std::filesystem::path dir = out / base;
  for (int n = 2; std::filesystem::exists(dir); ++n) dir = out / (base + "." + std::to_string(n));
  return dir;
}

}  // namespace

std::filesystem::path recording_dir(const std::filesystem::path& out, const std::string& run_id, pid_t pid) {
  return out / ("." + run_id + std::string(kRecording) + std::to_string(pid));
}

bool completes_record(runtime::RunStatus status) {
  return status == runtime::RunStatus::ok || status == runtime::RunStatus::diverged;
}

std::filesystem::path place_record(const std::filesystem::path& recording, const std::string& run_id, bool complete) {
  const std::filesystem::path out = recording.parent_path();
  if (!complete) {
    const std::filesystem::path failed = free_failed_dir(out, run_id, pid_of_recording(recording));
    std::filesystem::rename(recording, failed);
    return failed;
  }
  const std::filesystem::path destination = out / run_id;
  std::filesystem::create_directories(destination);
  for (const char* name : kRunFiles) {
    if (!std::filesystem::exists(recording / name)) std::filesystem::remove(destination / name);
  }
  // Each file replaces its predecessor in one rename: a reader sees the old file or the new one, never a mix.
  for (const auto& entry : std::filesystem::directory_iterator(recording)) {
    std::filesystem::rename(entry.path(), destination / entry.path().filename());
  }
  std::filesystem::remove_all(recording);
  return destination;
}

std::filesystem::path new_failed_dir(const std::filesystem::path& out, const std::string& run_id, pid_t pid) {
  const std::filesystem::path dir = free_failed_dir(out, run_id, pid);
  std::filesystem::create_directories(dir);
  return dir;
}

std::optional<std::filesystem::path> failed_record_of(const std::filesystem::path& out, const std::string& run_id,
                                                      pid_t pid) {
  const std::string prefix = run_id + std::string(kFailed);
  const std::string suffix = "-" + std::to_string(pid);
  std::optional<std::filesystem::path> newest;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(out, ec)) {
    std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || !entry.is_directory(ec)) continue;
    if (const std::size_t dot = name.find('.', prefix.size()); dot != std::string::npos) name.resize(dot);
    if (name.size() < prefix.size() + suffix.size() ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
      continue;
    }
    // The UTC time sorts as text, and so does the ".n" that follows a name taken.
    if (!newest || entry.path().filename() > newest->filename()) newest = entry.path();
  }
  return newest;
}

TrajectoryFile::TrajectoryFile(const std::filesystem::path& destination, std::size_t dim, double h) : h_(h) {
  const std::filesystem::path dir =
      recording_dir(destination.parent_path(), destination.filename().string(), ::getpid());
  path_ = dir / "trajectory.csv";
  std::error_code ec;
  if (std::filesystem::exists(dir, ec)) place_record(dir, destination.filename().string(), false);
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir.string() + ": " + ec.message());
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
  nlohmann::json lost_peers = nlohmann::json::array();
  for (const LostPeer& p : run.lost_peers) {
    lost_peers.push_back({{"role", p.role}, {"participant", p.participant}, {"after_state", p.after_state}});
  }
  const nlohmann::json summary = {
      {"scenario", s.name},
      {"status", std::string(net::to_string(run.plant.status()))},
      {"plant_lost", run.plant_lost ? nlohmann::json(run.plant.message().to_string()) : nlohmann::json(nullptr)},
      {"controller", controller_type(s.controller)},
      {"steps", s.steps},
      {"h", s.h},
      {"metrics", metrics_to_json(run.metrics)},
      {"controller_faults", run.plant.controller_faults()},
      {"config", scenario_to_json(s)},
      {"plant_summary", run.plant_lost ? nlohmann::json(nullptr) : plant_summary_to_json(run.plant)},
      {"monitor",
       {{"rejected_samples", run.rejected_samples},
        {"gains_acks", run.gains_acks},
        {"disturbance_acks", run.disturbance_acks},
        {"ise_matches_plant", run.plant_lost ? nlohmann::json(nullptr) : nlohmann::json(run.ise_matches_plant())},
        {"rows", run.rows},
        {"record", run.record_complete() ? "complete" : "incomplete"},
        {"missing_rows", run.missing_rows.size()},
        {"missing_row_steps", describe_steps(run.missing_rows)},
        {"lost_peers", lost_peers},
        {"silences", run.silences},
        {"states_not_from_plant", run.states_not_from_plant}}},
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

std::filesystem::path place_run_files(const FinishedRun& run) {
  return place_record(run.dir, run.id, completes_record(net::from_msg(run.plant.status())) && run.record_complete());
}

std::string describe_steps(const std::vector<std::int64_t>& steps) {
  constexpr int kShownRanges = 5;
  std::string text;
  int ranges = 0;
  for (std::size_t i = 0; i < steps.size();) {
    std::size_t j = i;
    while (j + 1 < steps.size() && steps[j + 1] == steps[j] + 1) ++j;
    if (ranges++ == kShownRanges) return text + ", ...";
    text += (text.empty() ? "" : ", ") +
            (i == j ? std::to_string(steps[i]) : std::to_string(steps[i]) + ".." + std::to_string(steps[j]));
    i = j + 1;
  }
  return text;
}

bool append_runs_csv(const std::filesystem::path& path, const FinishedRun& run) {
  std::error_code ec;
  const bool fresh = !std::filesystem::exists(path, ec) || std::filesystem::file_size(path, ec) == 0;
  const Metrics& m = run.metrics;
  const msg::LoopStatistics& l = run.plant.loop();
  std::string text = fresh ? "run_id,status,controller,steps,ise,iae,itae,final_error,max_error,late_commands,"
                             "missing_commands,rejected_samples,record\n"
                           : "";
  // Shortest round-trip numbers, like trajectory.csv.
  text += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csv_field(run.id),
                      csv_field(std::string(net::to_string(run.plant.status()))),
                      csv_field(controller_type(run.scenario->controller)), run.plant.steps(), m.ise, m.iae, m.itae,
                      m.final_error, m.max_error, l.late_commands(), l.missing_commands(), run.plant.rejected_samples(),
                      run.record_complete() ? "complete" : "incomplete");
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
                      run.id, std::string(net::to_string(run.plant.status())) + (run.record_complete() ? "" : "*"),
                      controller_type(run.scenario->controller), run.plant.steps(), m.ise, m.iae, m.itae, m.final_error,
                      m.max_error, l.late_commands(), l.missing_commands(), run.plant.rejected_samples());
  return text;
}

}  // namespace pma
