#include "runtime/plant_loop.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "runtime/peer_gone.hpp"
#include "runtime/sample_check.hpp"

namespace pma {
namespace {

double micros(PlantLoop::Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

PlantLoop::Clock::duration seconds(double s) {
  return std::chrono::duration_cast<PlantLoop::Clock::duration>(std::chrono::duration<double>(s));
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("PlantLoop: " + what);
}

/// The shortest text that reads back as x: 4.12, 1e+308, inf.
std::string number(double x) {
  char text[32];
  const auto [end, error] = std::to_chars(text, text + sizeof text, x);
  return error == std::errc{} ? std::string(text, end) : std::string("?");
}

/// "1 period", "3 periods".
std::string periods(std::int64_t n) { return std::to_string(n) + (n == 1 ? " period" : " periods"); }

std::string vector_text(const std::vector<double>& v) {
  std::string text = "[";
  for (std::size_t i = 0; i < v.size(); ++i) text += (i == 0 ? "" : ", ") + number(v[i]);
  return text + "]";
}

constexpr std::string_view kRejectionNames[] = {"unauthorised source", "not finite", "wrong dimension", "beyond u_max",
                                                "duplicate",           "old step",   "future step"};

}  // namespace

PlantLoop::PlantLoop(PlantLoopParts parts, PlantLoopConfig config, PlantLoopOutput& output, Now now)
    : plant_(std::move(parts.plant)),
      reference_(std::move(parts.reference)),
      disturbances_(std::move(parts.disturbances)),
      config_(std::move(config)),
      output_(output),
      now_(std::move(now)),
      dim_(plant_.dim()),
      metrics_(config_.h, std::move(parts.target)) {
  const auto d = static_cast<Eigen::Index>(dim_);
  require(config_.steps >= 1, "expected N >= 1 steps, got " + std::to_string(config_.steps));
  require(config_.h == plant_.h(), "h must be the plant's");
  require(reference_.rows() == d && reference_.cols() == config_.steps + 1,
          "expected a reference of " + std::to_string(dim_) + " x " + std::to_string(config_.steps + 1) +
              " samples, got " + std::to_string(reference_.rows()) + " x " + std::to_string(reference_.cols()));
  require(disturbances_ != nullptr && disturbances_->dim() == dim_,
          "expected a disturbance schedule of dimension " + std::to_string(dim_));
  require(metrics_.dim() == dim_, "expected a target of dimension " + std::to_string(dim_));
  require(config_.divergence_bound > 0.0, "the divergence bound must be > 0");
  require(config_.command_timeout.count() > 0, "the command timeout must be > 0");
  require(config_.claim_timeout.count() > 0, "the claim timeout must be > 0");
  require(std::isfinite(config_.pace_steps_per_s) && config_.pace_steps_per_s >= 0.0,
          "the pace must be finite and >= 0");
  // Every instant the run computes (t0 + k / pace, t0 + k tick) then stays far inside the clock's 64-bit range.
  require(config_.pace_steps_per_s == 0.0 ||
              static_cast<double>(config_.steps) / config_.pace_steps_per_s <= kMaxRunSeconds,
          "the paced run must last at most " + number(kMaxRunSeconds) +
              " s, N / pace = " + number(static_cast<double>(config_.steps) / config_.pace_steps_per_s) + " s");
  require(static_cast<bool>(now_), "no clock given");
  if (!lockstep()) {
    require(std::isfinite(config_.time_scale) && config_.time_scale > 0.0, "the time scale must be finite and > 0");
    require(std::isfinite(config_.deadline_fraction) && config_.deadline_fraction > 0.0,
            "the deadline fraction must be finite and > 0");
    const double tick_s = config_.h * config_.time_scale;
    require(tick_s * static_cast<double>(config_.steps) <= kMaxRunSeconds &&
                tick_s * config_.deadline_fraction <= kMaxRunSeconds,
            "the real-time run must last at most " + number(kMaxRunSeconds) + " s, N h time_scale = " +
                number(tick_s * static_cast<double>(config_.steps)) + " s, and so must a command's deadline, h " +
                "time_scale deadline_fraction = " + number(tick_s * config_.deadline_fraction) + " s");
    tick_ = seconds(tick_s);
    deadline_ = seconds(tick_s * config_.deadline_fraction);
  }
  const runtime::PlantSafety& safety = config_.safety;
  require(safety.command_timeout_periods >= 1, "command_timeout_periods must be >= 1");
  const Eigen::VectorXd& u_max = safety.u_max;
  require(u_max.size() == 0 || u_max.size() == 1 || u_max.size() == d,
          "expected u_max of 1 or " + std::to_string(dim_) + " entries, got " + std::to_string(u_max.size()));
  for (Eigen::Index i = 0; i < u_max.size(); ++i) {
    require(std::isfinite(u_max[i]) && u_max[i] > 0.0, "every entry of u_max must be finite and > 0");
  }
  if (u_max.size() > 0) {
    u_max_.resize(dim_);
    for (std::size_t i = 0; i < dim_; ++i) u_max_[i] = u_max[u_max.size() == 1 ? 0 : static_cast<Eigen::Index>(i)];
  }
  if (safety.safe_command == runtime::SafeCommandKind::value) {
    require(safety.safe_value.size() == d && safety.safe_value.allFinite(),
            "expected a safe command of " + std::to_string(dim_) + " finite entries");
    safe_.assign(safety.safe_value.data(), safety.safe_value.data() + d);
    for (std::size_t i = 0; i < u_max_.size(); ++i) {
      require(std::abs(safe_[i]) <= u_max_[i], "the safe command must be within u_max");
    }
  }
  u_.assign(dim_, 0.0);
  d_.assign(dim_, 0.0);
  u_applied_.reserve(dim_);
  d_applied_.reserve(dim_);
  // Every step's statistics have their room from the start: a tick never allocates.
  const auto samples = static_cast<std::size_t>(config_.steps) + 1;
  period_.reserve(samples);
  jitter_.reserve(samples);
  exec_.reserve(samples);
  created_ = now_();
}

PlantLoop::TimePoint PlantLoop::pace_at(std::int64_t k) const {
  return t0_ + seconds(static_cast<double>(k) / config_.pace_steps_per_s);
}

bool PlantLoop::served() const { return controller_.has_value() && (!config_.require_monitor || monitor_.has_value()); }

ClaimUse PlantLoop::refuse(const PlantClaim& claim, std::string reason) {
  output_.note(LoopNote{published_, true, "claim of " + claim.participant + " refused: " + reason});
  output_.publish_claim_ack(ClaimAck{claim.participant, claim.token, false, -1, std::move(reason)});
  return ClaimUse::refused;
}

ClaimUse PlantLoop::on_claim(const PlantClaim& c) {
  const std::string run = "run '" + config_.run_id + "'";
  if (over_ || stop_requested_) return refuse(c, run + " has ended");
  if (c.role == ClaimRole::monitor) {
    if (monitor_) return ClaimUse::repeated;
    monitor_ = c.source;
    output_.note(LoopNote{published_, false, "claimed by the monitor " + c.participant});
    output_.publish_claim_ack(ClaimAck{c.participant, c.token, true, -1, {}});
    return ClaimUse::taken;
  }
  const auto same = [&](const std::optional<Claimant>& who) {
    return who && who->source == c.source && who->token == c.token;
  };
  if (same(controller_)) {
    controller_->heard = now_();
    return ClaimUse::repeated;
  }
  if (same(taking_over_)) return ClaimUse::repeated;
  if (!c.take_over) {
    if (controller_) {
      return refuse(c, run + " is served by the controller " + controller_->participant +
                           "; another controller must ask to take it over");
    }
    controller_ = Claimant{c.source, c.participant, c.token, now_(), c.scheduling};
    output_.note(LoopNote{published_, false, "claimed by the controller " + c.participant});
    output_.publish_claim_ack(ClaimAck{c.participant, c.token, true, 0, {}});
    return ClaimUse::taken;
  }
  if (lockstep()) return refuse(c, run + " is a lockstep run: only a real-time run can be taken over");
  if (!begun_) return refuse(c, run + " has not begun: there is nothing to take over");
  if (taking_over_) return refuse(c, "a take-over of " + run + " by " + taking_over_->participant + " is pending");
  if (controller_->source == c.source) return refuse(c, c.participant + " already serves " + run);
  taking_over_ = Claimant{c.source, c.participant, c.token, now_(), c.scheduling};
  output_.note(LoopNote{published_, false,
                        "take-over requested by the controller " + c.participant + ": it replaces " +
                            controller_->participant + " at the next tick"});
  return ClaimUse::pending;
}

void PlantLoop::on_source_lost(const SourceId& source) {
  if (over_) return;
  const std::string lost = " " + std::string(runtime::kPeerGone);
  if (taking_over_ && taking_over_->source == source) {
    output_.note(
        LoopNote{published_, true, "take-over by the controller " + taking_over_->participant + " dropped: it" + lost});
    taking_over_.reset();
  }
  if (controller_ && controller_->source == source) {
    if (now_() - controller_->heard < config_.peer_lease / 2) {
      output_.note(LoopNote{published_, true,
                            "its controller " + controller_->participant +
                                " was reported gone, but was heard from within half its liveliness lease: ignored"});
      return;
    }
    const std::string who = "its controller " + controller_->participant + lost;
    if (!lockstep() && begun_ && commanded_) {
      output_.note(LoopNote{published_, true, who + "; the watchdog keeps the plant safe"});
    } else if (begun_) {
      // Lockstep time stands still between steps, and a real-time run not commanded yet is under the safe command:
      // the plant stays where it is, which is its safe state.
      abort_step_ = k_;
      end(RunStatus::aborted, "aborted at step " + std::to_string(k_) + " (t = " + number(time_of(k_)) + " s): " + who +
                                  "; the plant stays at state " + std::to_string(k_));
    } else {
      end(RunStatus::aborted, "aborted before step 0: " + who);
    }
  }
  if (monitor_ && *monitor_ == source && !over_) {
    output_.note(LoopNote{published_, true, "the monitor" + lost + "; the run goes on without its record"});
  }
}

CommandUse PlantLoop::reject(Rejection why, const PlantCommand& c, const std::string& detail) {
  std::uint64_t* counters[] = {&rejected_.unauthorised, &rejected_.not_finite, &rejected_.wrong_dimension,
                               &rejected_.beyond_u_max, &rejected_.duplicate,  &rejected_.old_step,
                               &rejected_.future_step};
  const auto kind = static_cast<std::size_t>(why);
  ++*counters[kind];
  const auto bit = static_cast<std::uint8_t>(1u << kind);
  if ((noted_kinds_ & bit) == 0) {  // logged once per kind and run: a flood of bad samples stays one line
    noted_kinds_ = static_cast<std::uint8_t>(noted_kinds_ | bit);
    const std::string name(kRejectionNames[kind]);
    output_.note(LoopNote{published_, true,
                          "command for step " + std::to_string(c.step) + " rejected (" + name + "): " + detail +
                              "; further " + name + " commands of this run are only counted"});
  }
  return CommandUse::rejected;
}

std::span<const double> PlantLoop::bounded(std::span<const double> u, std::vector<double>& into, bool& beyond) {
  beyond = false;
  if (u_max_.empty()) return u;
  for (std::size_t i = 0; i < dim_; ++i) beyond = beyond || std::abs(u[i]) > u_max_[i];
  if (!beyond || config_.safety.u_limit == runtime::CommandLimit::refuse) return u;
  into.resize(dim_);
  for (std::size_t i = 0; i < dim_; ++i) into[i] = std::clamp(u[i], -u_max_[i], u_max_[i]);
  return into;
}

CommandUse PlantLoop::on_command(const PlantCommand& c, bool may_step) {
  if (over_ || stop_requested_) return CommandUse::ignored;
  const TimePoint arrival = now_();
  // Who sent it first: whatever a stranger sends is only an unauthorised command.
  if (!controller_) {
    return reject(Rejection::unauthorised, c,
                  "participant " + c.source.hex() + " holds no claim of run '" + config_.run_id +
                      "', which no controller has claimed yet");
  }
  if (c.source != controller_->source) {
    return reject(Rejection::unauthorised, c,
                  "participant " + c.source.hex() + " is not the run's controller " + controller_->participant);
  }
  if (c.token != controller_->token) {
    return reject(Rejection::unauthorised, c, "its token is not the one of the controller's claim");
  }
  controller_->heard = arrival;
  if (!begun_ || c.step > k_) {
    return reject(Rejection::future_step, c,
                  begun_ ? "the latest state is step " + std::to_string(k_) : std::string("no state published yet"));
  }
  if (c.step < k_) {
    if (!lockstep()) {
      ++late_;  // it arrived after its tick
      return CommandUse::late;
    }
    return reject(Rejection::old_step, c, "the plant is at step " + std::to_string(k_));
  }
  if (has_queued_) return reject(Rejection::duplicate, c, "step " + std::to_string(k_) + " has its command already");
  if (const std::string bad = check_sample(c.u, dim_, "command u"); !bad.empty()) {
    return reject(c.u.size() != dim_ ? Rejection::wrong_dimension : Rejection::not_finite, c, bad);
  }
  bool beyond = false;
  const std::span<const double> u = bounded(c.u, clipped_, beyond);
  if (beyond) {
    if (config_.safety.u_limit == runtime::CommandLimit::refuse) {
      std::string what;
      for (std::size_t i = 0; i < dim_ && what.empty(); ++i) {
        if (std::abs(c.u[i]) > u_max_[i]) {
          what = "u[" + std::to_string(i) + "] = " + number(c.u[i]) + " is beyond u_max " + number(u_max_[i]);
        }
      }
      return reject(Rejection::beyond_u_max, c, what);
    }
    ++clipped_count_;
  }
  if (may_step && lockstep() && !paced()) {
    step_lockstep(u, c.exec_time_us, c.held_non_finite);
    return CommandUse::stepped;
  }
  queued_.u.assign(u.begin(), u.end());
  queued_.exec_time_us = c.exec_time_us;
  queued_.held_non_finite = c.held_non_finite;
  queued_.arrival = arrival;
  has_queued_ = true;
  return CommandUse::queued;
}

void PlantLoop::count_command_for_unknown_run() {
  if (!over_) ++rejected_.unknown_run;
}

void PlantLoop::count_injection_for_unknown_run() {
  if (!over_) ++rejected_injections_;
}

InjectionAck PlantLoop::inject(const PlantInjection& in) {
  InjectionAck ack;
  ack.injection_id = in.injection_id;
  std::string& reason = ack.reason;
  // The window's steps in unsigned arithmetic, as any two steps of a sample may be: last - first + 1 wraps to 0 only
  // for the whole int64 range, and the count of values is compared by division, so neither can overflow.
  const bool empty = in.last_step < in.first_step;
  const std::uint64_t steps =
      empty ? 0 : static_cast<std::uint64_t>(in.last_step) - static_cast<std::uint64_t>(in.first_step) + 1;
  const bool too_long = !empty && (steps == 0 || steps > std::numeric_limits<std::uint64_t>::max() / dim_);
  if (over_) {
    reason = "run '" + config_.run_id + "' has ended";
  } else if (in.dim != dim_) {
    reason = "dimension " + std::to_string(in.dim) + ", the run has " + std::to_string(dim_);
  } else if (empty || too_long || in.values.size() % dim_ != 0 || in.values.size() / dim_ != steps) {
    reason = "expected " + (too_long ? std::string("2^64 or more") : std::to_string(steps * dim_)) +
             " values for steps " + std::to_string(in.first_step) + ".." + std::to_string(in.last_step) + ", got " +
             std::to_string(in.values.size());
  } else if (in.first_step <= published_) {
    reason = "window starts at step " + std::to_string(in.first_step) + " but the run is already at step " +
             std::to_string(published_);
  } else if (in.first_step > config_.steps) {
    reason = "window starts at step " + std::to_string(in.first_step) + ", after the run's last step " +
             std::to_string(config_.steps);
  } else {
    // A value that alone moves the state by more than the divergence bound in one step is no disturbance a run can
    // take: refused like a non-finite one, so that it cannot end the run diverged (docs/dds.md).
    const double largest = config_.divergence_bound / config_.h;
    for (std::size_t i = 0; i < in.values.size() && reason.empty(); ++i) {
      const std::string at = "value for step " + std::to_string(in.first_step + static_cast<std::int64_t>(i / dim_)) +
                             ", axis " + std::to_string(i % dim_);
      if (!std::isfinite(in.values[i])) {
        reason = at + " is not finite";
      } else if (std::abs(in.values[i]) > largest) {
        reason = at + " is " + number(in.values[i]) + ", beyond divergence_bound / h = " + number(largest);
      }
    }
  }
  ack.accepted = reason.empty();
  if (ack.accepted) {
    injections_.push_back(Injection{in.first_step, in.last_step, {in.values.begin(), in.values.end()}});
  } else {
    ++rejected_injections_;
  }
  output_.publish_ack(ack);
  return ack;
}

void PlantLoop::request_stop(RunStatus as) {
  stop_requested_ = true;
  stop_as_ = as == RunStatus::interrupted || as == RunStatus::aborted ? as : RunStatus::stopped;
}

void PlantLoop::poll() {
  if (finished_) return;
  if (!over_) {
    const TimePoint now = now_();
    try {
      if (stop_requested_) {
        std::string why(runtime::to_string(stop_as_));
        why += begun_ ? " at step " + std::to_string(k_) : " before step 0";
        if (stop_as_ == RunStatus::aborted) {
          why += " by its orchestrator: a participant of the run was lost";
          if (begun_) abort_step_ = k_;  // the plant stays at its last published state
        }
        end(stop_as_, why);
      } else if (!begun_) {
        if (served()) {
          begin();
        } else if (now >= created_ + config_.claim_timeout) {
          end(RunStatus::failed, std::string(controller_ ? "no monitor" : "no controller") + " took run '" +
                                     config_.run_id + "' within " + std::to_string(config_.claim_timeout.count()) +
                                     " ms");
        }
      } else if (!lockstep()) {
        if (now >= t0_ + (k_ + 1) * tick_) tick(now);
      } else if (has_queued_ && (!paced() || now >= pace_at(k_))) {
        step_lockstep(queued_.u, queued_.exec_time_us, queued_.held_non_finite);
      } else if (now >= waiting_since_ + config_.command_timeout) {
        // Lockstep time stands still between steps: the plant stays where it is, which is its safe state.
        abort_step_ = k_;
        end(RunStatus::aborted, "aborted at step " + std::to_string(k_) + " (t = " + number(time_of(k_)) +
                                    " s): no command for step " + std::to_string(k_) + " within " +
                                    std::to_string(config_.command_timeout.count()) + " ms; the plant stays at state " +
                                    std::to_string(k_));
      }
    } catch (const std::exception& e) {
      end(RunStatus::failed, e.what());
    }
  }
  if (over_) publish_summary();
}

PlantLoop::TimePoint PlantLoop::wake_at() const {
  if (over_ || stop_requested_) return TimePoint::min();
  if (!begun_) return served() ? TimePoint::min() : created_ + config_.claim_timeout;
  if (!lockstep()) return t0_ + (k_ + 1) * tick_;
  if (has_queued_) return paced() ? pace_at(k_) : TimePoint::min();
  return waiting_since_ + config_.command_timeout;
}

void PlantLoop::begin() {
  begun_ = true;
  t0_ = now_();
  last_tick_ = t0_;
  k_ = 0;
  output_.note(LoopNote{0, false, "every claim is in: stepping from step 0"});
  if (publish_step()) waiting_since_ = now_();
}

// u_k: a command that passed every check.
void PlantLoop::take_command(std::span<const double> u, double exec_time_us, bool held_non_finite) {
  std::copy(u.begin(), u.end(), u_.begin());
  exec_.add(exec_time_us);
  faults_ += held_non_finite ? 1 : 0;
}

// d_k: the scenario's schedule plus the accepted injections, as run_episode takes it from the schedule alone.
void PlantLoop::disturbance() {
  std::fill(d_.begin(), d_.end(), 0.0);
  disturbances_->value(k_, d_);
  for (const Injection& inj : injections_) {
    if (k_ < inj.first || k_ > inj.last) continue;
    const std::size_t row = static_cast<std::size_t>(k_ - inj.first) * dim_;
    for (std::size_t i = 0; i < dim_; ++i) d_[i] += inj.values[row + i];
  }
}

// xi_{k+1} = plant(xi_k, u_k, d_k) with run_episode's divergence test (docs/math.md §6); false: the run ended.
bool PlantLoop::advance() {
  disturbance();
  if (!plant_.step(u_, d_) || !within_bound(plant_.state(), config_.divergence_bound)) {
    end(RunStatus::diverged, "state diverged at step " + std::to_string(k_ + 1));
    return false;
  }
  u_applied_ = u_;
  d_applied_ = d_;
  return true;
}

// Step k's state goes out: metrics, then the sample (the reference first, in real time). False when the run is
// over: its last step, a metric that is no longer finite, or the state not published.
bool PlantLoop::publish_step() {
  const std::span<const double> ref{reference_.col(k_).data(), dim_};
  metrics_.add(k_, plant_.state(), ref);
  published_at_ = now_();
  // Lockstep: every side takes xi*_k from the resolved scenario, which saves one message a step.
  if (!lockstep()) output_.publish_reference(k_, ref);
  const PlantStateView view{k_, time_of(k_), plant_.state(), u_applied_, d_applied_};
  if (!output_.publish_state(view)) {
    end(RunStatus::failed, "state " + std::to_string(k_) + " not written");
    return false;
  }
  published_ = k_;
  // A state within a huge divergence bound can still square to infinity: such a run has diverged, never ok.
  const MetricsSums& m = metrics_.sums();
  if (!std::isfinite(m.sum_sq) || !std::isfinite(m.sum_abs) || !std::isfinite(m.sum_t_abs) ||
      !std::isfinite(m.last_final_sq)) {
    end(RunStatus::diverged, "the tracking metrics are not finite at step " + std::to_string(k_) + " (ISE " +
                                 number(config_.h * m.sum_sq) + ")");
    return false;
  }
  if (k_ >= config_.steps) {
    end(RunStatus::ok, {});
    return false;
  }
  return true;
}

void PlantLoop::step_lockstep(std::span<const double> u, double exec_time_us, bool held_non_finite) {
  try {
    take_command(u, exec_time_us, held_non_finite);  // before the queue is released: u may be the queued command
    has_queued_ = false;
    ++commanded_steps_;
    if (!advance()) return;
    const TimePoint now = now_();
    period_.add(micros(now - last_tick_));
    last_tick_ = now;
    ++k_;
    if (!publish_step()) return;
    waiting_since_ = paced() ? std::max(now_(), pace_at(k_)) : now_();
  } catch (const std::exception& e) {
    end(RunStatus::failed, e.what());
  }
}

// Real time: tick k + 1 is due; the plant steps from k with the command of k if it came (late or not), else with
// the last one held, and after command_timeout_periods ticks in a row without one, with the safe command.
void PlantLoop::tick(TimePoint now) {
  period_.add(micros(now - last_tick_));
  jitter_.add(std::abs(micros(now - (t0_ + (k_ + 1) * tick_))));
  const runtime::PlantSafety& safety = config_.safety;
  bool aborting = false;
  bool no_first_command = false;
  if (has_queued_) {
    take_command(queued_.u, queued_.exec_time_us, queued_.held_non_finite);
    if (queued_.arrival - published_at_ > deadline_) ++late_;
    has_queued_ = false;
    missing_in_row_ = 0;
    commanded_ = true;
    ++commanded_steps_;
    if (safe_engaged_) {
      safe_engaged_ = false;
      output_.note(LoopNote{k_, false,
                            "commands resumed at step " + std::to_string(k_) + " after " +
                                std::to_string(k_ - safe_since_) + " steps under the safe command"});
    }
  } else if (!commanded_) {
    // Before its controller's first command (its answer to state 0 may still be on its way: the claim's ack and the
    // first states reach it on different topics), the plant applies the safe command; the watchdog arms with that
    // first command, and a controller that sends none within the claim timeout ends the run.
    ++missing_;
    ++safe_steps_;
    if (safety.safe_command == runtime::SafeCommandKind::value) std::copy(safe_.begin(), safe_.end(), u_.begin());
    if (now - t0_ >= config_.claim_timeout) no_first_command = true;
  } else {
    ++missing_;
    // A tick that follows its state at once (the plant catching up after a stall of its own) gave the controller
    // no time to answer: it does not count towards the watchdog.
    if (now - published_at_ >= tick_ / 2) ++missing_in_row_;
    if (missing_in_row_ >= safety.command_timeout_periods) {
      if (!safe_engaged_) {
        if (safety.safe_command == runtime::SafeCommandKind::zero) std::fill(u_.begin(), u_.end(), 0.0);
        if (safety.safe_command == runtime::SafeCommandKind::value) std::copy(safe_.begin(), safe_.end(), u_.begin());
        if (safety.on_command_loss == runtime::CommandLoss::abort) {
          aborting = true;
        } else {
          safe_engaged_ = true;
          safe_since_ = k_;
          output_.note(LoopNote{k_, true,
                                "no command for " + periods(missing_in_row_) + ": safe command " +
                                    std::string(runtime::to_string(safety.safe_command)) + " applied from step " +
                                    std::to_string(k_) + " until commands return"});
        }
      }
      if (!aborting) ++degraded_;
      ++safe_steps_;
    } else {
      ++held_steps_;  // before the watchdog's timeout, a missing command's step runs on the last one
    }
  }
  if (!advance()) return;
  last_tick_ = now;
  ++k_;
  if (no_first_command) {
    abort_step_ = k_;
    end(RunStatus::aborted, "aborted at step " + std::to_string(k_) + " (t = " + number(time_of(k_)) +
                                " s): no command within " + std::to_string(config_.claim_timeout.count()) +
                                " ms of step 0; safe command applied until then");
  } else if (aborting) {
    // The state reached under the safe command is the last one, published below: where the plant stays.
    abort_step_ = k_;
    const std::string safe = safety.safe_command == runtime::SafeCommandKind::value
                                 ? vector_text(safe_)
                                 : std::string(runtime::to_string(safety.safe_command));
    end(RunStatus::aborted, "aborted at step " + std::to_string(k_) + " (t = " + number(time_of(k_)) +
                                " s): no command for " + periods(missing_in_row_) + "; safe command " + safe +
                                " applied");
  } else {
    hand_over();
  }
  publish_step();
}

// A pending take-over takes effect: from this step on, only the new controller's commands count.
void PlantLoop::hand_over() {
  if (!taking_over_) return;
  const Claimant previous = std::move(*controller_);
  controller_ = std::move(taking_over_);
  taking_over_.reset();
  ++handovers_;
  output_.note(LoopNote{k_, false,
                        "handover at step " + std::to_string(k_) + ": the controller " + previous.participant +
                            " is replaced by " + controller_->participant});
  output_.publish_claim_ack(ClaimAck{controller_->participant, controller_->token, true, k_, {}});
  output_.publish_claim_ack(ClaimAck{previous.participant, previous.token, false, k_,
                                     "taken over by " + controller_->participant + " at step " + std::to_string(k_)});
}

void PlantLoop::end(RunStatus status, std::string message) {
  if (over_) return;
  over_ = true;
  status_ = status;
  message_ = std::move(message);
}

void PlantLoop::publish_summary() {
  if (taking_over_) {  // the run ended before the tick that would have switched to it
    const PlantClaim pending{
        ClaimRole::controller,   taking_over_->source, taking_over_->participant, taking_over_->token, true,
        taking_over_->scheduling};
    taking_over_.reset();
    refuse(pending,
           "run '" + config_.run_id + "' ended " + std::string(runtime::to_string(status_)) + " before the take-over");
  }
  RunSummary& s = summary_;
  s.run_id = config_.run_id;
  s.status = status_;
  s.message = message_;
  if (s.status == RunStatus::ok && degraded_ > 0) {
    s.message = std::to_string(degraded_) + " steps under the safe command " +
                std::string(runtime::to_string(config_.safety.safe_command));
  }
  s.steps = std::max<std::int64_t>(published_, 0);
  s.metrics = metrics_.result();
  s.period = period_.summary();
  s.jitter = jitter_.summary();
  s.exec = exec_.summary();
  s.late_commands = late_;
  s.missing_commands = missing_;
  s.rejected = rejected_;
  s.rejected_samples = rejected_.total();
  s.rejected_injections = rejected_injections_;
  s.controller_faults = faults_;
  s.wall_time_s = begun_ ? std::chrono::duration<double>(now_() - t0_).count() : 0.0;
  s.abort_step = abort_step_;
  s.abort_time_s = abort_step_ >= 0 ? time_of(abort_step_) : -1.0;
  s.degraded_steps = degraded_;
  s.clipped_commands = clipped_count_;
  s.handovers = handovers_;
  s.commanded_steps = commanded_steps_;
  s.held_steps = held_steps_;
  s.safe_steps = safe_steps_;
  s.plant_scheduling = config_.scheduling;
  s.controller_scheduling = controller_ ? controller_->scheduling : std::string();
  finished_ = true;
  output_.publish_summary(s);
}

}  // namespace pma
