#include "app/monitor_command.hpp"

#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/dds/dds_node.hpp"
#include "common/dds/messages.hpp"
#include "monitor/monitor_node.hpp"

namespace pma {
namespace {

struct MonitorCommandOptions {
  int domain = 0;
  std::string transport = "shm";
  std::vector<std::string> runs;
  std::string out = "out";
  bool plots = true;
  bool status_line = true;
};

void run_monitor(const MonitorCommandOptions& o) {
  // stdout carries the table of finished runs; every log line goes to stderr.
  spdlog::set_default_logger(
      std::make_shared<spdlog::logger>("monitor", std::make_shared<spdlog::sinks::stderr_color_sink_mt>()));
  MonitorNodeOptions options;
  options.domain = o.domain;
  options.transport = net::parse_transport(o.transport);
  options.runs.insert(o.runs.begin(), o.runs.end());
  options.out = o.out;
  options.plots = o.plots;
  options.status_line = o.status_line;
  MonitorNode monitor(std::move(options));
  spdlog::info("monitor: domain {}, transport {}, recording {} into {}", o.domain, o.transport,
               o.runs.empty() ? std::string("every run") : fmt::format("runs {}", fmt::join(o.runs, ", ")), o.out);
  monitor.serve();
}

}  // namespace

void add_monitor_command(CLI::App& app) {
  auto options = std::make_shared<MonitorCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "monitor",
      "The monitor participant: records every run it observes (state, reference, summary) into "
      "OUT/<run_id>/trajectory.csv, summary.json, time.png and phase.png, the same files as `pma simulate`, appends "
      "one line per run to OUT/runs.csv and prints it; runs until SIGINT/SIGTERM.");
  cmd->add_option("--domain", options->domain, "DDS domain id")->capture_default_str()->check(CLI::Range(0, 232));
  cmd->add_option("--transport", options->transport, "shm (this machine), loopback (UDP on 127.0.0.1) or network")
      ->capture_default_str()
      ->check(CLI::IsMember({"shm", "loopback", "network"}));
  cmd->add_option("--run", options->runs, "Record only this run id (repeatable; default: every run)")
      ->allow_extra_args(false)
      ->check(
          [](const std::string& id) {
            try {
              net::validate_run_id(id);
              return std::string();
            } catch (const std::invalid_argument& e) {
              return std::string(e.what());
            }
          },
          "RUN_ID");
  cmd->add_option("--out,-o", options->out, "Output folder")->capture_default_str();
  cmd->add_flag("!--no-plots", options->plots, "Skip the PNG plots");
  cmd->add_flag("!--no-status", options->status_line, "No live status line (it is only shown on a terminal)");
  cmd->callback([options] { run_monitor(*options); });
}

}  // namespace pma
