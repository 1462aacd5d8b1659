#include "runtime/plant_loop.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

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

}  // namespace

RunSummary RunSummary::failure(std::string message) {
  RunSummary s;
  s.status = RunStatus::failed;
  s.message = std::move(message);
  return s;
}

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
  require(std::isfinite(config_.pace_steps_per_s) && config_.pace_steps_per_s >= 0.0,
          "the pace must be finite and >= 0");
  require(static_cast<bool>(now_), "no clock given");
  if (!lockstep()) {
    require(std::isfinite(config_.time_scale) && config_.time_scale > 0.0, "the time scale must be finite and > 0");
    require(std::isfinite(config_.deadline_fraction) && config_.deadline_fraction > 0.0,
            "the deadline fraction must be finite and > 0");
    const double tick_s = config_.h * config_.time_scale;
    tick_ = seconds(tick_s);
    deadline_ = seconds(tick_s * config_.deadline_fraction);
  }
  u_.assign(dim_, 0.0);
  d_.assign(dim_, 0.0);
}

PlantLoop::TimePoint PlantLoop::pace_at(std::int64_t k) const {
  return t0_ + seconds(static_cast<double>(k) / config_.pace_steps_per_s);
}

void PlantLoop::begin() {
  if (begun_) throw std::logic_error("PlantLoop::begin: called twice");
  begun_ = true;
  t0_ = now_();
  last_tick_ = t0_;
  k_ = 0;
  commands_.erase(commands_.begin(), commands_.lower_bound(0));
  try {
    if (publish_step()) waiting_since_ = now_();
  } catch (const std::exception& e) {
    end(RunStatus::failed, e.what());
  }
}

CommandUse PlantLoop::on_command(const PlantCommand& c, bool may_step) {
  if (over_ || stop_requested_) return CommandUse::ignored;
  const TimePoint arrival = now_();
  if (begun_ && c.step < k_) {
    ++late_;  // real time: it arrived after its tick
    return CommandUse::late;
  }
  if (begun_ && may_step && lockstep() && !paced() && c.step == k_) {
    step_lockstep(c.u, c.exec_time_us, c.held_non_finite);
    return CommandUse::stepped;
  }
  QueuedCommand& q = commands_[c.step];
  q.u.assign(c.u.begin(), c.u.end());
  q.exec_time_us = c.exec_time_us;
  q.held_non_finite = c.held_non_finite;
  q.arrival = arrival;
  return CommandUse::queued;
}

