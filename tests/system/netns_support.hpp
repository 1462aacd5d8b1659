#pragma once
// Hosts emulated on this machine for the multi-host system tests: Linux network namespaces joined by a bridge that
// floods no multicast, as on networks where multicast does not pass (docs/dds.md, "Across hosts").

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "process/child_process.hpp"
#include "system_support.hpp"

namespace pma::system_test {

inline const fs::path kIp = "/usr/sbin/ip";

/// N hosts, each a network namespace with `lo` and one `eth0` at 10.X.Y.(n+1)/24, their veth peers ports of one
/// bridge in a namespace of its own. Nothing is connected to this machine's own interfaces, so no traffic leaves the
/// namespaces; the bridge has multicast snooping off and `mcast_flood off` on every port, so no multicast crosses it
/// (broadcast, for ARP, does). Names and subnet are unique to the process and the instance. The destructor deletes
/// everything made, the processes started in the namespaces killed by PID first, also when an assertion failed.
class NetnsHosts {
 public:
  /// Empty when namespaces can be made here; else why not, for GTEST_SKIP.
  static std::string unavailable_reason() {
    if (::geteuid() != 0) return "network namespaces need root (euid " + std::to_string(::geteuid()) + ")";
    if (!fs::exists(kIp)) return kIp.string() + " is not installed (iproute2)";
    const std::string probe = "pma" + std::to_string(::getpid()) + "probe";
    const fs::path log = fs::temp_directory_path() / (probe + ".log");
    const bool made = run_ip_quietly({"netns", "add", probe}, log);
    const std::string why = made ? "" : "`ip netns add` failed: " + slurp(log);
    if (made) run_ip_quietly({"netns", "del", probe}, log);
    fs::remove(log);
    return why;
  }

  /// Makes `hosts` namespaces; throws std::runtime_error (with the output of `ip`) after deleting what it made.
  NetnsHosts(int hosts, const fs::path& log_dir) : log_(log_dir / "netns.log") {
    static int instance = 0;
    const int k = instance++;
    const std::string stem = "pma" + std::to_string(::getpid()) + "x" + std::to_string(k);
    subnet_ = "10." + std::to_string(100 + k % 100) + "." + std::to_string(1 + ::getpid() % 250) + ".";
    delete_stale_namespaces();
    try {
      bridge_ns_ = stem + "br";
      ip({"netns", "add", bridge_ns_});
      made_.push_back(bridge_ns_);
      ip({"-n", bridge_ns_, "link", "add", "br0", "type", "bridge", "mcast_snooping", "0"});
      ip({"-n", bridge_ns_, "link", "set", "br0", "up"});
      for (int n = 0; n < hosts; ++n) {
        const std::string ns = stem + "h" + std::to_string(n);
        const std::string port = "p" + std::to_string(n);
        ip({"netns", "add", ns});
        made_.push_back(ns);
        hosts_.push_back(ns);
        ip({"link", "add", "eth0", "netns", ns, "type", "veth", "peer", "name", port, "netns", bridge_ns_});
        ip({"-n", bridge_ns_, "link", "set", port, "master", "br0"});
        ip({"-n", bridge_ns_, "link", "set", "dev", port, "type", "bridge_slave", "mcast_flood", "off"});
        ip({"-n", bridge_ns_, "link", "set", port, "up"});
        ip({"-n", ns, "addr", "add", address(n) + "/24", "dev", "eth0"});
        ip({"-n", ns, "link", "set", "lo", "up"});
        ip({"-n", ns, "link", "set", "eth0", "up"});
      }
    } catch (...) {
      clean_up();
      throw;
    }
  }
  ~NetnsHosts() { clean_up(); }
  NetnsHosts(const NetnsHosts&) = delete;
  NetnsHosts& operator=(const NetnsHosts&) = delete;

  [[nodiscard]] int size() const { return static_cast<int>(hosts_.size()); }
  [[nodiscard]] const std::string& name(int host) const { return hosts_.at(host); }
  [[nodiscard]] std::string address(int host) const { return subnet_ + std::to_string(host + 1); }

  /// Starts `program args...` in the namespace of `host`, with `env` (NAME=VALUE) added to its environment. `ip netns
  /// exec`, `setpriv` and `env` replace themselves with the program, so the pid is the program's. Owned here: killed
  /// by PID before the namespaces go; and SIGKILLed by the kernel if this process dies first (a discovery server
  /// does not watch its parent as `pma` does).
  ChildProcess& start(int host, const fs::path& program, const std::vector<std::string>& args, const fs::path& log,
                      const std::vector<std::string>& env = {}) {
    std::vector<std::string> all{"netns",       "exec",    name(host),    "/usr/bin/setpriv",
                                 "--pdeathsig", "SIGKILL", "/usr/bin/env"};
    all.insert(all.end(), env.begin(), env.end());
    all.push_back(program.string());
    all.insert(all.end(), args.begin(), args.end());
    processes_.push_back(std::make_unique<ChildProcess>(kIp, all, log));
    return *processes_.back();
  }
  ChildProcess& start_pma(int host, const std::vector<std::string>& args, const fs::path& log,
                          const std::vector<std::string>& env = {}) {
    return start(host, pma_binary(), args, log, env);
  }
  /// `pma args...` in `host` to completion (bounded); its exit code, -1 if it was killed on the timeout.
  int run_pma(int host, const std::vector<std::string>& args, const fs::path& log,
              const std::vector<std::string>& env = {}, std::chrono::milliseconds timeout = 90s) {
    return wait_exit(start_pma(host, args, log, env), timeout);
  }

