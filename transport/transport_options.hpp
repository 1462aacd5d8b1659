#pragma once
/// @file
/// What a participant's options say about DDS, without Fast DDS headers: the transport, the emulated link latency,
/// and the error DDS plumbing throws. Node headers include this; only the transport library includes Fast DDS.

#include <chrono>
#include <stdexcept>
#include <string_view>

namespace pma::net {

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How participants reach each other. `shm`: shared memory only (this machine, no network traffic at all);
/// `loopback`: UDP on 127.0.0.1 only; `network`: Fast DDS's built-in UDP + SHM on every interface (several
/// machines). When FASTRTPS_DEFAULT_PROFILES_FILE is set, its default participant profile is used instead.
enum class Transport { shm, loopback, network };
Transport parse_transport(std::string_view name);
std::string_view transport_name(Transport transport);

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
