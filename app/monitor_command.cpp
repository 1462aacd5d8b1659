#include "app/monitor_command.hpp"

#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli_checks.hpp"
#include "app/dds_options.hpp"
#include "app/web_controls.hpp"
#include "app/web_options.hpp"
#include "monitor/node/monitor_node.hpp"
#include "transport/health.hpp"

namespace pma {
namespace {

struct MonitorCommandOptions {
  DdsCliOptions dds;
  std::string out = "out";
  bool plots = true;
  bool status_line = true;
  bool ready_after_plant = false;
  WebCliOptions web;
};

void run_monitor(const MonitorCommandOptions& o) {
  // stdout carries the table of finished runs; every log line goes to stderr.
  spdlog::set_default_logger(
      std::make_shared<spdlog::logger>("monitor", std::make_shared<spdlog::sinks::stderr_color_sink_mt>()));
  MonitorNodeOptions options;
  options.domain = o.dds.domain;
  options.transport = o.dds.parsed_transport();
  options.runs.insert(o.dds.runs.begin(), o.dds.runs.end());
  options.out = o.out;
  options.plots = o.plots;
  options.status_line = o.status_line;
  options.ready_after_plant = o.ready_after_plant;
  // The page is up before the monitor joins the domain (which may wait for a plant), so its address is printed at
  // once; it shows the runs as the monitor starts recording them.
  net::watch_for_shutdown();  // first: a signal during the start-up is a stop request too, even as PID 1
  std::unique_ptr<web::WebServer> web_view;
  if (o.web.enabled()) {
    options.live = std::make_shared<web::LiveRuns>();
    std::optional<web::WebControls> controls;
    if (o.web.controls) controls = make_web_controls(o.dds, options.live);
    web_view = start_web_view(o.web, o.out, {}, options.live, std::move(controls));
  }
  MonitorNode monitor(std::move(options));
  spdlog::info("monitor: domain {}, transport {}, recording {} into {}", o.dds.domain, o.dds.transport,
               o.dds.runs.empty() ? std::string("every run") : fmt::format("runs {}", fmt::join(o.dds.runs, ", ")),
               o.out);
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
  add_dds_options(cmd, options->dds, true);
  cmd->add_option("--out,-o", options->out, "Output folder")->capture_default_str();
  cmd->add_flag("!--no-plots", options->plots, "Skip the PNG plots");
  cmd->add_flag("!--no-status", options->status_line, "No live status line (it is only shown on a terminal)");
  cmd->add_flag("--ready-after-plant", options->ready_after_plant,
                "Report ready only once a plant's state and summary writers are matched (at most 30 s; `pma run` "
                "uses it, so that its START goes out only when this monitor will get the whole run)");
  add_web_options(cmd, options->web, true);
  cmd->callback([options] {
    cli::require_output_folder("--out", options->out);
    run_monitor(*options);
  });
}

}  // namespace pma
