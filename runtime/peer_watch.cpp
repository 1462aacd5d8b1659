#include "runtime/peer_watch.hpp"

#include <algorithm>
#include <stdexcept>

namespace pma::runtime {

PeerWatch::PeerWatch(Options options) : options_(options) {
  if (options_.silence <= Clock::duration::zero()) throw std::invalid_argument("peer watch: silence must be > 0");
  if (options_.max_peers == 0) throw std::invalid_argument("peer watch: max_peers must be > 0");
}

void PeerWatch::on_health(const std::string& participant, const std::string& role, ParticipantState state,
                          Clock::time_point now) {
  if (state == ParticipantState::stopping) {  // it left cleanly: nothing to miss
    peers_.erase(participant);
    return;
  }
  const auto it = peers_.find(participant);
  if (it != peers_.end()) {
    it->second.last_heard = std::max(it->second.last_heard, now);
    return;
  }
  if (peers_.size() >= options_.max_peers) {
    const auto oldest = std::min_element(peers_.begin(), peers_.end(), [](const auto& a, const auto& b) {
      return a.second.last_heard < b.second.last_heard;
    });
    peers_.erase(oldest);
  }
  peers_.emplace(participant, Peer{role, now, now});
}

bool PeerWatch::replaced(const Peer& lost) const {
  return std::any_of(peers_.begin(), peers_.end(), [&](const auto& entry) {
    return entry.second.role == lost.role && entry.second.first_heard > lost.last_heard;
  });
}

std::vector<PeerWatch::LostPeer> PeerWatch::check(Clock::time_point now) {
  std::vector<LostPeer> lost;
  std::vector<std::string> forget;
  for (const auto& [participant, peer] : peers_) {
    if (now - peer.last_heard < options_.silence) continue;
    if (replaced(peer)) {
      forget.push_back(participant);
    } else {
      lost.push_back(LostPeer{participant, peer.role, peer.last_heard});
    }
  }
  for (const std::string& participant : forget) peers_.erase(participant);
  std::stable_sort(lost.begin(), lost.end(),
                   [](const LostPeer& a, const LostPeer& b) { return a.last_heard < b.last_heard; });
  return lost;
}

std::string PeerWatch::describe(const std::vector<LostPeer>& lost, Clock::time_point now) {
  std::string text;
  for (const LostPeer& peer : lost) {
    const long tenths = static_cast<long>(
        std::chrono::duration_cast<std::chrono::milliseconds>(std::max(now - peer.last_heard, Clock::duration::zero()))
            .count() /
        100);
    if (!text.empty()) text += "; ";
    text += "not hearing " + peer.participant + " (silent " + std::to_string(tenths / 10) + "." +
            std::to_string(tenths % 10) + " s, no new " + peer.role + " heard since)";
  }
  return text;
}

}  // namespace pma::runtime
