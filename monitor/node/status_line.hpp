#pragma once
/// @file
/// The monitor's terminal output on stderr: a live status line ("<run>: step k/N  ISE so far x" per run in
/// progress, rewritten in place), log lines that never land in the middle of it, and the line of a finished run
/// that replaces it. Thread-safe (one mutex for stderr and stdout, so lines of different threads do not mix).

#include <spdlog/common.h>

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace pma {

/// One run in progress, as the status line shows it.
struct RunProgress {
  std::string run_id;
  std::int64_t rows = 0;   ///< rows written so far
  std::int64_t steps = 0;  ///< N
  double ise = 0.0;        ///< ISE of those rows
};

class StatusLine {
 public:
  /// `live`: the status line is wanted and stderr is a terminal; otherwise show() does nothing.
  explicit StatusLine(bool live) : live_(live) {}

  [[nodiscard]] bool live() const { return live_; }

  /// Replaces the status line by one entry per run ("" when `runs` is empty: the line is cleared).
  void show(const std::vector<RunProgress>& runs);
  void clear();
  /// A log line, with the status line cleared first (it reappears at the next show()).
  void log(spdlog::level::level_enum level, const std::string& text);
  /// A finished run: on a terminal `live_line` on stderr in place of the status line, else `log_line` logged
  /// (info); then `stdout_text` (its row of the results table) on stdout, flushed.
  void print_finished(const std::string& live_line, const std::string& log_line, const std::string& stdout_text);

  /// The status line's text for these runs.
  [[nodiscard]] static std::string format(const std::vector<RunProgress>& runs);

 private:
  void clear_locked();

  const bool live_;
  std::mutex mutex_;
  bool shown_ = false;
};

}  // namespace pma
