#pragma once
/// @file
/// The one check of a received sample's values, shared by every participant that takes samples from a topic.

#include <cstddef>
#include <span>
#include <string>
#include <string_view>

namespace pma {

/// Why `values` must be rejected ("" when they are fine): a dimension other than `dim`, or a non-finite entry.
/// `what` names the field in the reason ("command u", "state xi", ...).
[[nodiscard]] std::string check_sample(std::span<const double> values, std::size_t dim, std::string_view what);

}  // namespace pma
