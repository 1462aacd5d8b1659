#include "app/worker_command.hpp"

#include <memory>
#include <sstream>

#include "app/cli_checks.hpp"
#include "app/dds_options.hpp"
#include "config/config_error.hpp"
#include "optimizer/node/worker_node.hpp"
#include "optimizer/tuning/campaign_config.hpp"
#include "process/child_process.hpp"

namespace pma {
namespace {

struct WorkerCliOptions {
  DdsCliOptions dds;
  optimizer::WorkerOptions worker;
  std::string backends = "inproc,dds";
  int cpu = -1;
};

}  // namespace

void add_worker_command(CLI::App& app) {
  auto o = std::make_shared<WorkerCliOptions>();
  o->worker.name = optimizer::default_worker_name();
  CLI::App* cmd = app.add_subcommand(
      "worker",
      "Evaluate tuning episodes on request for every campaign on the domain (`pma optimize CAMPAIGN.yaml`), until "
      "SIGTERM: start any number, on any machine of the domain, at any time. Backends: inproc (the episode in this "
      "process) and dds (a lockstep run through this worker's own plant and controller participants).");
  add_dds_options(cmd, o->dds, false);
  cmd->add_option("--name", o->worker.name,
                  "Worker name, unique on the domain (default <host>-<16 random hexadecimal digits>); a worker whose "
                  "name is already live on the domain exits with status 2")
      ->capture_default_str();
  cmd->add_option("--name-check", o->worker.name_check_s,
                  "Seconds to listen for a live worker of the same name before serving (0: no check)")
      ->check(cli::number_in(schema::Range::closed(0, 600)))
      ->capture_default_str();
  cmd->add_option("--capacity", o->worker.capacity, "Requests held at once (one running, the rest queued)")
      ->check(cli::integer_in(schema::Range::closed(1, 16)))
      ->capture_default_str();
  const std::string inproc(to_string(optimizer::Backend::inproc));
  const std::string dds(to_string(optimizer::Backend::dds));
  cmd->add_option("--backends", o->backends, "Backends offered: inproc, dds or inproc,dds")
      ->check(CLI::IsMember({inproc, dds, inproc + "," + dds, dds + "," + inproc}))
      ->capture_default_str();
  cmd->add_option("--log-dir", o->worker.log_dir, "Folder of the dds backend's plant and controller logs")
      ->capture_default_str();
  cmd->add_option("--episode-timeout", o->worker.episode_timeout_s, "dds: longest wait for one episode (s)")
      ->check(cli::number_in(schema::Range::above(0)))
      ->capture_default_str();
  cmd->add_option(
         "--cpu", o->cpu,
         "Pin this worker and its dds backend's plant and controller to this CPU (a lockstep loop on one "
         "core wakes its processes without crossing cores; `pma optimize` pins its local workers when they are "
         "one per CPU; default: not pinned)")
      ->check(cli::integer_in(schema::Range::at_least(0)));
  cmd->callback([o] {
    o->worker.domain = o->dds.domain;
    o->worker.transport = o->dds.parsed_transport();
    o->worker.inproc = false;
    o->worker.dds = false;
    std::istringstream list(o->backends);
    for (std::string name; std::getline(list, name, ',');) {
      const auto backend = optimizer::parse_backend(name);  // IsMember let only backends through
      if (backend == optimizer::Backend::inproc) o->worker.inproc = true;
      if (backend == optimizer::Backend::dds) o->worker.dds = true;
    }
    try {
      optimizer::validate(o->worker);
      if (o->cpu >= 0) pin_to_cpu(o->cpu);  // before any thread: they and the children inherit it
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
    try {
      optimizer::WorkerNode worker(o->worker);
      worker.serve();
    } catch (const optimizer::WorkerNameTaken& e) {
      throw ConfigError(e.what());  // a usage error: exit status 2
    }
  });
}

}  // namespace pma
