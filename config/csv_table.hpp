#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace pma {

/// A numeric CSV file: one header line of column names, then rows of finite numbers.
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::vector<std::size_t> lines;  ///< the file line of each row, for messages

  /// Index of a column, or columns.size() when absent.
  [[nodiscard]] std::size_t column(const std::string& name) const;
};

/// Reads a numeric CSV. Blank lines and lines starting with '#' are skipped. Throws ConfigError naming the file,
/// the line and what was expected (missing file, no header, a row of the wrong width, a non-number or non-finite
/// value).
CsvTable read_csv_table(const std::filesystem::path& file);

}  // namespace pma
