#include "app/cli_checks.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>

#include "config/config_error.hpp"

namespace pma::cli {
namespace {

/// The range as a validator's short name in --help: ">0", "[0.01,1]".
std::string compact(const schema::Range& range) {
  std::string text = range.text();
  if (text.rfind("in ", 0) == 0) text.erase(0, 3);
  std::erase(text, ' ');
  return text;
}

template <class V>
bool parse_all(std::string_view text, V& value) {
  if (text.size() > 1 && text[0] == '+') text.remove_prefix(1);
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return !text.empty() && ec == std::errc() && end == text.data() + text.size();
}

/// Why nothing can be created in the existing folder `dir`, or "" when a probe folder could be made there.
std::string cannot_create_in(const std::filesystem::path& dir) {
  const std::filesystem::path probe = dir / (".pma-write-probe-" + std::to_string(::getpid()));
  if (::mkdir(probe.c_str(), 0700) != 0) return std::strerror(errno);
  ::rmdir(probe.c_str());
  return "";
}

std::string check_output_folder(const std::string& text) {
  if (text.empty()) return "expected a folder, got ''";
  const std::filesystem::path given(text);
  std::error_code ec;
  // The nearest existing ancestor: the folder itself when it exists.
  std::filesystem::path at = given;
  while (!std::filesystem::exists(std::filesystem::symlink_status(at, ec)) && !at.empty()) {
    const std::filesystem::path parent = at.parent_path();
    at = parent == at ? std::filesystem::path() : parent;
  }
  if (at.empty()) at = ".";
  if (!std::filesystem::is_directory(at, ec)) {
    const std::string what = std::filesystem::is_regular_file(at, ec) ? "a file" : "not a folder";
    if (at == given) return "expected a folder, got '" + text + "', which is " + what;
    return "expected a folder, got '" + text + "', below '" + at.string() + "', which is " + what;
  }
  if (const std::string why = cannot_create_in(at); !why.empty()) {
    return "expected a folder this process can write into, got '" + text + "' (cannot create anything in '" +
           at.string() + "': " + why + ")";
  }
  return "";
}

}  // namespace

CLI::Validator number_in(const schema::Range& range) {
  return CLI::Validator(
      [range](std::string& text) -> std::string {
        double value = 0.0;
        if (parse_all(text, value) && std::isfinite(value) && range.contains(value)) return "";
        return "expected " + schema::detail::number_expectation(range, false) + ", got '" + text + "'";
      },
      compact(range));
}

CLI::Validator integer_in(const schema::Range& range) {
  return CLI::Validator(
      [range](std::string& text) -> std::string {
        long long value = 0;
        if (parse_all(text, value) && range.contains(static_cast<double>(value))) return "";
        return "expected " + schema::detail::number_expectation(range, true) + ", got '" + text + "'";
      },
      compact(range));
}

void require_output_folder(const std::string& option, const std::string& folder) {
  if (const std::string why = check_output_folder(folder); !why.empty()) throw ConfigError(option + ": " + why);
}

}  // namespace pma::cli
