#pragma once
/// @file
/// A controller's intake of one run's states (docs/dds.md, "Claims and command authorisation"), without DDS: it
/// admits xi_k only from the run's plant, with d finite entries, and counts what it rejects by kind, so that no
/// command is ever computed from a state the plant did not publish. It also counts the run's refused gains updates:
/// together they are the controller's record of the bad input of the run.
///
/// Inputs   know_plant   the run's plant: the writer of the plant's accepted answer to this controller's claim
///          admit        a state sample with its writer
///          count_unknown_run, count_refused_gains
/// Outputs  the verdict of each sample (with the reason, and whether it is the first of its kind in the run: the
///          caller logs that one and only counts the rest), the held states once the plant is known, the counts.
///
/// A sample's values are checked first (dimension, then finite), then its writer, so each kind counts what is wrong
/// with the sample itself. Until the plant is known (its ack can come after its first state: topics are not ordered
/// with respect to each other) a valid state is held, at most kMaxHeld of them; take_held hands over those of the
/// plant, in arrival order, and rejects the others.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "runtime/source_id.hpp"

namespace pma::runtime {

/// States a controller rejected during a run, by reason; never answered with a command.
struct RejectedStates {
  std::uint64_t not_finite = 0;       ///< a NaN or infinite entry of xi
  std::uint64_t wrong_dimension = 0;  ///< not d entries
  std::uint64_t not_from_plant = 0;   ///< written by a participant other than the run's plant
  std::uint64_t overflow = 0;         ///< held while the plant was not known yet, beyond kMaxHeld
  std::uint64_t unknown_run = 0;      ///< for a run the controller serves but does not know, received during this run

  [[nodiscard]] std::uint64_t total() const {
    return not_finite + wrong_dimension + not_from_plant + overflow + unknown_run;
  }
  friend bool operator==(const RejectedStates&, const RejectedStates&) = default;
};

enum class StateVerdict {
  accepted,  ///< from the plant, valid: answer it
  held,      ///< valid, the plant not known yet: kept for take_held
  rejected,  ///< counted by kind
};

struct StateAdmission {
  StateVerdict verdict = StateVerdict::accepted;
  std::string reason;          ///< rejected: why
  bool first_of_kind = false;  ///< rejected: the first of its kind in this run
};

struct HeldState {
  std::int64_t step = 0;
  std::vector<double> xi;
};

class StateIntake {
 public:
  static constexpr std::size_t kMaxHeld = 4096;  // the state topic's stream depth

  /// Throws std::invalid_argument unless dim >= 1.
  explicit StateIntake(std::size_t dim);

  /// The run's plant from now on (the first call decides; later ones change nothing).
  void know_plant(const SourceId& plant);
  [[nodiscard]] bool knows_plant() const { return plant_.has_value(); }
  /// Whether `source` is the run's plant (known).
  [[nodiscard]] bool is_plant(const SourceId& source) const { return plant_ == source; }

  StateAdmission admit(std::int64_t step, std::span<const double> xi, const SourceId& from);

  /// Once the plant is known: the held states it wrote, in arrival order (the others are counted as not from the
  /// plant, and the reason of the first one, if it is the first of its kind, is appended to `first_rejections`).
  std::vector<HeldState> take_held(std::vector<std::string>& first_rejections);

  /// A state of a run the caller serves but does not know; true when it is the first such state of this run.
  bool count_unknown_run();
  /// A gains update of this run refused (the caller checked it); returns the count so far.
  std::uint64_t count_refused_gains() { return ++refused_gains_; }

  [[nodiscard]] const RejectedStates& rejected() const { return rejected_; }
  [[nodiscard]] std::uint64_t refused_gains() const { return refused_gains_; }
  /// The record in one line, e.g. "rejected states 3 (not_finite 1, wrong_dimension 1, not_from_plant 1,
  /// overflow 0, unknown_run 0); refused gains 2".
  [[nodiscard]] std::string record() const;

 private:
  enum class Kind : std::uint8_t { not_finite, wrong_dimension, not_from_plant, overflow, unknown_run };
  StateAdmission reject(Kind kind, std::string reason);

  std::size_t dim_;
  std::optional<SourceId> plant_;
  struct Held {
    HeldState state;
    SourceId from;
  };
  std::vector<Held> held_;
  RejectedStates rejected_;
  std::uint64_t refused_gains_ = 0;
  std::uint8_t noted_kinds_ = 0;  // one bit per Kind already reported as the first of its kind
};

}  // namespace pma::runtime
