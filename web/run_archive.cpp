#include "web/run_archive.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace pma::web {
namespace {

namespace fs = std::filesystem;

/// A trajectory.csv larger than this is not read back (a 100 000-step run in 2 dimensions is about 15 MB).
constexpr std::uintmax_t kMaxTrajectoryBytes = 512ull << 20;

std::optional<nlohmann::json> read_summary(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  if (!in) return std::nullopt;
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  return j;
}

template <class T>
T value_at(const nlohmann::json& j, const nlohmann::json::json_pointer& at, T fallback) {
  if (!j.contains(at)) return fallback;
  const nlohmann::json& v = j.at(at);
  if constexpr (std::is_same_v<T, std::string>) {
    return v.is_string() ? v.get<std::string>() : fallback;
  } else {
    return v.is_number() ? v.get<T>() : fallback;
  }
}

RunRow row_of(const std::string& id, const nlohmann::json& s) {
  using P = nlohmann::json::json_pointer;
  RunRow row;
  row.id = id;
  row.live = false;
  row.scenario = value_at<std::string>(s, P("/scenario"), "");
  row.status = value_at<std::string>(s, P("/status"), "?");
  row.steps = value_at<std::int64_t>(s, P("/steps"), 0);
  row.step = value_at<std::int64_t>(s, P("/monitor/rows"), 0) - 1;
  row.ise = value_at<double>(s, P("/metrics/ise"), 0.0);
  std::uint64_t lost = 0;
  if (s.contains(P("/monitor/lost_peers")) && s.at(P("/monitor/lost_peers")).is_array()) {
    lost = s.at(P("/monitor/lost_peers")).size();
  }
  row.faults = value_at<std::uint64_t>(s, P("/monitor/rejected_samples"), 0) + lost +
               value_at<std::uint64_t>(s, P("/controller_faults"), 0);
  if (s.contains(P("/plant_summary/loop"))) {
    row.late_commands = value_at<std::uint64_t>(s, P("/plant_summary/loop/late_commands"), 0);
    row.missing_commands = value_at<std::uint64_t>(s, P("/plant_summary/loop/missing_commands"), 0);
    row.period_p50_us = value_at<double>(s, P("/plant_summary/loop/period_p50_us"), 0.0);
    row.period_p99_us = value_at<double>(s, P("/plant_summary/loop/period_p99_us"), 0.0);
  }
  return row;
}

bool parse_double(std::string_view text, double& out) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size();
}

}  // namespace

std::vector<RunRow> archived_runs(const fs::path& out, std::size_t limit) {
  std::vector<std::pair<fs::file_time_type, RunRow>> found;
  std::error_code ec;
  for (fs::directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.empty() || name.front() == '.' || !it->is_directory(ec)) continue;
    const auto summary = read_summary(it->path());
    if (!summary) continue;
    found.emplace_back(fs::last_write_time(it->path() / "summary.json", ec), row_of(name, *summary));
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  if (found.size() > limit) found.erase(found.begin(), found.end() - static_cast<std::ptrdiff_t>(limit));
  std::vector<RunRow> rows;
  for (auto& [time, row] : found) rows.push_back(std::move(row));
  return rows;
}

std::optional<RunView> archived_view(const fs::path& out, const std::string& id, std::int64_t after,
                                     const LiveRunsLimits& limits) {
  const fs::path dir = out / id;
  const auto summary = read_summary(dir);
  if (!summary) return std::nullopt;
  const RunRow row = row_of(id, *summary);
  const fs::path csv = dir / "trajectory.csv";
  std::error_code ec;
  const auto bytes = fs::file_size(csv, ec);
  if (ec || bytes > kMaxTrajectoryBytes) throw std::runtime_error(csv.string() + ": missing or too large to show");
  std::ifstream in(csv);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(csv.string() + ": empty");
  const auto columns = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
  if (columns < 6 || (columns - 2) % 4 != 0) throw std::runtime_error(csv.string() + ": unexpected header " + line);
  const std::size_t dim = (columns - 2) / 4;
  const double h = value_at<double>(*summary, nlohmann::json::json_pointer("/h"), 0.0);
  // Replayed through a one-run snapshot, so a stored run is decimated and marked exactly as a live one.
  LiveRunsLimits one = limits;
  one.runs = 1;
  LiveRuns replay(one);
  replay.start({id, "", row.scenario, dim, h, row.steps, std::vector<double>(dim, 0.0)});
  std::vector<double> cells(columns);
  std::int64_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    std::size_t begin = 0;
    for (std::size_t c = 0; c < columns; ++c) {
      const std::size_t end = c + 1 < columns ? line.find(',', begin) : line.size();
      if (end == std::string::npos || !parse_double(std::string_view(line).substr(begin, end - begin), cells[c])) {
        throw std::runtime_error(csv.string() + ":" + std::to_string(line_no) + ": expected " +
                                 std::to_string(columns) + " numbers");
      }
      begin = end + 1;
    }
    const std::span<const double> all(cells);
    replay.add_row(id, static_cast<std::int64_t>(cells[0]), all.subspan(2, dim), all.subspan(2 + dim, dim),
                   all.subspan(2 + 3 * dim, dim));
  }
  RunFinish finish;
  finish.status = row.status;
  finish.steps = row.steps;
  finish.ise = row.ise;
  finish.faults = row.faults;
  finish.late_commands = row.late_commands.value_or(0);
  finish.missing_commands = row.missing_commands.value_or(0);
  finish.period_p50_us = row.period_p50_us.value_or(0.0);
  finish.period_p99_us = row.period_p99_us.value_or(0.0);
  replay.finish(id, finish);
  auto view = replay.view(id, after);
  if (view) view->row = row;
  return view;
}

}  // namespace pma::web
