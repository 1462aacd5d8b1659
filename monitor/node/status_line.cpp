#include "monitor/node/status_line.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <iostream>

namespace pma {

std::string StatusLine::format(const std::vector<RunProgress>& runs) {
  std::string text;
  for (const RunProgress& r : runs) {
    text +=
        fmt::format("{}{}: step {}/{}  ISE so far {:.4e}", text.empty() ? "" : "   ", r.run_id, r.rows, r.steps, r.ise);
  }
  return text;
}

void StatusLine::clear_locked() {
  if (!shown_) return;
  std::fputs("\r\033[K", stderr);
  shown_ = false;
}

void StatusLine::clear() {
  std::lock_guard lock(mutex_);
  clear_locked();
}

void StatusLine::show(const std::vector<RunProgress>& runs) {
  if (!live_) return;
  const std::string text = format(runs);
  std::lock_guard lock(mutex_);
  if (text.empty()) {
    clear_locked();
  } else {
    std::fprintf(stderr, "\r\033[K%s", text.c_str());
    shown_ = true;
  }
  std::fflush(stderr);
}

void StatusLine::log(spdlog::level::level_enum level, const std::string& text) {
  std::lock_guard lock(mutex_);
  clear_locked();
  spdlog::log(level, "{}", text);
}

void StatusLine::print_finished(const std::string& live_line, const std::string& log_line,
                                const std::string& stdout_text) {
  std::lock_guard lock(mutex_);
  clear_locked();
  if (live_) {
    std::fprintf(stderr, "%s\n", live_line.c_str());
    std::fflush(stderr);
  } else {
    spdlog::info("{}", log_line);
  }
  std::cout << stdout_text << std::flush;
}

}  // namespace pma
