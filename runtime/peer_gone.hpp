#pragma once
/// @file
/// How the record names a peer whose writers are gone (docs/dds.md, "Lost peers"): DDS reports a writer no longer
/// alive both when its participant leaves and when no sign of its life came within its liveliness lease (a process
/// killed or stalled); the one who notices cannot tell which, so the words say both.

#include <string_view>

namespace pma::runtime {

inline constexpr std::string_view kPeerGone = "is gone (it left, or gave no sign of life within its liveliness lease)";

}  // namespace pma::runtime
