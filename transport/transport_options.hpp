#pragma once
/// @file
/// What a participant's options say about DDS, without Fast DDS headers: the transport, the emulated link latency,
/// and the error DDS plumbing throws. Node headers include this; only the transport library includes Fast DDS.

#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace pma::net {

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How participants reach each other. `shm`: this machine only, the data over shared memory, the discovery over UDP
/// on 127.0.0.1 (no traffic on any other interface); `loopback`: UDP on 127.0.0.1 only; `network`: Fast DDS's
/// built-in UDP + SHM on every interface (several machines). A participant profile of an XML file replaces the
/// transport choice (see ProfileChoice).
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

/// Fast DDS XML profiles (docs/dds.md, "XML profiles"). The file is Fast DDS's own variable, so that a deployment
/// that sets it for other Fast DDS programs works unchanged; every DDS subcommand's `--dds-profile [NAME@]FILE` sets
/// it and kProfileNameEnv, for the process and the ones it starts.
inline constexpr const char* kProfilesFileEnv = "FASTRTPS_DEFAULT_PROFILES_FILE";
inline constexpr const char* kProfileNameEnv = "PMA_DDS_PROFILE_NAME";
/// Discovery servers, IPv4:PORT separated by semicolons (a position is a server id), as Fast DDS and ROS 2 read it.
inline constexpr const char* kDiscoveryServerEnv = "ROS_DISCOVERY_SERVER";

/// What the environment chooses for every participant of this process. The participant profile is the one named
/// by kProfileNameEnv, else the file's is_default_profile="true" one; with neither, the built-in Transport applies
/// (the file may still redefine the endpoint QoS profiles). Discovery servers, when set, make the participant a
/// discovery-server client of exactly those servers, whichever its profile or transport.
struct ProfileChoice {
  std::string file;                 ///< absolute; empty: no file
  std::string participant_profile;  ///< empty: the built-in Transport
  std::string discovery_servers;    ///< empty: discovery as the profile or the transport says
};

/// Reads the three variables, loads the file into Fast DDS (before any participant and before the shipped QoS
/// profiles, so that a name it defines wins; a file is loaded once per process) and checks them. Throws DdsError
/// naming the file, the profile name or the variable and what was expected: a missing or unreadable file, XML that
/// is not well-formed, content Fast DDS refuses, a participant profile name the file lacks, a server list that
/// does not parse (Fast DDS itself would only log these and go on with its defaults).
ProfileChoice profile_choice();
/// Sets kProfilesFileEnv (made absolute: a child may run elsewhere) and kProfileNameEnv (unset without a NAME) for
/// this process and the processes it starts, from `FILE` or `NAME@FILE` (the form of `fastdds discovery -x`; a file
/// whose own name holds an @ is taken whole when it exists).
void set_profile(const std::string& choice);

}  // namespace pma::net
