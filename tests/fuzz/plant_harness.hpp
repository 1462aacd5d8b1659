#pragma once
/// @file
/// A PlantLoop driven by fuzzed operations, as a plant participant drives it from its topics: claims, commands,
/// injections, lost peers, stops and the clock. Checks what the run's record must say whatever it is sent.

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "runtime/plant_loop.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace pma::fuzz {

/// Keeps what the loop published and checks it as it comes.
class RecordingOutput final : public PlantLoopOutput {
 public:
  explicit RecordingOutput(double divergence_bound) : bound_(divergence_bound) {}

  bool publish_state(const PlantStateView& s) override {
    if (s.step != last_step_ + 1) broken("state " + std::to_string(s.step) + " after " + std::to_string(last_step_));
    last_step_ = s.step;
    for (const double u : s.u_applied) {
      if (!std::isfinite(u)) broken("a non-finite command was applied at step " + std::to_string(s.step));
    }
    for (const double d : s.d_applied) {
      if (!std::isfinite(d)) broken("a non-finite disturbance was applied at step " + std::to_string(s.step));
    }
    return true;
  }
  void publish_reference(std::int64_t, std::span<const double>) override {}
  void publish_ack(const InjectionAck& ack) override {
    if (ack.accepted != ack.reason.empty()) broken("an injection ack's reason does not match its verdict");
  }
  void publish_claim_ack(const ClaimAck&) override {}
  void publish_summary(const RunSummary&) override {
    if (++summaries_ != 1) broken("a second summary");
  }
  void note(const LoopNote&) override {}

 private:
  double bound_;
  std::int64_t last_step_ = -1;
  int summaries_ = 0;
};

/// Plays up to `max_ops` operations taken from `in` on `loop`, the clock advanced by the poll operations.
inline void play(PlantLoop& loop, Bytes& in, PlantLoop::TimePoint& now, int max_ops) {
  std::vector<SourceId> sources(3);
  for (std::size_t i = 0; i < sources.size(); ++i) {
    sources[i].size = 12;
    sources[i].bytes[0] = static_cast<std::uint8_t>(i + 1);
  }
  std::vector<double> values;
  for (int op = 0; op < max_ops && !in.empty() && !loop.finished(); ++op) {
    switch (in.byte() % 8) {
      case 0: {
        PlantClaim c;
        c.role = in.byte() % 4 == 0 ? ClaimRole::monitor : ClaimRole::controller;
        c.source = sources[in.byte() % sources.size()];
        c.participant = "p";
        c.token = in.byte() % 3;
        c.take_over = in.byte() % 2 == 1;
        loop.on_claim(c);
        break;
      }
      case 1:
      case 2: {
        PlantCommand c;
        const std::uint8_t how = in.byte();
        c.step = how < 200 ? loop.step() + (how % 3) - 1 : in.raw<std::int64_t>();
        values.resize(in.byte() % 4);
        for (double& v : values) v = in.number();
        c.u = values;
        c.exec_time_us = in.number();
        c.held_non_finite = in.byte() % 2 == 1;
        c.source = sources[in.byte() % sources.size()];
        c.token = in.byte() % 3;
        loop.on_command(c, in.byte() % 4 != 0);
        break;
      }
      case 3: {
        PlantInjection inj;
        inj.injection_id = in.raw<std::uint32_t>();
        const std::uint8_t how = in.byte();
        inj.first_step = how < 160 ? loop.step() + (how % 8) - 1 : in.raw<std::int64_t>();
        const std::uint8_t len = in.byte();
        inj.last_step = len < 200 ? inj.first_step + (len % 6) - 1 : in.raw<std::int64_t>();
        inj.dim = in.byte() % 4;
        values.resize(in.byte() % 16);
        for (double& v : values) v = in.number();
        inj.values = values;
        loop.inject(inj);
        break;
      }
      case 4:
      case 5:
        now += std::chrono::microseconds(static_cast<std::int64_t>(in.byte()) * in.byte() * 50);
        loop.poll();
        break;
      case 6: loop.on_source_lost(sources[in.byte() % sources.size()]); break;
      default: {
        const std::uint8_t what = in.byte();
        if (what < 85) {
          loop.count_command_for_unknown_run();
        } else if (what < 170) {
          loop.count_injection_for_unknown_run();
        } else {
          loop.request_stop(static_cast<RunStatus>(what % 6));
        }
        break;
      }
    }
  }
  // The run always ends, with one summary: stop it and let the clock run out every timeout.
  loop.request_stop();
  now += std::chrono::hours(1);
  loop.poll();
  if (!loop.finished()) broken("a stopped run did not finish");
}

}  // namespace pma::fuzz