  /// Packets the `host` sent (`tx`) or received (`rx`) on its eth0 so far: the kernel's counters, the witness that
  /// the data crossed the bridge rather than shared memory.
  std::uint64_t packets(int host, const std::string& direction) {
    const fs::path out = log_.parent_path() / (name(host) + ".link.json");
    fs::remove(out);
    ChildProcess p(kIp, {"-n", name(host), "-s", "-j", "link", "show", "eth0"}, out);
    if (wait_exit(p, 10s) != 0) throw std::runtime_error("ip -s link show failed: " + slurp(out));
    const auto link = nlohmann::json::parse(slurp(out));
    fs::remove(out);
    return link.at(0).at("stats64").at(direction).at("packets").get<std::uint64_t>();
  }

  /// Lets multicast cross the bridge (`mcast_flood on` on every port), or blocks it again: a test's control that a
  /// failure without it is the bridge's doing.
  void flood_multicast(bool on) {
    for (int n = 0; n < size(); ++n) {
      ip({"-n", bridge_ns_, "link", "set", "dev", "p" + std::to_string(n), "type", "bridge_slave", "mcast_flood",
          on ? "on" : "off"});
    }
  }

  /// The pids of the processes in the namespace of `host` (`ip netns pids`).
  std::vector<pid_t> pids_in(int host) { return pids_in_namespace(name(host)); }

 private:
  static bool run_ip_quietly(const std::vector<std::string>& args, const fs::path& log) {
    ChildProcess p(kIp, args, log);
    return wait_exit(p, 10s) == 0;
  }

  void ip(const std::vector<std::string>& args) {
    {
      std::ofstream out(log_, std::ios::app);
      out << "ip";
      for (const auto& a : args) out << ' ' << a;
      out << '\n';
    }
    ChildProcess p(kIp, args, log_);
    if (wait_exit(p, 10s) != 0) throw std::runtime_error("ip " + args.at(0) + " ... failed: " + p.log_tail());
  }

  std::vector<pid_t> pids_in_namespace(const std::string& ns) {
    const fs::path out = log_.parent_path() / (ns + ".pids");
    fs::remove(out);
    ChildProcess p(kIp, {"netns", "pids", ns}, out);
    wait_exit(p, 10s);
    std::vector<pid_t> pids;
    std::istringstream in(slurp(out));
    for (pid_t pid = 0; in >> pid;) pids.push_back(pid);
    fs::remove(out);
    return pids;
  }

  // What an instance in a process that no longer runs left (it was killed before its destructor): namespaces of
  // this class's names only, their processes killed by PID first.
  void delete_stale_namespaces() {
    const fs::path list = log_.parent_path() / "netns.list";
    fs::remove(list);
    ChildProcess p(kIp, {"netns", "list"}, list);
    wait_exit(p, 10s);
    static const std::regex ours("^pma([0-9]+)x[0-9]+(br|h[0-9]+)$");
    std::istringstream in(slurp(list));
    fs::remove(list);
    for (std::string line; std::getline(in, line);) {
      const std::string ns = line.substr(0, line.find(' '));  // "NAME (id: N)"
      std::smatch m;
      if (!std::regex_match(ns, m, ours)) continue;
      const pid_t creator = static_cast<pid_t>(std::stol(m[1].str()));
      if (creator == ::getpid() || ::kill(creator, 0) == 0 || errno != ESRCH) continue;
      for (pid_t pid : pids_in_namespace(ns)) ::kill(pid, SIGKILL);
      std::ofstream(log_, std::ios::app) << "deleting the stale namespace " << ns << '\n';
      ChildProcess del(kIp, {"netns", "del", ns}, log_);
      wait_exit(del, 10s);
    }
  }

  // Every process this object started, then any process they left in a namespace (a child of one of them), is
  // killed by PID; then the namespaces go, and the veths and the bridge with them.
  void clean_up() noexcept {
    try {
      for (auto& p : processes_) p->kill();
      for (const std::string& ns : made_) {
        for (pid_t pid : pids_in_namespace(ns)) {
          std::ofstream(log_, std::ios::app) << "killing pid " << pid << " left in " << ns << '\n';
          ::kill(pid, SIGKILL);
        }
      }
      for (auto it = made_.rbegin(); it != made_.rend(); ++it) {
        ChildProcess p(kIp, {"netns", "del", *it}, log_);
        wait_exit(p, 10s);
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << "cleaning up the namespaces: " << e.what();
    }
    made_.clear();
  }

  fs::path log_;
  std::string subnet_;
  std::string bridge_ns_;
  std::vector<std::string> made_;   // every namespace made, the bridge's first
  std::vector<std::string> hosts_;  // the hosts' namespaces, by host number
  std::vector<std::unique_ptr<ChildProcess>> processes_;
};

}  // namespace pma::system_test
