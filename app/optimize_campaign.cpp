#include "app/optimize_campaign.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "app/campaign_command.hpp"
#include "config/config_error.hpp"
#include "optimizer/node/campaign.hpp"
#include "optimizer/output/campaign_report.hpp"
#include "process/child_process.hpp"
#include "process/unique_id.hpp"
#include "transport/health.hpp"
#include "transport/transport_options.hpp"

namespace pma {
namespace {

using namespace pma::optimizer;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "-";
  if (s < 60) return fmt::format("{:.0f} s", s);
  if (s < 3600) return fmt::format("{:.0f}m{:02.0f}s", std::floor(s / 60), std::fmod(s, 60));
  return fmt::format("{:.0f}h{:02.0f}m", std::floor(s / 3600), std::fmod(s / 60, 60));
}

/// The live view: on a terminal one line per study (evaluations, best ISE, rate, ETA), redrawn 4 times a second
/// under a pool line (workers, in flight, re-sent, duplicates); otherwise plain log lines every 5 s per study that
/// moved, and one when a study starts and ends.
class ProgressBoard {
 public:
  ProgressBoard(const CampaignConfig& config, std::function<PoolStats()> pool, bool quiet)
      : pool_(std::move(pool)), quiet_(quiet), tty_(::isatty(STDERR_FILENO) != 0) {
    for (const StudyConfig& s : config.studies) {
      order_.push_back(s.id);
      rows_[s.id].budget = s.tuning.options.stop.max_evaluations;
    }
    if (!quiet_) thread_ = std::thread([this] { loop(); });
  }

  ~ProgressBoard() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
    if (!quiet_ && tty_) draw(true);
  }

  CampaignObserver observer() {
    CampaignObserver o;
    o.study_started = [this](const StudyConfig& s, std::int64_t stored) {
      std::lock_guard lock(mutex_);
      Row& r = rows_[s.id];
      r.state = StudyStatus::running;
      r.stored = stored;
      r.started = Clock::now();
      if (!quiet_ && !tty_) {
        std::cerr << fmt::format("study {}: started ({} on {}, seed {}, {} backend, {} evaluations{})\n", s.id,
                                 to_string(s.tuning.options.algorithm), s.scenario.name, s.tuning.options.seed,
                                 to_string(s.backend), r.budget, stored > 0 ? fmt::format(", {} stored", stored) : "");
      }
    };
    o.evaluation = [this](const std::string& id, const EvaluationRecord& e) {
      std::lock_guard lock(mutex_);
      Row& r = rows_[id];
      r.done = e.id + 1;
      r.best = e.best;
      if (e.id >= r.stored) {
        if (r.fresh == 0) r.first_fresh = Clock::now();
        ++r.fresh;
        r.last_fresh = Clock::now();
      }
    };
    o.study_finished = [this](const StudyRecord& s) {
      std::lock_guard lock(mutex_);
      Row& r = rows_[s.id];
      r.state = s.status;
      r.done = s.evaluations > 0 ? s.evaluations : r.done;
      if (s.best_f) r.best = *s.best_f;
      if (!quiet_ && !tty_) {
        std::cerr << fmt::format("study {}: {} after {} evaluations, best ISE {}{}\n", s.id, to_string(s.status),
                                 r.done, s.best_f ? fmt::format("{:.4e}", *s.best_f) : "-",
                                 s.message.empty() ? "" : " (" + s.message + ")");
      }
    };
    return o;
  }

 private:
  struct Row {
    std::int64_t budget = 0;
    std::int64_t done = 0;
    std::int64_t stored = 0;
    std::int64_t fresh = 0;
    std::int64_t logged = -1;
    double best = std::numeric_limits<double>::quiet_NaN();
    StudyStatus state = StudyStatus::pending;
    Clock::time_point started, first_fresh, last_fresh;
  };

