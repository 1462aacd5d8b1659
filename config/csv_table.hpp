#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace pma {

/// The largest data file (CSV tables, demonstrations) the loaders read: a bigger one, or something that is not a
/// regular file (a device, a pipe: /dev/zero never ends), is refused before it is read.
inline constexpr std::uintmax_t kMaxDataFileBytes = std::uintmax_t{64} << 20;

/// Throws ConfigError "<file>: expected <what>, but ..." unless file is a regular file of at most
/// kMaxDataFileBytes.
void check_data_file(const std::filesystem::path& file, const std::string& what);

/// A numeric CSV file: one header line of column names, then rows of finite numbers.
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::vector<std::size_t> lines;  ///< the file line of each row, for messages

  /// Index of a column, or columns.size() when absent.
  [[nodiscard]] std::size_t column(const std::string& name) const;
};

/// Reads a numeric CSV. Blank lines and lines starting with '#' are skipped. Throws ConfigError naming the file,
/// the line and what was expected (missing file, not a regular file, larger than kMaxDataFileBytes, no header, a row of
/// the wrong width, a non-number or non-finite value).
CsvTable read_csv_table(const std::filesystem::path& file);

}  // namespace pma
