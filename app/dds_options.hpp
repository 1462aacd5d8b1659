#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "common/dds/dds_node.hpp"
#include "common/dds/messages.hpp"

namespace pma {

/// The options every DDS subcommand shares.
struct DdsCliOptions {
  int domain = 0;
  std::string transport = "shm";
  std::vector<std::string> runs;

  [[nodiscard]] net::Transport parsed_transport() const { return net::parse_transport(transport); }
};

inline void add_dds_options(CLI::App* cmd, DdsCliOptions& o, bool with_runs) {
  cmd->add_option("--domain,-d", o.domain, "DDS domain id (every test uses its own)")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  cmd->add_option("--transport", o.transport,
                  "shm (this machine only), loopback (UDP 127.0.0.1), network (all interfaces; or set "
                  "FASTRTPS_DEFAULT_PROFILES_FILE to an XML profile)")
      ->check(CLI::IsMember({"shm", "loopback", "network"}))
      ->capture_default_str();
  if (with_runs) {
    cmd->add_option("--run", o.runs, "Serve only these run ids (repeatable; default: every run)")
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
  }
}

}  // namespace pma