  [[nodiscard]] std::string line(const std::string& id, const Row& r) const {
    double rate = 0.0;
    if (r.fresh > 1)
      rate = static_cast<double>(r.fresh - 1) / std::chrono::duration<double>(r.last_fresh - r.first_fresh).count();
    const double eta = rate > 0 ? static_cast<double>(r.budget - r.done) / rate : -1;
    const int width = 20;
    const auto filled =
        static_cast<int>(width * std::min<double>(1.0, static_cast<double>(r.done) /
                                                           static_cast<double>(std::max<std::int64_t>(r.budget, 1))));
    return fmt::format("{:<28} [{}{}] {:>5}/{:<5} best {:>10}  {:>8} ev/s  ETA {:>6}  {}", id, std::string(filled, '#'),
                       std::string(width - filled, '.'), r.done, r.budget,
                       std::isnan(r.best) ? "-" : fmt::format("{:.4e}", r.best),
                       rate > 0 ? fmt::format("{:.1f}", rate) : "-",
                       r.state == StudyStatus::running ? format_duration(eta) : "-", to_string(r.state));
  }

  void draw(bool final) {
    const PoolStats p = pool_();
    std::lock_guard lock(mutex_);
    std::string out;
    if (lines_ > 0) out += fmt::format("\x1b[{}A", lines_);
    std::vector<std::string> text;
    text.push_back(
        fmt::format("workers {}  in flight {}  waiting {}  accepted {}  re-sent {}  duplicates ignored {}  "
                    "workers lost {}",
                    p.workers, p.in_flight, p.pending, p.accepted, p.resent, p.duplicates, p.lost_workers));
    std::size_t shown = 0;
    std::size_t hidden_done = 0;
    std::size_t hidden_pending = 0;
    for (const std::string& id : order_) {
      const Row& r = rows_.at(id);
      const bool show = order_.size() <= 24 || r.state == StudyStatus::running || final;
      if (!show || (shown >= 40 && !final)) {
        (r.state == StudyStatus::pending ? hidden_pending : hidden_done)++;
        continue;
      }
      text.push_back(line(id, r));
      ++shown;
    }
    if (hidden_done + hidden_pending > 0) {
      text.push_back(fmt::format("... {} more studies ({} pending)", hidden_done + hidden_pending, hidden_pending));
    }
    for (const auto& t : text) out += "\x1b[2K" + t + "\n";
    lines_ = final ? 0 : static_cast<int>(text.size());
    std::cerr << out << std::flush;
  }

  void log() {
    std::lock_guard lock(mutex_);
    for (const std::string& id : order_) {
      Row& r = rows_.at(id);
      if (r.state != StudyStatus::running || r.done == r.logged) continue;
      r.logged = r.done;
      std::cerr << "study " << line(id, r) << '\n';
    }
  }

  void loop() {
    std::unique_lock lock(mutex_);
    while (!stop_) {
      wake_.wait_for(lock, tty_ ? 250ms : 5s);
      if (stop_) break;
      lock.unlock();
      if (tty_) {
        draw(false);
      } else {
        log();
      }
      lock.lock();
    }
  }

  std::function<PoolStats()> pool_;
  bool quiet_;
  bool tty_;
  std::vector<std::string> order_;
  std::map<std::string, Row> rows_;
  int lines_ = 0;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
};

/// The campaign's session on the domain: two optimizers of the same campaign, on any hosts, never share one.
std::string session_id(const std::string& name) { return name.substr(0, 47) + "-" + random_id_hex(); }

/// Waits for a first worker to join the pool: true when one did, false after `wait` or on a stop request.
/// The command that starts a worker this optimizer meets: its participant profile and discovery servers when it has
/// them (on another host, `--transport` alone would not reach it), else its --transport.
std::string worker_command(const DdsCliOptions& dds) {
  net::ProfileChoice choice;
  try {
    choice = net::profile_choice();  // checked at start-up; only a file gone since then fails here
  } catch (const net::DdsError&) {
  }
  std::string command;
  if (!choice.discovery_servers.empty()) {
    command += fmt::format("{}=\"{}\" ", net::kDiscoveryServerEnv, choice.discovery_servers);
  }
  command += fmt::format("pma worker --domain {}", dds.domain);
  if (choice.participant_profile.empty()) command += " --transport " + dds.transport;
  if (!choice.file.empty()) {
    const char* name = std::getenv(net::kProfileNameEnv);
    command += fmt::format(" --dds-profile {}{}", name != nullptr && *name != '\0' ? std::string(name) + "@" : "",
                           choice.file);
  }
  return command;
}

