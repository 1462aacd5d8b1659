#include "reference/reference.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pma {
namespace {

void check_timing(double h, std::int64_t steps, const char* who) {
  if (!(std::isfinite(h) && h > 0.0)) throw std::invalid_argument(std::string(who) + ": h must be finite and > 0");
  if (steps < 0) throw std::invalid_argument(std::string(who) + ": steps must be >= 0");
}

}  // namespace

Eigen::MatrixXd exact_ds_reference(const DynamicalSystem& f, const Eigen::VectorXd& xi0, double h, std::int64_t steps,
                                   double mu) {
  check_timing(h, steps, "exact_ds_reference");
  const auto d = static_cast<Eigen::Index>(f.dim());
  if (xi0.size() != d) throw std::invalid_argument("exact_ds_reference: xi0 dimension differs from the model's");
  if (!(mu >= 0.0 && mu <= 1.0)) throw std::invalid_argument("exact_ds_reference: mu must be in [0, 1]");
  Eigen::MatrixXd r(d, steps + 1);
  r.col(0) = xi0;
  Eigen::VectorXd rate(d);
  for (std::int64_t k = 0; k < steps; ++k) {
    f.evaluate({r.col(k).data(), f.dim()}, {rate.data(), f.dim()});
    r.col(k + 1) = mu * r.col(k) + h * rate;
  }
  return r;
}

Eigen::MatrixXd minimum_jerk_reference(const Eigen::VectorXd& xi0, const Eigen::VectorXd& xi_f, double duration,
                                       double h, std::int64_t steps) {
  check_timing(h, steps, "minimum_jerk_reference");
  if (xi0.size() != xi_f.size() || xi0.size() == 0) {
    throw std::invalid_argument("minimum_jerk_reference: xi0 and xi_f must have the same dimension >= 1");
  }
  if (!(std::isfinite(duration) && duration > 0.0)) {
    throw std::invalid_argument("minimum_jerk_reference: duration must be finite and > 0");
  }
  Eigen::MatrixXd r(xi0.size(), steps + 1);
  for (std::int64_t k = 0; k <= steps; ++k) {
    const double s = std::min(static_cast<double>(k) * h / duration, 1.0);
    const double blend = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
    r.col(k) = xi0 + (xi_f - xi0) * blend;
  }
  return r;
}

Eigen::MatrixXd resampled_reference(const Eigen::VectorXd& t, const Eigen::MatrixXd& positions, double h,
                                    std::int64_t steps) {
  check_timing(h, steps, "resampled_reference");
  const Eigen::Index n = t.size();
  if (n < 1 || positions.cols() != n || positions.rows() < 1) {
    throw std::invalid_argument("resampled_reference: need n >= 1 times and a d x n position matrix");
  }
  for (Eigen::Index i = 1; i < n; ++i) {
    if (!(t[i] > t[i - 1])) throw std::invalid_argument("resampled_reference: times must be strictly increasing");
  }
  if (!t.allFinite() || !positions.allFinite()) throw std::invalid_argument("resampled_reference: non-finite sample");
  Eigen::MatrixXd r(positions.rows(), steps + 1);
  Eigen::Index seg = 0;
  for (std::int64_t k = 0; k <= steps; ++k) {
    const double tk = t[0] + static_cast<double>(k) * h;
    while (seg + 1 < n && t[seg + 1] <= tk) ++seg;
    if (seg + 1 >= n) {
      r.col(k) = positions.col(n - 1);
    } else {
      const double w = (tk - t[seg]) / (t[seg + 1] - t[seg]);
      r.col(k) = (1.0 - w) * positions.col(seg) + w * positions.col(seg + 1);
    }
  }
  return r;
}

}  // namespace pma
