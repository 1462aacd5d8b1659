#pragma once
/// @file
/// The one interface every reaching controller implements (docs/math.md §§2 and 4).
///
/// Timing, for every controller: at step k = 0..N-1 the controller receives the latest measurement xi_k and the
/// reference xi*_k and returns u_k, which the plant applies over [t_k, t_{k+1}).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace pma {

/// What one update produced.
enum class UpdateStatus {
  ok,
  /// The law produced a non-finite value on at least one axis; that axis holds its last finite value
  /// (docs/math.md §2: a non-finite u_k is never sent).
  held_non_finite,
};

/// The non-finite hold of one axis (docs/math.md §2: a non-finite u_k is never sent): a finite u becomes the axis's
/// last finite value; a non-finite one is replaced by it. Returns true when u was replaced. Controller::update
/// applies it to every axis; an episode runner that steps a law outside its object (episode/episode.cpp) calls it too.
inline bool hold_non_finite(double& u, double& last_finite) {
  if (std::isfinite(u)) {
    last_finite = u;
    return false;
  }
  u = last_finite;
  return true;
}

class Controller {
 public:
  virtual ~Controller() = default;

  [[nodiscard]] std::size_t dim() const { return last_finite_.size(); }
  [[nodiscard]] virtual std::string_view name() const = 0;

  /// Clears every internal state (integrators, memories, the held command): the next update is step 0 of a
  /// new run.
  void reset();

  /// Computes u_k (size dim()) from the reference xi*_k and the measurement xi_k. Spans have size dim().
  /// A non-finite component is replaced by that axis's last finite value (0 before the first) and counted.
  UpdateStatus update(std::int64_t k, std::span<const double> reference, std::span<const double> measurement,
                      std::span<double> u);

  /// Number of updates that held a non-finite value since the last reset.
  [[nodiscard]] std::int64_t fault_count() const { return faults_; }

  /// The hold state: every axis's last finite command (0 before the first).
  [[nodiscard]] std::span<const double> last_finite() const { return last_finite_; }
  /// Replaces the hold state (last finite commands, size dim(), and fault count), e.g. after an episode runner
  /// applied hold_non_finite in its own locals. Throws std::invalid_argument on a size mismatch.
  void restore_hold(std::span<const double> last_finite, std::int64_t faults);

 protected:
  explicit Controller(std::size_t dim) : last_finite_(dim, 0.0) {}

  /// The law itself; writes u without checks.
  virtual void compute(std::int64_t k, std::span<const double> reference, std::span<const double> measurement,
                       std::span<double> u) = 0;
  virtual void reset_state() = 0;

 private:
  std::vector<double> last_finite_;
  std::int64_t faults_ = 0;
};

}  // namespace pma