bool wait_for_a_worker(const WorkerPool& pool, std::chrono::duration<double> wait) {
  const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(wait);
  while (pool.workers().empty()) {
    if (net::shutdown_requested() || Clock::now() >= until) return false;
    std::this_thread::sleep_for(20ms);
  }
  return true;
}

/// Where the campaign's database lives, and its configuration: a new one from the YAML file, or the stored one.
struct Resolved {
  CampaignConfig config;
  std::filesystem::path dir;
  std::unique_ptr<CampaignStore> store;
  bool resumed = false;
};

Resolved resolve(const CampaignCliOptions& o) {
  Resolved r;
  const std::filesystem::path given = o.file;
  const bool yaml = std::filesystem::is_regular_file(given) && given.extension() != ".sqlite";
  if (yaml) {
    r.config = read_campaign_config(given);
    r.dir = std::filesystem::path(o.out) / (r.config.settings.name + "_campaign");
  } else if (o.resume) {
    r.dir = resolve_campaign_database(o.file).parent_path();
  } else {
    throw ConfigError(o.file +
                      ": expected a campaign YAML file (a file with `studies:`), or --resume with a "
                      "campaign's folder or campaign.sqlite");
  }
  const std::filesystem::path db = r.dir / kCampaignDatabaseName;
  try {
    if (o.resume) {
      if (!std::filesystem::exists(db)) throw ConfigError(db.string() + ": no campaign database to resume");
      r.store = std::make_unique<CampaignStore>(CampaignStore::open(db));
      const CampaignConfig stored = campaign_from_json(r.store->campaign(), db.string());
      if (yaml && to_json(r.config)["studies"] != to_json(stored)["studies"]) {
        throw ConfigError(o.file + ": the campaign's studies changed since " + db.string() +
                          " was created; resume without the file (pma optimize --resume " + r.dir.string() +
                          ") or start a new campaign with another --out");
      }
      r.config = stored;
      r.resumed = true;
    } else {
      if (std::filesystem::exists(db)) {
        throw ConfigError(db.string() + " exists: continue it with `pma optimize --resume " + r.dir.string() +
                          "`, or choose another --out");
      }
      r.store = std::make_unique<CampaignStore>(CampaignStore::create(db, to_json(r.config)));
    }
  } catch (const StoreError& e) {
    throw ConfigError(e.what());
  }
  return r;
}

}  // namespace

