#pragma once
/// @file
/// Reclaims the shared memory that Fast DDS 2.9 participants of dead processes leave in /dev/shm, with the
/// semantics of `fastdds shm clean` and by the marks Fast DDS itself leaves (docs/dds.md, end of the Fast DDS
/// section):
///
/// - a participant's segment `fastrtps_<16 hex digits>` (2 MiB) has a lock file `fastrtps_<id>_el`, which its owner
///   holds locked (flock, exclusive) while it lives: a segment whose lock file nobody holds has no owner;
/// - a port `fastrtps_port<N>` has a lock file for its readers, `_el` held by the one reader of a unicast port,
///   `_sl` shared by those of a multicast one, and a mutex `sem.fastrtps_port<N>_mutex` under which Fast DDS opens
///   and closes it: a port whose lock file nobody holds has no reader (Fast DDS resets such a port when it opens it
///   again). A port without a lock file is left alone: nothing tells whether a live process writes to it.
///
/// A lock file younger than a minimum age is not judged (it is created an instant before it is locked); a segment
/// is removed while the reclaimer holds its lock, so that no owner can take it in between; a port only under its
/// mutex, taken without waiting. Nothing of a live process is touched.

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace pma::net {

enum class ShmKind { segment, port };

/// A segment or a port that no live process owns, with the files that make it up.
struct StaleShm {
  ShmKind kind = ShmKind::segment;
  std::string name;                ///< "fastrtps_0123456789abcdef", "fastrtps_port7410"
  std::vector<std::string> files;  ///< names in the folder: the segment or port, its lock files, a port's mutex
};

/// Takes the mutex of a port (by its name, e.g. "fastrtps_port7410") without waiting; returns the function that
/// releases it, or an empty function when it is busy or does not exist.
using PortMutex = std::function<std::function<void()>(const std::string& port)>;

/// Fast DDS's port mutex: the POSIX named semaphore `/<port>_mutex` (the file sem.<port>_mutex in /dev/shm).
PortMutex fastdds_port_mutex();

struct ShmReclaimOptions {
  std::filesystem::path dir = "/dev/shm";
  std::chrono::seconds min_age{2};  ///< lock files younger than this are not judged
  PortMutex port_mutex = fastdds_port_mutex();
};

/// The segments and ports of `dir` that no live process owns: those whose lock files nobody holds (each is tried
/// with flock, without waiting, and released at once) and that are at least `min_age` old.
std::vector<StaleShm> find_stale_shm(const std::filesystem::path& dir, std::chrono::seconds min_age);

/// Removes what find_stale_shm finds, deciding each again while holding its locks (and a port's mutex). Returns
/// the names of the files removed; never throws (what cannot be read or removed is left).
std::vector<std::string> reclaim_stale_shm(const ShmReclaimOptions& options = {});

}  // namespace pma::net
