#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace pma {

/// A random 64-bit id from the kernel's random source (getrandom), never derived from the time, the host or the
/// pid: two containers whose processes are all PID 1 on hosts of the same name still draw different ids. Throws
/// std::runtime_error when the kernel has no random bytes to give.
std::uint64_t random_id64();

/// `id` as exactly 16 lower-case hexadecimal digits.
std::string id_hex(std::uint64_t id);

/// random_id64() as 16 hexadecimal digits: the random part of a name that must be unique on a domain.
std::string random_id_hex();

/// This machine's host name ("" when it has none), each character outside [A-Za-z0-9_.-] replaced by '_', cut to
/// `max_size` characters: a readable prefix for such names.
std::string host_name_prefix(std::size_t max_size);

}  // namespace pma
