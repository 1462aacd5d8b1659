#pragma once
// The data shipped with pma (scenarios/ with its campaigns, profiles/) is found relative to the running
// executable, so that an installed tree works wherever it is put and no source path is compiled in.

#include <filesystem>
#include <optional>

namespace pma {

/// Where the shipped data of an executable at `exe` belongs: its folder joined with the install layout's path from
/// the programs' folder to the data folder (`<prefix>/bin/pma` -> `<prefix>/share/pma`). The build tree has the
/// same layout beside the built program (links into the source tree), so a built and an installed `pma` find their
/// data the same way.
std::filesystem::path shipped_data_location(const std::filesystem::path& exe);

/// shipped_data_location(exe) when that folder exists; nullopt otherwise.
std::optional<std::filesystem::path> shipped_data_dir(const std::filesystem::path& exe);

/// A shipped file or folder by its path inside the data folder ("scenarios/03_pma_reference_1.yaml"): `cwd /
/// relative` when it exists (a user's own copy wins, as does the repository's when run from its root), else the one
/// in the data folder of `exe`; nullopt when neither exists. An absolute `relative` is only checked as it is.
std::optional<std::filesystem::path> find_shipped(const std::filesystem::path& relative,
                                                  const std::filesystem::path& cwd, const std::filesystem::path& exe);

/// find_shipped for the current working folder and the running executable.
std::optional<std::filesystem::path> find_shipped(const std::filesystem::path& relative);

}  // namespace pma
