// A reader callback that writes, in a participant that also reads what it writes: the pattern of the monitor (it
// claims a run from its START callback and reads claims) and of the lockstep plant. With Fast DDS 2.9.1's
// intra-process delivery this deadlocks now and then: the callback holds its reader's lock and waits for the
// writer's, while the writer's periodic heartbeat, delivered to the reader of the same process, holds the writer's
// lock and waits for the first reader's (docs/dds.md, "Intra-process delivery"). DdsNode turns that delivery off.
// The teardown is watched too: deleting a writer whose history its heartbeat still walks spun for good in 2.9.1
// (docs/dds.md, "Deleting a writer"); DdsNode empties each history before deleting.
#include <gtest/gtest.h>

#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <mutex>
#include <string_view>
#include <thread>

#include "transport/dds_node.hpp"
#include "transport/topics.hpp"

namespace pma::net {
namespace {

using namespace std::chrono_literals;

// Domain id: 103 for this file.
constexpr int kDomain = 103;

/// Runs `step` on a thread of its own, again and again, until destroyed.
class Background {
 public:
  explicit Background(std::function<void()> step)
      : thread_([this, step = std::move(step)] {
          while (!stop_.load()) step();
        }) {}
  ~Background() {
    stop_ = true;
    thread_.join();
  }
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST(CallbackWrite, DdsNodeTurnsIntraProcessDeliveryOff) {
  DdsNode node(kDomain, "callback-write-setting", Transport::shm);
  EXPECT_EQ(eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings().intraprocess_delivery,
            eprosima::fastrtps::INTRAPROCESS_OFF);
}

// The answerer writes a state from each command's callback and reads its own states (a stream writer: a heartbeat
// every 5 ms, the window in which the deadlock happened); the asker sends the next command once the answer came.
// Every answer must come: a deadlocked answerer stops for good.
TEST(CallbackWrite, AReaderCallbackThatWritesNeverDeadlocksWithItsOwnParticipantsReaders) {
  constexpr std::uint64_t kRounds = 3000;
  std::mutex mutex;
  std::condition_variable answered;
  std::uint64_t last_answer = 0;
  bool got_answer = false;
  std::atomic<std::uint64_t> own_states_seen{0};
  std::atomic<std::uint64_t> progress{0};  // the last command answered, for the watchdog
  std::atomic<const char*> phase{"starting"};
  // A deadlock can stop this very thread (a write delivered in-process runs the answerer's callback on it), and
  // deadlocked threads can be neither joined nor torn down: a watchdog, which outlives the participants, ends the
  // process, failed, when no answer came for 10 s, or when the test as a whole took a minute (a teardown that hangs).
  const auto began = std::chrono::steady_clock::now();
  Background watchdog([&, seen = std::uint64_t{0}, since = began]() mutable {
    std::this_thread::sleep_for(50ms);
    const auto now = std::chrono::steady_clock::now();
    if (const std::uint64_t at = progress.load(); at != seen) {
      seen = at;
      since = now;
    }
    const bool exchanging = std::string_view(phase.load()) == "exchanging";
    if ((exchanging && now - since > 10s) || now - began > 60s) {
      std::fprintf(stderr, "FAILED: stuck %s (last command answered: %llu): a participant is deadlocked\n",
                   phase.load(), static_cast<unsigned long long>(seen));
      std::_Exit(1);
    }
  });

  DdsNode answerer(kDomain, "callback-write-answerer", Transport::shm);
  auto& states = answerer.make_writer(topics::kState);
  answerer.make_reader(topics::kState, [&](const msg::PlantState& s) {
    if (s.run_id() == "callback_write") ++own_states_seen;
  });
  answerer.make_reader(topics::kCommand, [&](const msg::Command& c) {
    msg::PlantState s;
    s.run_id(c.run_id());
    s.step(c.step());
    s.xi({static_cast<double>(c.step()), 0.0});
    states.write(s);
  });

  DdsNode asker(kDomain, "callback-write-asker", Transport::shm);
  auto& commands = asker.make_writer(topics::kCommand);
  asker.make_reader(topics::kState, [&](const msg::PlantState& s) {
    if (s.run_id() != "callback_write") return;
    std::lock_guard lock(mutex);
    last_answer = s.step();
    progress = s.step();
    got_answer = true;
    answered.notify_all();
  });
  ASSERT_TRUE(commands.matches().wait_for(1, 20s));
  ASSERT_TRUE(states.matches().wait_for(2, 20s));  // its own reader and the asker's
  phase = "exchanging";

  // Another thread of the answerer writes the same writer meanwhile, as a participant's own threads do.
  Background side([&, s = msg::PlantState()]() mutable {
    s.run_id("callback_write_side");
    s.step(s.step() + 1);
    states.write(s);
    std::this_thread::sleep_for(1ms);
  });
  for (std::uint64_t k = 1; k <= kRounds; ++k) {
    msg::Command c;
    c.run_id("callback_write");
    c.step(k);
    c.u({0.0, 0.0});
    ASSERT_TRUE(commands.write(c));
    std::unique_lock lock(mutex);
    answered.wait(lock, [&] { return got_answer && last_answer == k; });  // bounded by the watchdog
  }
  phase = "waiting for the answerer's own reader";
  // Its own reader got them too (over the transport now), possibly a few after the asker did.
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (own_states_seen.load() < kRounds && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(own_states_seen.load(), kRounds);
  phase = "tearing down";
}

}  // namespace
}  // namespace pma::net
