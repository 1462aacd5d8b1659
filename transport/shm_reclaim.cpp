#include "transport/shm_reclaim.hpp"

#include <fcntl.h>
#include <semaphore.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <memory>
#include <optional>
#include <system_error>

namespace pma::net {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kPrefix = "fastrtps_";
constexpr std::string_view kPortPrefix = "fastrtps_port";

bool ends_with(std::string_view text, std::string_view end) {
  return text.size() >= end.size() && text.substr(text.size() - end.size()) == end;
}

/// "fastrtps_<16 hex digits>_el": the segment's name, else "".
std::string segment_of_lock(std::string_view name) {
  if (name.size() != kPrefix.size() + 16 + 3 || name.substr(0, kPrefix.size()) != kPrefix || !ends_with(name, "_el")) {
    return "";
  }
  const std::string_view id = name.substr(kPrefix.size(), 16);
  const bool hex = std::all_of(id.begin(), id.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c)) != 0 || (c >= 'a' && c <= 'f');
  });
  return hex ? std::string(name.substr(0, name.size() - 3)) : "";
}

/// "fastrtps_port<1 to 10 digits>_el" or "_sl" (a 32-bit port id: our shm data ports are drawn up to 2e9): the
/// port's name, else "".
std::string port_of_lock(std::string_view name) {
  if (name.substr(0, kPortPrefix.size()) != kPortPrefix || !(ends_with(name, "_el") || ends_with(name, "_sl"))) {
    return "";
  }
  const std::string_view number = name.substr(kPortPrefix.size(), name.size() - kPortPrefix.size() - 3);
  const bool digits = !number.empty() && number.size() <= 10 && std::all_of(number.begin(), number.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c)) != 0;
  });
  return digits ? std::string(name.substr(0, name.size() - 3)) : "";
}

/// A lock file held exclusively by this process until destroyed: taken only when nobody holds it and it is at
/// least `min_age` old.
class HeldLock {
 public:
  static std::unique_ptr<HeldLock> try_take(const fs::path& path, std::chrono::seconds min_age) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) return nullptr;
    auto held = std::unique_ptr<HeldLock>(new HeldLock(fd));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) return nullptr;
    held->locked_ = true;
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) return nullptr;
    const auto modified =
        std::chrono::system_clock::time_point(std::chrono::duration_cast<std::chrono::system_clock::duration>(
            std::chrono::seconds(st.st_mtim.tv_sec) + std::chrono::nanoseconds(st.st_mtim.tv_nsec)));
    if (std::chrono::system_clock::now() - modified < min_age) return nullptr;
    return held;
  }
  ~HeldLock() {
    if (locked_) ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
  HeldLock(const HeldLock&) = delete;
  HeldLock& operator=(const HeldLock&) = delete;

 private:
  explicit HeldLock(int fd) : fd_(fd) {}
  int fd_;
  bool locked_ = false;
};

bool present(const fs::path& p) {
  std::error_code ec;
  return fs::exists(fs::symlink_status(p, ec));
}

/// Removes `names` from `dir`, in order; appends those removed to `removed`.
void remove_files(const fs::path& dir, const std::vector<std::string>& names, std::vector<std::string>& removed) {
  for (const std::string& name : names) {
    if (::unlink((dir / name).c_str()) == 0) removed.push_back(name);
  }
}

}  // namespace

PortMutex fastdds_port_mutex() {
  return [](const std::string& port) -> std::function<void()> {
    const std::string name = "/" + port + "_mutex";
    sem_t* mutex = ::sem_open(name.c_str(), 0);
    if (mutex == SEM_FAILED) return {};
    if (::sem_trywait(mutex) != 0) {
      ::sem_close(mutex);
      return {};
    }
    return [mutex] {
      ::sem_post(mutex);
      ::sem_close(mutex);
    };
  };
}

std::vector<StaleShm> find_stale_shm(const fs::path& dir, std::chrono::seconds min_age) {
  std::vector<StaleShm> stale;
  std::map<std::string, std::vector<std::string>> port_locks;  // a port may have both kinds of lock file
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (const std::string segment = segment_of_lock(name); !segment.empty()) {
      if (HeldLock::try_take(entry.path(), min_age)) {
        StaleShm s{ShmKind::segment, segment, {}};
        if (present(dir / segment)) s.files.push_back(segment);
        s.files.push_back(name);
        stale.push_back(std::move(s));
      }
    } else if (const std::string port = port_of_lock(name); !port.empty()) {
      port_locks[port].push_back(name);
    }
  }
  for (const auto& [port, locks] : port_locks) {
    const bool free = std::all_of(locks.begin(), locks.end(), [&](const std::string& lock) {
      return HeldLock::try_take(dir / lock, min_age) != nullptr;
    });
    if (!free) continue;
    StaleShm s{ShmKind::port, port, {}};
    if (present(dir / port)) s.files.push_back(port);
    s.files.insert(s.files.end(), locks.begin(), locks.end());
    if (const std::string mutex = "sem." + port + "_mutex"; present(dir / mutex)) s.files.push_back(mutex);
    stale.push_back(std::move(s));
  }
  return stale;
}

std::vector<std::string> reclaim_stale_shm(const ShmReclaimOptions& options) {
  std::vector<std::string> removed;
  try {
    for (const StaleShm& s : find_stale_shm(options.dir, options.min_age)) {
      std::vector<std::string> locks;
      std::copy_if(s.files.begin(), s.files.end(), std::back_inserter(locks),
                   [](const std::string& f) { return ends_with(f, "_el") || ends_with(f, "_sl"); });
      // Fast DDS opens and closes a port under its mutex, and takes the port's lock files under it.
      std::function<void()> release;
      if (s.kind == ShmKind::port) {
        if (!options.port_mutex || !(release = options.port_mutex(s.name))) continue;
      }
      std::vector<std::unique_ptr<HeldLock>> held;
      for (const std::string& lock : locks) {
        if (auto l = HeldLock::try_take(options.dir / lock, options.min_age)) held.push_back(std::move(l));
      }
      // Still nobody's: removed while held, so that nobody can take them in between.
      if (held.size() == locks.size()) remove_files(options.dir, s.files, removed);
      held.clear();
      if (release) release();
    }
  } catch (const std::exception&) {
    // A folder that cannot be read leaves what it holds: reclaiming is a courtesy, never a failure.
  }
  return removed;
}

}  // namespace pma::net
