#include "disturb/core/profile.hpp"

#include <array>

namespace pma {

namespace {
// In the order of the variant's alternatives.
constexpr std::array<std::string_view, 8> kNames{"linear", "log",      "step",  "pulse",
                                                 "ramp",   "sinusoid", "noise", "values"};
static_assert(kNames.size() == std::variant_size_v<DisturbanceProfile>, "one name per profile");
}  // namespace

std::string_view profile_name(const DisturbanceProfile& profile) { return kNames[profile.index()]; }

}  // namespace pma
