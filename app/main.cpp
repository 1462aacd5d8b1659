// pma: one program, one subcommand per participant or tool, so a single binary deploys in one image.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <iostream>
#include <string>

#include "app/campaign_command.hpp"
#include "app/disturb_command.hpp"
#include "app/exit_codes.hpp"
#include "app/monitor_command.hpp"
#include "app/node_commands.hpp"
#include "app/optimize_command.hpp"
#include "app/params_command.hpp"
#include "app/run_command.hpp"
#include "app/simulate_command.hpp"
#include "app/start_command.hpp"
#include "app/worker_command.hpp"
#include "config/config_error.hpp"
#include "process/child_process.hpp"

int main(int argc, char** argv) {
  pma::exit_with_parent();
  CLI::App app{
      "pma: para-model agent (PMA) control of dynamical-system robot reaching motions.\n"
      "Run `pma simulate --all` for the paper's experiments in-process."};
  app.set_version_flag("--version", std::string("pma ") + PMA_VERSION);
  app.require_subcommand(1);
  pma::add_simulate_command(app);
  pma::add_optimize_command(app);
  pma::add_worker_command(app);
  pma::add_campaign_command(app);
  pma::add_run_command(app);
  pma::add_start_command(app);
  pma::add_node_commands(app);
  pma::add_monitor_command(app);
  pma::add_disturb_command(app);
  pma::add_gains_command(app);
  pma::add_params_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command's own exit status, its message already printed
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // A command-line error is an input error like a bad file: one line, exit status 2 (README.md).
    std::string message = e.what();
    std::replace(message.begin(), message.end(), '\n', ' ');
    std::cerr << "error: " << message << '\n';
    return pma::exit_code::kUsage;
  } catch (const pma::ConfigError& e) {
    std::cerr << "error: " << e.what() << '\n';
    return pma::exit_code::kUsage;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return pma::exit_code::kError;
  }
  return 0;
}