InjectionAck PlantLoop::inject(const PlantInjection& in) {
  InjectionAck ack;
  ack.injection_id = in.injection_id;
  std::string& reason = ack.reason;
  const std::int64_t steps = in.last_step - in.first_step + 1;
  if (over_) {
    reason = "run '" + config_.run_id + "' has ended";
  } else if (in.dim != dim_) {
    reason = "dimension " + std::to_string(in.dim) + ", the run has " + std::to_string(dim_);
  } else if (steps < 1 || in.values.size() != static_cast<std::size_t>(steps) * dim_) {
    reason = "expected " + std::to_string(std::max<std::int64_t>(steps, 0) * static_cast<std::int64_t>(dim_)) +
             " values for steps " + std::to_string(in.first_step) + ".." + std::to_string(in.last_step) + ", got " +
             std::to_string(in.values.size());
  } else if (in.first_step <= published_) {
    reason = "window starts at step " + std::to_string(in.first_step) + " but the run is already at step " +
             std::to_string(published_);
  } else {
    for (std::size_t i = 0; i < in.values.size() && reason.empty(); ++i) {
      if (!std::isfinite(in.values[i])) {
        reason = "value for step " + std::to_string(in.first_step + static_cast<std::int64_t>(i / dim_)) + ", axis " +
                 std::to_string(i % dim_) + " is not finite";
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
  stop_as_ = as == RunStatus::interrupted ? RunStatus::interrupted : RunStatus::stopped;
}

void PlantLoop::poll() {
  if (!begun_ || finished_) return;
  if (!over_) {
    const TimePoint now = now_();
    try {
      if (stop_requested_) {
        end(stop_as_, std::string(runtime::to_string(stop_as_)) + " at step " + std::to_string(k_));
      } else if (!lockstep()) {
        if (now >= t0_ + (k_ + 1) * tick_) tick(now);
      } else if (const auto it = commands_.find(k_); it != commands_.end() && (!paced() || now >= pace_at(k_))) {
        const QueuedCommand& q = it->second;
        step_lockstep(q.u, q.exec_time_us, q.held_non_finite);
      } else if (now >= waiting_since_ + config_.command_timeout) {
        end(RunStatus::failed, "no command for step " + std::to_string(k_) + " within " +
                                   std::to_string(config_.command_timeout.count()) + " ms");
      }
    } catch (const std::exception& e) {
      end(RunStatus::failed, e.what());
    }
  }
  if (over_) publish_summary();
}

PlantLoop::TimePoint PlantLoop::wake_at() const {
  if (!begun_ || over_ || stop_requested_) return TimePoint::min();
  if (!lockstep()) return t0_ + (k_ + 1) * tick_;
  if (commands_.count(k_) != 0) return paced() ? pace_at(k_) : TimePoint::min();
  return waiting_since_ + config_.command_timeout;
}

// u_k: a valid command replaces it, an invalid one is rejected with its reason and the last valid u_k is held.
void PlantLoop::take_command(std::span<const double> u, double exec_time_us, bool held_non_finite) {
  const std::string bad = check_sample(u, dim_, "command u");
  if (bad.empty()) {
    std::copy(u.begin(), u.end(), u_.begin());
  } else {
    ++rejected_samples_;
    output_.command_rejected(k_, bad);
  }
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
// over: its last step, or the state not published.
bool PlantLoop::publish_step() {
  const std::span<const double> ref{reference_.col(k_).data(), dim_};
  metrics_.add(k_, plant_.state(), ref);
  published_at_ = now_();
  // Lockstep: every side takes xi*_k from the resolved scenario, which saves one message a step.
  if (!lockstep()) output_.publish_reference(k_, ref);
  const PlantStateView view{k_, static_cast<double>(k_) * config_.h, plant_.state(), u_applied_, d_applied_};
  if (!output_.publish_state(view)) {
    end(RunStatus::failed, "state " + std::to_string(k_) + " not written");
    return false;
  }
  published_ = k_;
  if (k_ >= config_.steps) {
    end(RunStatus::ok, {});
    return false;
  }
  return true;
}

void PlantLoop::step_lockstep(std::span<const double> u, double exec_time_us, bool held_non_finite) {
  try {
    take_command(u, exec_time_us, held_non_finite);  // before the erase below: u may be a queued command's
    if (!advance()) return;
    const TimePoint now = now_();
    period_.add(micros(now - last_tick_));
    last_tick_ = now;
    ++k_;
    commands_.erase(commands_.begin(), commands_.lower_bound(k_));
    if (!publish_step()) return;
    waiting_since_ = paced() ? std::max(now_(), pace_at(k_)) : now_();
  } catch (const std::exception& e) {
    end(RunStatus::failed, e.what());
  }
}

// Real time: tick k + 1 is due; the plant steps from k with the command of k if it came (late or not), else with
// the last one held.
void PlantLoop::tick(TimePoint now) {
  period_.add(micros(now - last_tick_));
  jitter_.add(std::abs(micros(now - (t0_ + (k_ + 1) * tick_))));
  const auto it = commands_.find(k_);
  if (it == commands_.end()) {
    ++missing_;
  } else {
    take_command(it->second.u, it->second.exec_time_us, it->second.held_non_finite);
    if (it->second.arrival - published_at_ > deadline_) ++late_;
  }
  commands_.erase(commands_.begin(), commands_.upper_bound(k_));
  if (!advance()) return;
  last_tick_ = now;
  ++k_;
  publish_step();
}

void PlantLoop::end(RunStatus status, std::string message) {
  if (over_) return;
  over_ = true;
  status_ = status;
  message_ = std::move(message);
}

void PlantLoop::publish_summary() {
  RunSummary& s = summary_;
  s.status = status_;
  s.message = message_;
  s.steps = std::max<std::int64_t>(published_, 0);
  s.metrics = metrics_.result();
  s.period = period_.summary();
  s.jitter = jitter_.summary();
  s.exec = exec_.summary();
  s.late_commands = late_;
  s.missing_commands = missing_;
  s.rejected_samples = rejected_samples_;
  s.rejected_injections = rejected_injections_;
  s.controller_faults = faults_;
  s.wall_time_s = std::chrono::duration<double>(now_() - t0_).count();
  finished_ = true;
  output_.publish_summary(s);
}

}  // namespace pma
