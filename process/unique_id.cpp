#include "process/unique_id.hpp"

#include <sys/random.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace pma {

std::uint64_t random_id64() {
  std::uint64_t id = 0;
  auto* bytes = reinterpret_cast<unsigned char*>(&id);
  std::size_t got = 0;
  while (got < sizeof id) {
    const ssize_t n = ::getrandom(bytes + got, sizeof id - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error(std::string("getrandom: ") + std::strerror(errno));
    got += static_cast<std::size_t>(n);
  }
  return id;
}

std::string id_hex(std::uint64_t id) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string text(16, '0');
  for (int i = 15; i >= 0; --i, id >>= 4) text[static_cast<std::size_t>(i)] = kDigits[id & 0xf];
  return text;
}

std::string random_id_hex() { return id_hex(random_id64()); }

std::string host_name_prefix(std::size_t max_size) {
  char host[256] = {0};
  if (::gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  std::string name;
  for (const char* c = host; *c != '\0' && name.size() < max_size; ++c) {
    const bool ok = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') || *c == '_' ||
                    *c == '.' || *c == '-';
    name += ok ? *c : '_';
  }
  return name;
}

}  // namespace pma
