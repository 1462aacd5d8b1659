#pragma once
/// @file
/// Bounds on what a MAT 5 file makes matio allocate, checked on the file's bytes before matio reads them: matio
/// takes an array's size from the dimensions its header claims and allocates for them before it finds the data
/// missing (a damaged file of a few hundred bytes asked it for gigabytes). docs/hardening.md has the cases.

#include <cstddef>
#include <string>
#include <string_view>

namespace pma {

/// The most a MAT file's compressed variables may inflate to, all together.
inline constexpr std::size_t kMaxInflatedMatBytes = std::size_t{256} << 20;

/// Walks every data element of a MAT 5 file (`bytes`: the whole file, 128-byte header included; `little_endian` from
/// the header's endian indicator), inflating compressed variables (at most `max_inflated` bytes in all), and checks
/// that each element fits in its parent and that each array's element count is backed by its data: a numeric,
/// char or logical array holds as many bytes as its elements times the stored type's size, a cell one sub-array
/// (at least an 8-byte tag) per element, a struct one per element and field, a sparse array its row indices and
/// column offsets; ranks and nesting depth are bounded. Throws std::runtime_error starting with `file`, naming the
/// element (its byte in the file, and in the inflated data for a compressed variable) and what was expected.
void check_mat5_bounds(std::string_view bytes, bool little_endian, const std::string& file,
                       std::size_t max_inflated = kMaxInflatedMatBytes);

}  // namespace pma
