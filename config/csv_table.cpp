#include "config/csv_table.hpp"

#include <charconv>
#include <cmath>
#include <fstream>

#include "config/config_error.hpp"

namespace pma {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (const char c : line) {
    if (c == ',') {
      cells.push_back(cell);
      cell.clear();
    } else if (c != '\r') {
      cell += c;
    }
  }
  cells.push_back(cell);
  for (auto& s : cells) {
    const auto b = s.find_first_not_of(" \t");
    const auto e = s.find_last_not_of(" \t");
    s = b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  }
  return cells;
}

}  // namespace

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return i;
  }
  return columns.size();
}

void check_data_file(const std::filesystem::path& file, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw ConfigError(file.string() + ": expected " + what + ", but it does not exist or is not a regular file");
  }
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec) throw ConfigError(file.string() + ": expected " + what + ", but its size cannot be read: " + ec.message());
  if (size > kMaxDataFileBytes) {
    throw ConfigError(file.string() + ": expected " + what + " of at most " + std::to_string(kMaxDataFileBytes) +
                      " bytes, got " + std::to_string(size));
  }
}

CsvTable read_csv_table(const std::filesystem::path& file) {
  check_data_file(file, "a readable CSV file");
  std::ifstream in(file);
  if (!in) throw ConfigError(file.string() + ": expected a readable CSV file, but it cannot be opened");
  CsvTable table;
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line == "\r" || line[0] == '#') continue;
    std::vector<std::string> cells = split(line);
    if (table.columns.empty()) {
      for (const auto& c : cells) {
        if (c.empty())
          throw ConfigError(file.string() + ":" + std::to_string(number) + ": expected a header line of column names");
      }
      table.columns = std::move(cells);
      continue;
    }
    if (cells.size() != table.columns.size()) {
      throw ConfigError(file.string() + ":" + std::to_string(number) + ": expected " +
                        std::to_string(table.columns.size()) + " values, got " + std::to_string(cells.size()));
    }
    std::vector<double> row(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const std::string& s = cells[i];
      const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), row[i]);
      if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(row[i])) {
        throw ConfigError(file.string() + ":" + std::to_string(number) + ": column '" + table.columns[i] +
                          "': expected a finite number, got '" + s + "'");
      }
    }
    table.rows.push_back(std::move(row));
    table.lines.push_back(number);
  }
  if (table.columns.empty()) throw ConfigError(file.string() + ": expected a header line, but the file is empty");
  return table;
}

}  // namespace pma