int run_campaign_command(const CampaignCliOptions& o) {
  net::watch_for_shutdown();
  Resolved r = resolve(o);
  const CampaignSettings& settings = r.config.settings;
  int workers = o.workers != -2 ? o.workers : settings.workers;
  if (workers < 0) workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  PoolOptions pool_options;
  pool_options.domain = o.dds.domain;
  pool_options.transport = o.dds.parsed_transport();
  pool_options.session = session_id(settings.name);
  pool_options.request_timeout_s = settings.request_timeout_s;
  pool_options.worker_timeout_s = settings.worker_timeout_s;
  pool_options.capacity = settings.capacity;
  WorkerPool pool(pool_options);

  const std::size_t stored = static_cast<std::size_t>(r.store->evaluation_count());
  std::cerr << fmt::format("campaign {}: {} studies, {} local workers, domain {} ({}), database {}{}\n", settings.name,
                           r.config.studies.size(), workers, o.dds.domain, o.dds.transport,
                           (r.dir / kCampaignDatabaseName).string(),
                           r.resumed ? fmt::format(" (resumed: {} evaluations stored)", stored) : "");

  // The web view reads the campaign's database (its own connection) and the pool's workers.
  std::unique_ptr<web::WebServer> web_view;
  if (o.web.enabled()) {
    web_view = start_web_view(o.web, o.out, {r.dir / kCampaignDatabaseName}, nullptr, std::nullopt, [&pool] {
      nlohmann::json list = nlohmann::json::array();
      for (const WorkerView& w : pool.workers()) {
        list.push_back({{"name", w.name},
                        {"host", w.host},
                        {"pid", w.pid},
                        {"state", w.state == WorkerState::ready ? "ready" : "leaving"},
                        {"capacity", w.capacity},
                        {"in_flight", w.in_flight},
                        {"answered", w.answered}});
      }
      return list;
    });
  }
  std::vector<std::unique_ptr<ChildProcess>> local;
  const std::filesystem::path logs = r.dir / "workers";
  // One local worker per CPU: each is pinned to its own, so that its lockstep loop stays on one core (measured on
  // 2 cores, 2 dds workers over shared memory: 1.61 x one worker pinned, 1.25 x unpinned). Fewer workers run
  // faster unpinned (a loop's two processes on two cores), more of them too (8 on 2 cores, over a 1 ms link:
  // 31 s unpinned, 49 s pinned: the scheduler can no longer even out the cores).
  std::vector<int> cpus = o.pin_workers ? allowed_cpus() : std::vector<int>{};
  if (static_cast<std::size_t>(workers) != cpus.size()) cpus.clear();
  const std::string local_prefix = settings.name.substr(0, 20) + "-" + random_id_hex();
  for (int i = 0; i < workers; ++i) {
    const std::string name = fmt::format("{}-w{}", local_prefix, i);
    std::vector<std::string> args{
        "worker", "--domain",   std::to_string(o.dds.domain),      "--transport", o.dds.transport, "--name",
        name,     "--capacity", std::to_string(settings.capacity), "--log-dir",   logs.string()};
    if (!cpus.empty()) {
      args.push_back("--cpu");
      args.push_back(std::to_string(cpus[static_cast<std::size_t>(i) % cpus.size()]));
    }
    local.push_back(std::make_unique<ChildProcess>(self_executable(), args, logs / (name + ".log")));
  }
  if (workers == 0) {
    std::cerr << fmt::format("waiting for workers (up to {} s): start `{}` on any machine of the domain\n",
                             o.worker_wait_s, worker_command(o.dds));
    if (!wait_for_a_worker(pool, std::chrono::duration<double>(o.worker_wait_s))) {
      const bool interrupted = net::shutdown_requested();
      if (interrupted) {
        std::cerr << "interrupted while waiting for workers";
      } else {
        std::cerr << fmt::format(
            "error: no worker joined domain {} within {} s (--worker-wait): start `{}` where the domain is "
            "reachable, or check the transport and discovery",
            o.dds.domain, o.worker_wait_s, worker_command(o.dds));
      }
      std::cerr << fmt::format("; the campaign is stored: continue with `pma optimize --resume {}`\n", r.dir.string());
      return interrupted ? 130 : 1;
    }
  }

  const auto started = Clock::now();
  CampaignOutcome outcome;
  std::exception_ptr error;
  std::atomic<bool> finished{false};
  {
    ProgressBoard board(
        r.config, [&pool] { return pool.stats(); }, o.quiet);
    std::thread runner([&] {
      try {
        outcome = run_campaign(r.config, *r.store, pool, board.observer());
      } catch (...) {
        error = std::current_exception();
      }
      finished.store(true);
    });
    net::wait_for_shutdown(finished);
    if (!finished.load()) pool.cancel("interrupted");
    runner.join();
  }
  for (auto& w : local) {
    if (!w->stop(10s)) std::cerr << "warning: worker " << w->pid() << " had to be killed\n";
  }
  if (error) std::rethrow_exception(error);
  const double wall = std::chrono::duration<double>(Clock::now() - started).count();
  const PoolStats p = pool.stats();

  print_campaign_table(std::cout, *r.store);
  write_campaign_report(*r.store, r.dir, o.plots);
  std::cout << fmt::format(
      "{} evaluations in {:.1f} s ({:.1f}/s){}; re-sent {}, duplicates ignored {}, workers lost "
      "{}\n  -> {}\n",
      outcome.evaluated, wall, static_cast<double>(outcome.evaluated) / std::max(wall, 1e-9),
      outcome.replayed > 0 ? fmt::format(", {} replayed from the database", outcome.replayed) : "", p.resent,
      p.duplicates, p.lost_workers, r.dir.string());
  if (outcome.interrupted) {
    std::cerr << "interrupted: continue with `pma optimize --resume " << r.dir.string() << "`\n";
    return 130;
  }
  return outcome.ok() ? 0 : 1;
}

}  // namespace pma
