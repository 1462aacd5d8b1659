#pragma once

#include <CLI/CLI.hpp>

#include <chrono>
#include <string>
#include <vector>

#include "app/cli_checks.hpp"
#include "process/loop_scheduling.hpp"
#include "transport/messages.hpp"
#include "transport/transport_options.hpp"

namespace pma {

/// The highest CPU number --cpu takes (a cpu_set_t holds 1024).
inline constexpr int kMaxCpu = 1023;
/// The longest --spin-us: a spin is a short wait before a tick, never the tick itself.
inline constexpr int kMaxSpinUs = 1000;

/// The options every DDS subcommand shares.
struct DdsCliOptions {
  int domain = 0;
  std::string transport = "shm";
  std::vector<std::string> runs;
  std::vector<std::string> run_prefixes;
  std::string partition;

  [[nodiscard]] net::Transport parsed_transport() const { return net::parse_transport(transport); }
};

/// A CLI11 check that accepts a valid run id (or prefix of one: the same characters, 1 to 64 of them).
inline std::string check_run_id(const std::string& id) {
  try {
    net::validate_run_id(id);
    return std::string();
  } catch (const std::invalid_argument& e) {
    return std::string(e.what());
  }
}

/// --rt-priority and --cpu of a participant with a loop (the plant, the controller): into `o`.
inline void add_loop_scheduling_options(CLI::App* cmd, LoopScheduling& o) {
  cmd->add_option("--rt-priority", o.rt_priority,
                  "Run the loop threads under SCHED_FIFO at this priority (1..99) with locked memory; when the "
                  "system refuses, a warning and normal scheduling (the run's summary says which)")
      ->type_name("N")
      ->check(cli::integer_in(schema::Range::closed(1, 99)));
  cmd->add_option("--cpu", o.cpu,
                  "Pin the participant's threads to this CPU; when the system refuses, a warning and any CPU")
      ->type_name("CPU")
      ->check(cli::integer_in(schema::Range::closed(0, kMaxCpu)));
}

/// with_runs: --run (the runs to serve); with_run_prefixes: also --run-prefix, for the participants that serve the
/// runs of a tuning worker (`--run-prefix <worker>-`).
inline void add_dds_options(CLI::App* cmd, DdsCliOptions& o, bool with_runs, bool with_run_prefixes = false) {
  cmd->add_option("--domain,-d", o.domain, "DDS domain id (every test uses its own)")
      ->check(cli::integer_in(schema::Range::closed(0, 232)))
      ->capture_default_str();
  cmd->add_option("--transport", o.transport,
                  "shm (this machine only), loopback (UDP 127.0.0.1), network (all interfaces); a participant "
                  "profile of --dds-profile replaces it")
      ->check(CLI::IsMember({"shm", "loopback", "network"}))
      ->capture_default_str();
  cmd->add_option_function<std::string>(
         "--dds-profile", [](const std::string& choice) { net::set_profile(choice); },
         "Fast DDS XML profile file for this process and the ones it starts, as `fastdds discovery -x`: FILE for its "
         "is_default_profile=\"true\" participant profile (none: --transport decides), NAME@FILE for profile NAME "
         "(sets " +
             std::string(net::kProfilesFileEnv) + " and " + net::kProfileNameEnv +
             "; shipped files in profiles/). The file may also redefine the endpoint QoS profiles "
             "pma_<stream|queue|latest>_<writer|reader>")
      ->type_name("[NAME@]FILE");
  // After the options above: a bad profile file, profile name or ROS_DISCOVERY_SERVER is a command-line error (exit
  // status 2) before any participant starts, where Fast DDS would only log it.
  cmd->parse_complete_callback([] {
    try {
      (void)net::profile_choice();
    } catch (const net::DdsError& e) {
      throw CLI::ValidationError(e.what());
    }
  });
  cmd->add_option_function<long>(
         "--emulate-latency", [](const long& us) { net::set_emulated_latency(std::chrono::microseconds(us)); },
         "Emulate a network link: every DDS message this process and the ones it starts receive is handed on US "
         "microseconds late (lockstep numbers do not change, only the loop's timing; sets " +
             std::string(net::kEmulatedLatencyEnv) + ")")
      ->type_name("US")
      ->check(cli::integer_in(schema::Range::closed(0, static_cast<double>(net::kMaxEmulatedLatencyUs))));
  if (with_runs) {
    cmd->add_option("--run", o.runs, "Serve only these run ids (repeatable; default: every run)")
        ->allow_extra_args(false)
        ->check(check_run_id, "RUN_ID");
  }
  if (with_run_prefixes) {
    cmd->add_option("--run-prefix", o.run_prefixes,
                    "Also serve every run whose id starts with this prefix (repeatable; with neither --run nor "
                    "--run-prefix: every run)")
        ->allow_extra_args(false)
        ->check(check_run_id, "PREFIX");
    cmd->add_option("--partition", o.partition,
                    "DDS partition: meet only participants of the same partition (a tuning worker starts its "
                    "private plant and controller in one; default: the domain's default partition)")
        ->check(check_run_id, "NAME");
  }
}

}  // namespace pma
