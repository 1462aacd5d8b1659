#pragma once
/// @file
/// The web view's options of `pma monitor`, `pma run` and `pma optimize` (--http [ADDR:]PORT, --http-controls),
/// and the start-up of its server with what it tells the user (docs/web.md).

#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "web/web_server.hpp"

namespace pma {

struct WebCliOptions {
  std::string http;       ///< [ADDR:]PORT; empty: no web view
  bool controls = false;  ///< the page's controls, behind a token
  [[nodiscard]] bool enabled() const { return !http.empty(); }
};

/// Adds --http (and, when with_controls, --http-controls, which requires --http).
void add_web_options(CLI::App* cmd, WebCliOptions& o, bool with_controls);

/// Starts the server and says on stderr where it listens, whether it is read-only, the controls' token, and that
/// a non-loopback address is reachable from other machines. Throws std::runtime_error when it cannot bind.
std::unique_ptr<web::WebServer> start_web_view(const WebCliOptions& o, const std::filesystem::path& out,
                                               std::vector<std::filesystem::path> campaigns,
                                               std::shared_ptr<const web::LiveRuns> live,
                                               std::optional<web::WebControls> controls,
                                               std::function<nlohmann::json()> pool = {});

}  // namespace pma
