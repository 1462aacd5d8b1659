#include "app/node_commands.hpp"

#include <memory>

#include "app/cli_checks.hpp"
#include "app/dds_options.hpp"
#include "controller/node/controller_node.hpp"
#include "plant/node/plant_node.hpp"
#include "transport/health.hpp"

namespace pma {

void add_node_commands(CLI::App& app) {
  auto plant = std::make_shared<DdsCliOptions>();
  auto command_timeout_ms = std::make_shared<int>(5000);
  auto plant_scheduling = std::make_shared<LoopScheduling>();
  auto spin_us = std::make_shared<int>(0);
  auto jitter_log = std::make_shared<std::string>();
  CLI::App* p = app.add_subcommand("plant",
                                   "Run the plant participant: simulates the DS robot for every run "
                                   "started on the domain (lockstep or real time), until SIGTERM.");
  add_dds_options(p, *plant, true, true);
  p->add_option("--command-timeout-ms", *command_timeout_ms, "Lockstep: longest wait for one command")
      ->check(cli::integer_in(schema::Range::at_least(1)))
      ->capture_default_str();
  add_loop_scheduling_options(p, *plant_scheduling);
  p->add_option("--spin-us", *spin_us,
                "Real time: wake this many microseconds before each tick and wait for it busy (0: sleep to it)")
      ->type_name("US")
      ->check(cli::integer_in(schema::Range::closed(0, kMaxSpinUs)))
      ->capture_default_str();
  p->add_option("--jitter-log", *jitter_log,
                "Real time: write each run's tick jitter (one tick a line, us) to this file when the run ends")
      ->type_name("FILE");
  p->callback([plant, command_timeout_ms, plant_scheduling, spin_us, jitter_log] {
    PlantNodeOptions o;
    o.domain = plant->domain;
    o.transport = plant->parsed_transport();
    o.runs = {plant->runs.begin(), plant->runs.end()};
    o.run_prefixes = plant->run_prefixes;
    o.partition = plant->partition;
    o.command_timeout = std::chrono::milliseconds(*command_timeout_ms);
    o.scheduling = *plant_scheduling;
    o.spin = std::chrono::microseconds(*spin_us);
    o.jitter_log = *jitter_log;
    PlantNode(o).serve();
  });

  auto controller = std::make_shared<DdsCliOptions>();
  auto take_over = std::make_shared<std::string>();
  auto controller_scheduling = std::make_shared<LoopScheduling>();
  CLI::App* c = app.add_subcommand("controller",
                                   "Run the controller participant (the scenario's PMA or "
                                   "baseline law) for every run started on the domain, until SIGTERM.");
  add_dds_options(c, *controller, true, true);
  c->add_option("--take-over", *take_over,
                "Take over the live real-time run RUN from its controller: serve only it, from the step the plant "
                "hands over (the law starts fresh there), and exit when it ends; exit 1 when refused")
      ->type_name("RUN")
      ->check(check_run_id, "RUN_ID");
  add_loop_scheduling_options(c, *controller_scheduling);
  c->callback([controller, take_over, controller_scheduling] {
    ControllerNodeOptions o;
    o.domain = controller->domain;
    o.transport = controller->parsed_transport();
    o.runs = {controller->runs.begin(), controller->runs.end()};
    o.take_over = *take_over;
    if (!take_over->empty()) o.runs = {*take_over};
    o.run_prefixes = controller->run_prefixes;
    o.partition = controller->partition;
    o.scheduling = *controller_scheduling;
    net::watch_for_shutdown();  // first: a signal during the start-up is a stop request too, even as PID 1
    ControllerNode(o).serve();
  });
}

}  // namespace pma
