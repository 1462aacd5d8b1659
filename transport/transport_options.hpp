#pragma once
/// @file
/// What a participant's options say about DDS, without Fast DDS headers: the transport, the emulated link latency,
/// and the error DDS plumbing throws. Node headers include this; only the transport library includes Fast DDS.

#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string_view>

namespace pma::net {

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How participants reach each other. `shm`: this machine only, the data over shared memory, the discovery over UDP
/// on 127.0.0.1 (no traffic on any other interface); `loopback`: UDP on 127.0.0.1 only; `network`: Fast DDS's
/// built-in UDP + SHM on every interface (several machines). When FASTRTPS_DEFAULT_PROFILES_FILE is set, its default
/// participant profile is used instead.
///
/// A `shm` participant listens for data on a shared-memory port number of its own, drawn at random from
/// [kShmDataPortMin, kShmDataPortMax] and never reused, and has no shared-memory discovery port: Fast DDS 2.9.1
/// re-creates a shared-memory port whose listener was killed under the feet of the peers still using it, which then
/// stop hearing each other for good (docs/dds.md, "Shared memory and killed peers").
enum class Transport { shm, loopback, network };
Transport parse_transport(std::string_view name);
std::string_view transport_name(Transport transport);

/// Above every RTPS well-known port (7400 + 250 x 232 + 249 < 65 536): no UDP or shared-memory port of any domain
/// collides with a `shm` participant's data port.
inline constexpr std::uint32_t kShmDataPortMin = 100'000;
inline constexpr std::uint32_t kShmDataPortMax = 2'000'000'000;

/// Emulated network latency, a userspace netem for a loop that will run across machines (and for this kernel,
/// which has no sch_netem): every message a participant receives, data, acknowledgments and discovery alike, is
/// handed to the middleware at least this long after it arrived (messages of one receive thread queue behind each
/// other, as on a link). Read from kEmulatedLatencyEnv when a participant is created, so the processes a
/// participant starts inherit it; every DDS subcommand's `--emulate-latency` sets it. Lockstep results do not
/// change (only the loop's timing); a real-time loop sees late commands once the round trip passes the deadline.
inline constexpr const char* kEmulatedLatencyEnv = "PMA_EMULATED_LATENCY_US";
inline constexpr long kMaxEmulatedLatencyUs = 1'000'000;
/// The value of kEmulatedLatencyEnv (0 when unset). Throws DdsError, naming the variable and what it expects, when
/// it is not an integer in [0, kMaxEmulatedLatencyUs].
std::chrono::microseconds emulated_latency();
/// Sets kEmulatedLatencyEnv for this process and the ones it starts.
void set_emulated_latency(std::chrono::microseconds latency);

}  // namespace pma::net
