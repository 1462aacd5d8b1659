// When a participant counts as no longer hearing its peers (runtime/peer_watch.hpp), on a fake clock: the times are
// passed in, so every boundary is checked to the tick.
#include "runtime/peer_watch.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace pma::runtime {
namespace {

using namespace std::chrono_literals;
using Clock = PeerWatch::Clock;

const Clock::time_point t0 = Clock::time_point{} + 1000h;

std::vector<std::string> names(const std::vector<PeerWatch::LostPeer>& lost) {
  std::vector<std::string> out;
  for (const auto& peer : lost) out.push_back(peer.participant);
  return out;
}

using Names = std::vector<std::string>;

TEST(PeerWatch, NothingIsLostBeforeAnyPeerWasHeard) {
  PeerWatch watch;
  EXPECT_TRUE(watch.check(t0 + 1000s).empty());
}

TEST(PeerWatch, APeerSilentForTheSilenceIsLostAtThatTick) {
  PeerWatch watch;  // silence 5 s
  watch.on_health("controller-1", "controller", ParticipantState::ready, t0);
  watch.on_health("controller-1", "controller", ParticipantState::done, t0 + 1s);
  EXPECT_TRUE(watch.check(t0 + 1s + 4999ms).empty());
  const auto lost = watch.check(t0 + 6s);
  ASSERT_EQ(names(lost), Names{"controller-1"});
  EXPECT_EQ(lost[0].role, "controller");
  EXPECT_EQ(lost[0].last_heard, t0 + 1s);
  EXPECT_EQ(names(watch.check(t0 + 1000s)), Names{"controller-1"}) << "a lost peer stays lost until replaced";
}

TEST(PeerWatch, APeerThatReportedStoppingIsNeverMissed) {
  PeerWatch watch;
  watch.on_health("controller-1", "controller", ParticipantState::ready, t0);
  watch.on_health("controller-1", "controller", ParticipantState::stopping, t0 + 1s);
  EXPECT_TRUE(watch.check(t0 + 1000s).empty());
  EXPECT_EQ(watch.size(), 0u);
}

TEST(PeerWatch, ALostPeerHeardAgainIsNoLongerLost) {
  PeerWatch watch;
  watch.on_health("monitor-7", "monitor", ParticipantState::ready, t0);
  EXPECT_EQ(names(watch.check(t0 + 6s)), Names{"monitor-7"});
  watch.on_health("monitor-7", "monitor", ParticipantState::ready, t0 + 7s);  // it was only slow
  EXPECT_TRUE(watch.check(t0 + 7s).empty());
  EXPECT_TRUE(watch.check(t0 + 11999ms).empty());
  EXPECT_EQ(names(watch.check(t0 + 12s)), Names{"monitor-7"});
}

TEST(PeerWatch, ANewParticipantOfItsRoleHeardAfterItsLastSampleReplacesIt) {
  PeerWatch watch;
  watch.on_health("controller-1", "controller", ParticipantState::done, t0);        // killed right after this
  watch.on_health("controller-2", "controller", ParticipantState::ready, t0 + 1s);  // its restart
  EXPECT_TRUE(watch.check(t0 + 5s).empty());
  EXPECT_EQ(watch.size(), 1u) << "the replaced peer is forgotten";
  // The replacement may itself die later: it is then lost in its turn.
  EXPECT_EQ(names(watch.check(t0 + 6s)), Names{"controller-2"});
}

TEST(PeerWatch, AParticipantHeardBeforeTheLostPeerLastSpokeIsNoReplacement) {
  PeerWatch watch;
  watch.on_health("controller-2", "controller", ParticipantState::ready, t0);
  watch.on_health("controller-1", "controller", ParticipantState::ready, t0 + 1s);
  watch.on_health("controller-1", "controller", ParticipantState::done, t0 + 2s);  // then silent
  for (int s = 3; s <= 9; ++s) watch.on_health("controller-2", "controller", ParticipantState::ready, t0 + s * 1s);
  EXPECT_TRUE(watch.check(t0 + 6999ms).empty());
  EXPECT_EQ(names(watch.check(t0 + 7s)), Names{"controller-1"});
}

TEST(PeerWatch, ANewParticipantOfAnotherRoleReplacesNothing) {
  PeerWatch watch;
  watch.on_health("controller-1", "controller", ParticipantState::done, t0);
  watch.on_health("monitor-3", "monitor", ParticipantState::ready, t0 + 1s);
  watch.on_health("monitor-3", "monitor", ParticipantState::ready, t0 + 5s);
  EXPECT_EQ(names(watch.check(t0 + 5s)), Names{"controller-1"});
}

// The failure this class is for: a plant that, after its controller was killed, never hears the restarted one (nor
// anyone new), while it still hears the monitor it knew.
TEST(PeerWatch, AParticipantThatHearsNoOneNewAfterAPeerDiedStaysDegraded) {
  PeerWatch watch;
  for (int s = 0; s <= 10; ++s) {
    watch.on_health("monitor-2", "monitor", ParticipantState::ready, t0 + s * 1s);
    watch.on_health("controller-3", "controller", ParticipantState::ready, t0 + s * 1s);
  }
  for (int s = 11; s <= 600; ++s) {
    watch.on_health("monitor-2", "monitor", ParticipantState::ready, t0 + s * 1s);
    if (s >= 15) {
      EXPECT_EQ(names(watch.check(t0 + s * 1s)), Names{"controller-3"}) << s << " s";
    }
  }
}

TEST(PeerWatch, LostPeersComeTheLongestSilentFirstAndTheDetailNamesEach) {
  PeerWatch watch;
  watch.on_health("plant-2", "plant", ParticipantState::done, t0 + 2200ms);
  watch.on_health("controller-1", "controller", ParticipantState::done, t0);
  const auto lost = watch.check(t0 + 7200ms);
  EXPECT_EQ(names(lost), (Names{"controller-1", "plant-2"}));
  EXPECT_EQ(PeerWatch::describe(lost, t0 + 7200ms),
            "not hearing controller-1 (silent 7.2 s, no new controller heard since); not hearing plant-2 (silent 5.0 "
            "s, no new plant heard since)");
  EXPECT_EQ(PeerWatch::describe({}, t0), "");
}

TEST(PeerWatch, MemoryIsBoundedByForgettingThePeerSilentTheLongest) {
  PeerWatch::Options options;
  options.max_peers = 2;
  PeerWatch watch(options);
  watch.on_health("plant-1", "plant", ParticipantState::ready, t0);
  watch.on_health("plant-2", "plant", ParticipantState::ready, t0 + 1s);
  watch.on_health("plant-1", "plant", ParticipantState::ready, t0 + 2s);
  watch.on_health("monitor-3", "monitor", ParticipantState::ready, t0 + 3s);  // plant-2 is forgotten
  EXPECT_EQ(watch.size(), 2u);
  EXPECT_EQ(names(watch.check(t0 + 100s)), (Names{"plant-1", "monitor-3"}));
}

TEST(PeerWatch, ASilenceThatIsNotPositiveOrNoRoomForPeersIsRefused) {
  PeerWatch::Options zero;
  zero.silence = Clock::duration::zero();
  EXPECT_THROW(PeerWatch{zero}, std::invalid_argument);
  PeerWatch::Options none;
  none.max_peers = 0;
  EXPECT_THROW(PeerWatch{none}, std::invalid_argument);
}

}  // namespace
}  // namespace pma::runtime
