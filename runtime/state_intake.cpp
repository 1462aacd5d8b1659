#include "runtime/state_intake.hpp"

#include <stdexcept>
#include <utility>

#include "runtime/sample_check.hpp"

namespace pma::runtime {

StateIntake::StateIntake(std::size_t dim) : dim_(dim) {
  if (dim_ < 1) throw std::invalid_argument("StateIntake: expected a dimension >= 1");
}

void StateIntake::know_plant(const SourceId& plant) {
  if (!plant_) plant_ = plant;
}

StateAdmission StateIntake::reject(Kind kind, std::string reason) {
  std::uint64_t* counters[] = {&rejected_.not_finite, &rejected_.wrong_dimension, &rejected_.not_from_plant,
                               &rejected_.overflow, &rejected_.unknown_run};
  ++*counters[static_cast<std::size_t>(kind)];
  const auto bit = static_cast<std::uint8_t>(1u << static_cast<unsigned>(kind));
  const bool first = (noted_kinds_ & bit) == 0;
  noted_kinds_ = static_cast<std::uint8_t>(noted_kinds_ | bit);
  return StateAdmission{StateVerdict::rejected, std::move(reason), first};
}

StateAdmission StateIntake::admit(std::int64_t step, std::span<const double> xi, const SourceId& from) {
  if (std::string bad = check_sample(xi, dim_, "state xi"); !bad.empty()) {
    return reject(xi.size() != dim_ ? Kind::wrong_dimension : Kind::not_finite,
                  "state " + std::to_string(step) + " rejected: " + bad);
  }
  if (!plant_) {
    if (held_.size() >= kMaxHeld) {
      return reject(Kind::overflow, "state " + std::to_string(step) + " rejected: " + std::to_string(kMaxHeld) +
                                        " states already wait for the plant's answer to the claim");
    }
    held_.push_back(Held{HeldState{step, {xi.begin(), xi.end()}}, from});
    return StateAdmission{StateVerdict::held, {}, false};
  }
  if (from != *plant_) {
    return reject(Kind::not_from_plant, "state " + std::to_string(step) + " rejected: written by participant " +
                                            from.hex() + ", not by the run's plant " + plant_->hex());
  }
  return StateAdmission{};
}

std::vector<HeldState> StateIntake::take_held(std::vector<std::string>& first_rejections) {
  std::vector<HeldState> taken;
  if (!plant_) return taken;
  for (Held& h : held_) {
    StateAdmission a = admit(h.state.step, h.state.xi, h.from);
    if (a.verdict == StateVerdict::accepted) {
      taken.push_back(std::move(h.state));
    } else if (a.first_of_kind) {
      first_rejections.push_back(std::move(a.reason));
    }
  }
  held_.clear();
  return taken;
}

bool StateIntake::count_unknown_run() { return reject(Kind::unknown_run, {}).first_of_kind; }

std::string StateIntake::record() const {
  const RejectedStates& r = rejected_;
  return "rejected states " + std::to_string(r.total()) + " (not_finite " + std::to_string(r.not_finite) +
         ", wrong_dimension " + std::to_string(r.wrong_dimension) + ", not_from_plant " +
         std::to_string(r.not_from_plant) + ", overflow " + std::to_string(r.overflow) + ", unknown_run " +
         std::to_string(r.unknown_run) + "); refused gains " + std::to_string(refused_gains_);
}

}  // namespace pma::runtime
