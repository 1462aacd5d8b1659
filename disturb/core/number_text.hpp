#pragma once
/// @file
/// Internal: numbers in error messages. std::to_string prints "0.000000" for 1e-9, which hides the very
/// value a message is about; to_chars gives the shortest text that reads back to the same double.

#include <charconv>
#include <string>

namespace pma::detail {

/// Shortest round-trip text of x, or x with `significant` significant digits when significant > 0.
inline std::string number_text(double x, int significant = 0) {
  char buf[64];
  const auto result = significant > 0 ? std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, significant)
                                      : std::to_chars(buf, buf + sizeof buf, x);
  return {buf, result.ptr};
}

}  // namespace pma::detail
