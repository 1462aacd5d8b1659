#pragma once
/// @file
/// The monitor's web view: an HTTP server (cpp-httplib) with the page, Chart.js (served from the Debian package's
/// file, so the page works offline), the runs table and a run's series as JSON, a server-sent-event stream of both,
/// the stored campaigns, and, only when enabled, the controls behind a token. It reads a LiveRuns snapshot, the
/// output folder and campaign databases; it never touches DDS (the controls are callbacks its owner supplies).
/// Endpoints, limits and error codes: docs/web.md.

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "web/live_runs.hpp"

namespace pma::web {

/// `[ADDR:]PORT`: the address to bind (127.0.0.1 when left out) and the port (0: any free one).
struct HttpAddress {
  std::string address = "127.0.0.1";
  int port = 0;
};
/// Throws std::invalid_argument naming the text for anything but [IPv4-or-name:]PORT with PORT in 0..65535.
[[nodiscard]] HttpAddress parse_http_address(const std::string& text);
/// True for 127.0.0.0/8, ::1 and "localhost".
[[nodiscard]] bool is_loopback(const std::string& address);
/// 32 hexadecimal digits from std::random_device.
[[nodiscard]] std::string make_token();

/// A refused control request: the message goes back to the page with HTTP 400.
class ControlRejected : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The page's controls: each validates its request as the matching command does and returns what happened (shown
/// on the page); throws ControlRejected for a request it refuses and std::exception when it failed.
struct WebControls {
  std::function<std::string(const std::string& run, const nlohmann::json& request)> disturb;
  std::function<std::string(const std::string& run, const nlohmann::json& request)> gains;
  std::function<std::string(const std::string& run)> stop;
};

struct WebOptions {
  HttpAddress bind;
  std::filesystem::path out;                     ///< finished runs and campaigns; empty: none
  std::vector<std::filesystem::path> campaigns;  ///< more campaign databases
  std::optional<WebControls> controls;           ///< nullopt: read-only
  std::string token;                             ///< required by every control request
  std::filesystem::path chart_js;                ///< Chart.js; empty: the Debian package's
  /// The live workers of a running campaign's pool, added to every campaign's JSON as "pool"; empty: none.
  std::function<nlohmann::json()> pool;
  std::size_t max_streams = 8;                   ///< concurrent event streams; more get 503
  std::chrono::milliseconds stream_period{150};  ///< an event stream sends at most this often
  std::size_t max_body = 64 * 1024;              ///< bigger request bodies get 413
};

class WebServer {
 public:
  /// Binds and starts serving on threads of its own. Throws std::runtime_error when it cannot bind, and
  /// std::invalid_argument for controls without a token.
  WebServer(WebOptions options, std::shared_ptr<const LiveRuns> live);
  /// Ends every stream and joins the threads (well within a second).
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  [[nodiscard]] int port() const;
  /// http://ADDR:PORT/
  [[nodiscard]] std::string url() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pma::web
