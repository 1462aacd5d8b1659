#pragma once
/// @file
/// The exit status of `pma run` and `pma simulate`: one table, shown by `pma run --help` and in README.md ("Exit
/// status"). A script tells from it alone how a run ended.

#include <string_view>

#include "runtime/run_status.hpp"

namespace pma::exit_code {

inline constexpr int kOk = 0;                 ///< every run ended ok
inline constexpr int kError = 1;              ///< an error none of the codes below names (DDS, files): see the message
inline constexpr int kUsage = 2;              ///< a usage or configuration error: nothing ran
inline constexpr int kDiverged = 3;           ///< a run diverged (its files are written, status `diverged`)
inline constexpr int kRunNotOk = 4;           ///< a run ended failed, aborted or stopped (its summary says why)
inline constexpr int kParticipantDied = 5;    ///< a participant exited or was killed during the run
inline constexpr int kTimeout = 6;            ///< a participant did not answer in time (ready, summary or files)
inline constexpr int kInterruptedBase = 128;  ///< + the signal that interrupted the run: 130 SIGINT, 143 SIGTERM

/// The code of a run that ended with `status` (its summary's); interrupted counts as not ok here, as only a signal
/// to this process makes an interrupted exit.
constexpr int of_status(runtime::RunStatus status) {
  switch (status) {
    case runtime::RunStatus::ok: return kOk;
    case runtime::RunStatus::diverged: return kDiverged;
    case runtime::RunStatus::failed:
    case runtime::RunStatus::stopped:
    case runtime::RunStatus::aborted:
    case runtime::RunStatus::interrupted: return kRunNotOk;
  }
  return kRunNotOk;
}

/// 130 for SIGINT, 143 for SIGTERM: the shell's convention for a process ended by a signal.
constexpr int interrupted_by(int signal) { return kInterruptedBase + signal; }

/// The table, as `--help` prints it.
inline constexpr std::string_view kTable =
    "Exit status:\n"
    "  0    the run ended ok\n"
    "  1    an error none of the codes below names (DDS, files): see the message\n"
    "  2    a configuration error (scenario file, key, value) or a usage error: nothing ran\n"
    "  3    the run diverged (its files are written, status `diverged`)\n"
    "  4    the run ended failed, aborted or stopped (its summary says why)\n"
    "  5    a participant exited or was killed during the run (named with its pid and how it ended)\n"
    "  6    a participant did not answer in time (ready, summary or files)\n"
    "  130  interrupted by SIGINT, 143 by SIGTERM (the run is stopped and recorded as `interrupted`)\n";

}  // namespace pma::exit_code
