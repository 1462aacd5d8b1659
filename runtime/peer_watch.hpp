#pragma once
/// @file
/// Whether a participant still hears its peers, decided from the health samples it receives on pma/health
/// (docs/dds.md, "Health"). The participant is *degraded* while it has a lost peer:
///   - a peer is another participant whose health it heard, of any role;
///   - a peer is lost once it has not been heard for `silence` and did not report `stopping` (which it does when it
///     leaves cleanly);
///   - a lost peer stops counting when it is heard again (it was only slow), or when a participant of its role is
///     heard for the first time after the lost peer's last sample (a restarted peer replaces the one that died).
/// So a participant whose crashed peer was restarted, and heard, goes back to what it reported; one that no longer
/// discovers anyone new after a peer died (the failure of docs/dds.md, "Shared memory and killed peers") stays
/// degraded, naming the peer it lost. A peer that dies for good also leaves it degraded: it stopped hearing a peer.
///
/// Pure: the caller passes the time. Not thread-safe: the caller holds its own lock.

#include <chrono>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "runtime/participant_state.hpp"

namespace pma::runtime {

class PeerWatch {
 public:
  using Clock = std::chrono::steady_clock;

  struct Options {
    /// Silence after which a peer is lost: five heartbeats (a participant beats once a second), so that a loaded
    /// machine's late heartbeat does not count as a lost peer.
    Clock::duration silence = std::chrono::seconds(5);
    /// Peers remembered, heard or lost; beyond it the one silent the longest is forgotten (bounded memory).
    std::size_t max_peers = 1024;
  };

  struct LostPeer {
    std::string participant;
    std::string role;
    Clock::time_point last_heard;
  };

  /// Throws std::invalid_argument when `silence` is not positive or `max_peers` is 0.
  explicit PeerWatch(Options options);
  PeerWatch() : PeerWatch(Options{}) {}

  /// A health sample of another participant (never this participant's own), received at `now`.
  void on_health(const std::string& participant, const std::string& role, ParticipantState state,
                 Clock::time_point now);

  /// The lost peers at `now`, the one silent the longest first; empty when none is lost (not degraded). Forgets the
  /// lost peers that were replaced.
  std::vector<LostPeer> check(Clock::time_point now);

  /// The detail of the degraded state, "not hearing controller-41-0a1b (silent 7.2 s, no new controller heard
  /// since)", one such part per lost peer joined by "; "; empty when `lost` is.
  static std::string describe(const std::vector<LostPeer>& lost, Clock::time_point now);

  /// The peers remembered (heard or lost).
  [[nodiscard]] std::size_t size() const { return peers_.size(); }

 private:
  struct Peer {
    std::string role;
    Clock::time_point first_heard;
    Clock::time_point last_heard;
  };

  [[nodiscard]] bool replaced(const Peer& lost) const;

  Options options_;
  std::map<std::string, Peer> peers_;
};

}  // namespace pma::runtime
