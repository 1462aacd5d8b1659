#include "web/web_server.hpp"

#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "web/campaign_view.hpp"
#include "web/page.hpp"
#include "web/run_archive.hpp"

#ifndef PMA_CHARTJS_PATH
#define PMA_CHARTJS_PATH "/usr/share/javascript/chart.js/chart.min.js"
#endif

namespace pma::web {
namespace {

namespace fs = std::filesystem;

/// HTTP worker threads: the streams hold one each for as long as a page is open, the rest serve requests.
constexpr std::size_t kSpareThreads = 4;
/// The output folder's finished runs are listed again at most this often.
constexpr auto kArchiveRefresh = std::chrono::seconds(1);

std::string dump(const nlohmann::json& j) { return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

nlohmann::json optional_json(const auto& value) { return value ? nlohmann::json(*value) : nlohmann::json(nullptr); }

nlohmann::json row_json(const RunRow& r) {
  return {{"id", r.id},
          {"mode", r.mode},
          {"scenario", r.scenario},
          {"status", r.status},
          {"step", r.step},
          {"steps", r.steps},
          {"ise", r.ise},
          {"faults", r.faults},
          {"late_commands", optional_json(r.late_commands)},
          {"missing_commands", optional_json(r.missing_commands)},
          {"period_p50_us", optional_json(r.period_p50_us)},
          {"period_p99_us", optional_json(r.period_p99_us)},
          {"period_observed", r.period_observed},
          {"live", r.live}};
}

nlohmann::json view_json(const RunView& v) {
  nlohmann::json k = nlohmann::json::array(), t = nlohmann::json::array(), ise = nlohmann::json::array();
  nlohmann::json xi = nlohmann::json::array(), ref = nlohmann::json::array();
  for (std::size_t i = 0; i < v.dim; ++i) {
    xi.push_back(nlohmann::json::array());
    ref.push_back(nlohmann::json::array());
  }
  for (const SeriesPoint& p : v.points) {
    k.push_back(p.k);
    t.push_back(p.t);
    ise.push_back(p.ise);
    for (std::size_t i = 0; i < v.dim; ++i) {
      xi[i].push_back(p.xi[i]);
      ref[i].push_back(p.reference[i]);
    }
  }
  nlohmann::json windows = nlohmann::json::array();
  for (const DisturbanceWindow& w : v.disturbances) windows.push_back({w.first, w.last});
  return {{"run", row_json(v.row)},
          {"dim", v.dim},
          {"h", v.h},
          {"stride", v.stride},
          {"k", std::move(k)},
          {"t", std::move(t)},
          {"ise", std::move(ise)},
          {"xi", std::move(xi)},
          {"ref", std::move(ref)},
          {"disturbances", std::move(windows)},
          {"gains", v.gains_steps}};
}

/// Run ids name folders: the characters net::validate_run_id allows, no leading '.'.
bool valid_run_id(const std::string& id) {
  static const std::regex pattern("[A-Za-z0-9_-][A-Za-z0-9_.-]{0,63}");
  return std::regex_match(id, pattern);
}

bool valid_campaign_name(const std::string& name) {
  static const std::regex pattern("[A-Za-z0-9_][A-Za-z0-9_.-]{0,127}");
  return std::regex_match(name, pattern);
}

/// `after`: an integer >= -1 (-1: from the first step), "" meaning -1. nullopt when malformed.
std::optional<std::int64_t> parse_after(const std::string& text) {
  if (text.empty()) return -1;
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || value < -1) return std::nullopt;
  return value;
}

void send_error(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(dump({{"error", message}}), "application/json");
}

void send_json(httplib::Response& res, const nlohmann::json& j) {
  res.set_header("Cache-Control", "no-store");
  res.set_content(dump(j), "application/json");
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Constant-time comparison: the time a wrong token takes says nothing about how much of it matched.
bool same_token(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

}  // namespace

HttpAddress parse_http_address(const std::string& text) {
  HttpAddress a;
  std::string port = text;
  const auto colon = text.rfind(':');
  if (colon != std::string::npos) {
    a.address = text.substr(0, colon);
    port = text.substr(colon + 1);
    static const std::regex host("[A-Za-z0-9.-]{1,253}");
    if (!std::regex_match(a.address, host)) {
      throw std::invalid_argument("--http " + text + ": expected [ADDR:]PORT with an IPv4 address or a host name");
    }
  }
  int value = -1;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (port.empty() || ec != std::errc() || end != port.data() + port.size() || value < 0 || value > 65535) {
    throw std::invalid_argument("--http " + text + ": expected [ADDR:]PORT with PORT in 0..65535, got '" + port + "'");
  }
  a.port = value;
  return a;
}

bool is_loopback(const std::string& address) {
  return address == "localhost" || address == "::1" || address.rfind("127.", 0) == 0;
}

std::string make_token() {
  std::random_device device;
  std::string token;
  static constexpr char kHex[] = "0123456789abcdef";
  for (int i = 0; i < 32; ++i) token += kHex[device() % 16];
  return token;
}

struct WebServer::Impl {
  WebOptions options;
  std::shared_ptr<const LiveRuns> live;
  std::string chart_js;
  httplib::Server server;
  std::thread thread;
  int port = 0;

  std::mutex mutex;  // the stop flag, for the streams' waits
  std::condition_variable stop_wake;
  bool stopping = false;
  std::atomic<std::size_t> streams{0};

  mutable std::mutex archive_mutex;  // the cached rows of the output folder
  mutable std::vector<RunRow> archive;
  mutable std::optional<std::chrono::steady_clock::time_point> archive_read;

  Impl(WebOptions o, std::shared_ptr<const LiveRuns> l) : options(std::move(o)), live(std::move(l)) {
    if (options.controls && options.token.empty()) throw std::invalid_argument("web: controls need a token");
    chart_js = read_file(options.chart_js.empty() ? fs::path(PMA_CHARTJS_PATH) : options.chart_js);
    const std::size_t threads = options.max_streams + kSpareThreads;
    server.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
    server.set_payload_max_length(options.max_body);
    // A request that is not read or written within a second is dropped: the monitor stops within 2 s of SIGTERM,
    // and a thread stuck on a slow client would hold that up.
    server.set_read_timeout(1, 0);
    server.set_write_timeout(1, 0);
    server.set_keep_alive_timeout(2);
    routes();
    if (options.bind.port == 0) {
      port = server.bind_to_any_port(options.bind.address);
    } else {
      port = server.bind_to_port(options.bind.address, options.bind.port) ? options.bind.port : -1;
    }
    if (port < 0) {
      throw std::runtime_error("web: cannot listen on " + options.bind.address + ":" +
                               std::to_string(options.bind.port));
    }
    thread = std::thread([this] { server.listen_after_bind(); });
  }

  ~Impl() {
    {
      std::lock_guard lock(mutex);
      stopping = true;
    }
    stop_wake.notify_all();
    server.stop();
    if (thread.joinable()) thread.join();
  }

  /// The run's view: live first, then the output folder's. Throws std::runtime_error for an unreadable record.
  std::optional<RunView> find_view(const std::string& id, std::int64_t after) const {
    if (live) {
      if (auto v = live->view(id, after)) return v;
    }
    if (options.out.empty()) return std::nullopt;
    return archived_view(options.out, id, after);
  }

  nlohmann::json table_json() const {
    nlohmann::json rows = nlohmann::json::array();
    std::set<std::string> shown;
    if (live) {
      for (const RunRow& r : live->table()) {
        shown.insert(r.id);
        rows.push_back(row_json(r));
      }
    }
    nlohmann::json stored = nlohmann::json::array();
    if (!options.out.empty()) {
      for (const RunRow& r : archived_rows()) {
        if (shown.count(r.id) == 0) stored.push_back(row_json(r));
      }
    }
    stored.insert(stored.end(), rows.begin(), rows.end());
    return {{"runs", std::move(stored)}};
  }

  /// The output folder's runs, read again at most every kArchiveRefresh: streams ask for them at every update.
  std::vector<RunRow> archived_rows() const {
    std::lock_guard lock(archive_mutex);
    const auto now = std::chrono::steady_clock::now();
    if (!archive_read || now - *archive_read >= kArchiveRefresh) {
      archive = archived_runs(options.out);
      archive_read = now;
    }
    return archive;
  }

  std::optional<fs::path> find_campaign(const std::string& name) const {
    for (const fs::path& db : find_campaigns(options.out, options.campaigns)) {
      if (campaign_name(db) == name) return db;
    }
    return std::nullopt;
  }

  /// The token of a control request: the X-PMA-Token header. Sends 401/403 and returns false when it is not right.
  bool authorised(const httplib::Request& req, httplib::Response& res) const {
    if (!options.controls) {
      send_error(res, 403, "read-only: the controls are off (start the monitor with --http-controls)");
      return false;
    }
    const std::string token = req.get_header_value("X-PMA-Token");
    if (token.empty()) {
      send_error(res, 401, "missing token: send the token printed at start-up in the X-PMA-Token header");
      return false;
    }
    if (!same_token(token, options.token)) {
      send_error(res, 403, "wrong token");
      return false;
    }
    return true;
  }

  void control(const std::string& pattern,
               std::function<std::string(const std::string&, const nlohmann::json&)> WebControls::*which) {
    server.Post(pattern, [this, which](const httplib::Request& req, httplib::Response& res) {
      const std::string id = req.matches[1];
      if (!valid_run_id(id)) return send_error(res, 400, "malformed run id");
      if (!authorised(req, res)) return;
      nlohmann::json body =
          req.body.empty() ? nlohmann::json::object() : nlohmann::json::parse(req.body, nullptr, false);
      if (body.is_discarded() || !body.is_object()) return send_error(res, 400, "the body must be a JSON object");
      if (!live || !live->view(id, std::numeric_limits<std::int64_t>::max()) ||
          !live->view(id, std::numeric_limits<std::int64_t>::max())->row.live) {
        return send_error(res, 404, "no live run '" + id + "'");
      }
      try {
        send_json(res, {{"result", ((*options.controls).*which)(id, body)}});
      } catch (const ControlRejected& ex) {
        send_error(res, 400, ex.what());
      } catch (const std::exception& ex) {
        send_error(res, 502, ex.what());
      }
    });
  }

  void routes() {
    server.Get("/", [](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-store");
      res.set_content(std::string(kIndexHtml), "text/html; charset=utf-8");
    });
    server.Get("/chart.js", [this](const httplib::Request&, httplib::Response& res) {
      if (chart_js.empty()) return send_error(res, 404, "Chart.js not installed (apt-get install libjs-chart.js)");
      res.set_content(chart_js, "application/javascript");
    });
    server.Get("/api/config", [this](const httplib::Request&, httplib::Response& res) {
      send_json(res, {{"controls", options.controls.has_value()},
                      {"live", live != nullptr},
                      {"stream_period_ms", options.stream_period.count()}});
    });
    server.Get("/api/runs", [this](const httplib::Request&, httplib::Response& res) { send_json(res, table_json()); });
    server.Get(R"(/api/runs/([^/]*))", [this](const httplib::Request& req, httplib::Response& res) {
      const std::string id = req.matches[1];
      if (!valid_run_id(id)) return send_error(res, 400, "malformed run id");
      const auto after = parse_after(req.get_param_value("after"));
      if (!after) return send_error(res, 400, "after: expected an integer >= -1");
      try {
        const auto view = find_view(id, *after);
        if (!view) return send_error(res, 404, "no run '" + id + "'");
        send_json(res, view_json(*view));
      } catch (const std::exception& ex) {
        send_error(res, 500, ex.what());
      }
    });
    server.Get("/api/stream", [this](const httplib::Request& req, httplib::Response& res) { stream(req, res); });
    server.Get("/api/campaigns", [this](const httplib::Request&, httplib::Response& res) {
      nlohmann::json list = nlohmann::json::array();
      for (const fs::path& db : find_campaigns(options.out, options.campaigns)) {
        try {
          list.push_back(campaign_summary(db));
        } catch (const std::exception& ex) {
          list.push_back({{"name", campaign_name(db)}, {"file", db.string()}, {"error", ex.what()}});
        }
      }
      send_json(res, {{"campaigns", std::move(list)}});
    });
    server.Get(R"(/api/campaigns/([^/]*))", [this](const httplib::Request& req, httplib::Response& res) {
      const std::string name = req.matches[1];
      if (!valid_campaign_name(name)) return send_error(res, 400, "malformed campaign name");
      const auto db = find_campaign(name);
      if (!db) return send_error(res, 404, "no campaign '" + name + "'");
      try {
        nlohmann::json detail = campaign_detail(*db);
        if (options.pool) detail["pool"] = options.pool();
        send_json(res, detail);
      } catch (const std::exception& ex) {
        send_error(res, 500, ex.what());
      }
    });
    control(R"(/api/runs/([^/]*)/disturb)", &WebControls::disturb);
    control(R"(/api/runs/([^/]*)/gains)", &WebControls::gains);
    server.Post(R"(/api/runs/([^/]*)/stop)", [this](const httplib::Request& req, httplib::Response& res) {
      const std::string id = req.matches[1];
      if (!valid_run_id(id)) return send_error(res, 400, "malformed run id");
      if (!authorised(req, res)) return;
      const auto v = live ? live->view(id, std::numeric_limits<std::int64_t>::max()) : std::nullopt;
      if (!v || !v->row.live) return send_error(res, 404, "no live run '" + id + "'");
      try {
        send_json(res, {{"result", options.controls->stop(id)}});
      } catch (const ControlRejected& ex) {
        send_error(res, 400, ex.what());
      } catch (const std::exception& ex) {
        send_error(res, 502, ex.what());
      }
    });
    server.set_error_handler([](const httplib::Request&, httplib::Response& res) {
      if (!res.body.empty()) return;
      const char* what = res.status == 404   ? "no such page"
                         : res.status == 413 ? "request too large"
                         : res.status == 414 ? "request line too long"
                                             : "bad request";
      send_error(res, res.status, what);
    });
  }

  /// Server-sent events: "table" (the runs table) whenever something changed, and "run" (the selected run's new
  /// points and markers) when `run` is given, at most every stream_period.
  void stream(const httplib::Request& req, httplib::Response& res) {
    const std::string id = req.get_param_value("run");
    if (!id.empty() && !valid_run_id(id)) return send_error(res, 400, "malformed run id");
    const auto after = parse_after(req.get_param_value("after"));
    if (!after) return send_error(res, 400, "after: expected an integer >= -1");
    if (!id.empty()) {
      try {
        if (!find_view(id, std::numeric_limits<std::int64_t>::max()))
          return send_error(res, 404, "no run '" + id + "'");
      } catch (const std::exception& ex) {
        return send_error(res, 500, ex.what());
      }
    }
    if (streams.fetch_add(1) >= options.max_streams) {
      streams.fetch_sub(1);
      return send_error(res, 503, "too many open streams");
    }
    struct State {
      std::string id;
      std::int64_t after = -1;
      std::uint64_t version = ~std::uint64_t{0};
      bool finished_sent = false;
    };
    auto state = std::make_shared<State>(State{id, *after});
    res.set_header("Cache-Control", "no-store");
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, state](std::size_t, httplib::DataSink& sink) {
          {
            std::unique_lock lock(mutex);
            if (stop_wake.wait_for(lock, options.stream_period, [this] { return stopping; })) {
              sink.done();
              return true;
            }
          }
          const std::uint64_t version = live ? live->version() : 0;
          if (version == state->version) return sink.write(": idle\n\n", 9);
          state->version = version;
          std::string events = "event: table\ndata: " + dump(table_json()) + "\n\n";
          if (!state->id.empty() && !state->finished_sent) {
            try {
              if (const auto v = find_view(state->id, state->after)) {
                if (!v->points.empty()) state->after = v->points.back().k;
                state->finished_sent = !v->row.live;
                events += "event: run\ndata: " + dump(view_json(*v)) + "\n\n";
              }
            } catch (const std::exception&) {
              state->finished_sent = true;
            }
          }
          return sink.write(events.data(), events.size());
        },
        [this](bool) { streams.fetch_sub(1); });
  }
};

WebServer::WebServer(WebOptions options, std::shared_ptr<const LiveRuns> live)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(live))) {}
WebServer::~WebServer() = default;

int WebServer::port() const { return impl_->port; }

std::string WebServer::url() const {
  return "http://" + impl_->options.bind.address + ":" + std::to_string(impl_->port) + "/";
}

}  // namespace pma::web
