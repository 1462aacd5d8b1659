#include "process/shipped_data.hpp"

#include <system_error>

#include "process/child_process.hpp"

#ifndef PMA_DATA_FROM_BINDIR
#error "PMA_DATA_FROM_BINDIR (the install layout's path from the programs' folder to the data folder) is not defined"
#endif

namespace pma {

namespace fs = std::filesystem;

fs::path shipped_data_location(const fs::path& exe) {
  return (exe.parent_path() / PMA_DATA_FROM_BINDIR).lexically_normal();
}

std::optional<fs::path> shipped_data_dir(const fs::path& exe) {
  fs::path dir = shipped_data_location(exe);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return std::nullopt;
  return dir;
}

std::optional<fs::path> find_shipped(const fs::path& relative, const fs::path& cwd, const fs::path& exe) {
  std::error_code ec;
  const fs::path here = relative.is_absolute() ? relative : cwd / relative;
  if (fs::exists(here, ec)) return here;
  if (relative.is_absolute()) return std::nullopt;
  if (const auto dir = shipped_data_dir(exe)) {
    fs::path shipped = *dir / relative;
    if (fs::exists(shipped, ec)) return shipped;
  }
  return std::nullopt;
}

std::optional<fs::path> find_shipped(const fs::path& relative) {
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  return find_shipped(relative, ec ? fs::path() : cwd, self_executable());
}

}  // namespace pma
