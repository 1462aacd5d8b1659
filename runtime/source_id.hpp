#pragma once
/// @file
/// Who wrote a sample, as a participant identifies it (a node: the writing participant's GUID prefix).

#include <array>
#include <cstdint>
#include <string>

namespace pma {

/// Opaque to the cores, which only compare two of them and show one in hexadecimal.
struct SourceId {
  std::array<std::uint8_t, 16> bytes{};
  std::uint8_t size = 0;  ///< the bytes in use
  friend bool operator==(const SourceId&, const SourceId&) = default;
  /// The bytes in use, in lower-case hexadecimal (a node's: a GUID prefix as DdsNode::guid writes it).
  [[nodiscard]] std::string hex() const;
};

}  // namespace pma
