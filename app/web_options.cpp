#include "app/web_options.hpp"

#include <iostream>
#include <stdexcept>

namespace pma {

void add_web_options(CLI::App* cmd, WebCliOptions& o, bool with_controls) {
  CLI::Option* http = cmd->add_option(
      "--http", o.http,
      "Serve the live web view on [ADDR:]PORT (ADDR defaults to 127.0.0.1; PORT 0 picks a free one, printed at "
      "start-up); read-only unless --http-controls");
  http->check([](const std::string& text) {
    try {
      (void)web::parse_http_address(text);
      return std::string();
    } catch (const std::invalid_argument& ex) {
      return std::string(ex.what());
    }
  });
  if (with_controls) {
    cmd->add_flag("--http-controls", o.controls,
                  "Enable the page's controls (inject a disturbance, change gains, stop a run), each request "
                  "carrying the token printed at start-up")
        ->needs(http);
  }
}

std::unique_ptr<web::WebServer> start_web_view(const WebCliOptions& o, const std::filesystem::path& out,
                                               std::vector<std::filesystem::path> campaigns,
                                               std::shared_ptr<const web::LiveRuns> live,
                                               std::optional<web::WebControls> controls,
                                               std::function<nlohmann::json()> pool) {
  web::WebOptions options;
  options.bind = web::parse_http_address(o.http);
  options.out = out;
  options.campaigns = std::move(campaigns);
  options.pool = std::move(pool);
  if (controls) {
    options.controls = std::move(controls);
    options.token = web::make_token();
  }
  const std::string token = options.token;
  const bool loopback = web::is_loopback(options.bind.address);
  auto server = std::make_unique<web::WebServer>(std::move(options), std::move(live));
  // One line a script can read: "web: http://ADDR:PORT/ ...".
  std::cerr << "web: " << server->url() << (token.empty() ? " (read-only)" : " (controls enabled; token " + token + ")")
            << '\n';
  if (!loopback) {
    std::cerr << "web: listening on " << web::parse_http_address(o.http).address
              << ", not a loopback address: other machines can reach the page\n";
  }
  return server;
}

}  // namespace pma
