#include "plant/core/demonstration.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pma {
namespace {

std::string shape(const Eigen::MatrixXd& m) { return std::to_string(m.rows()) + "x" + std::to_string(m.cols()); }

}  // namespace

void validate_demonstration(const Demonstration& demo) {
  if (demo.pos.rows() < 1 || demo.pos.cols() < 2) {
    throw std::invalid_argument("Demonstration: pos is " + shape(demo.pos) +
                                ", expected d x n with d >= 1 and n >= 2 samples");
  }
  if (demo.vel.rows() != demo.pos.rows() || demo.vel.cols() != demo.pos.cols()) {
    throw std::invalid_argument("Demonstration: vel is " + shape(demo.vel) + ", expected " + shape(demo.pos) +
                                " like pos");
  }
  if (demo.t.size() != demo.pos.cols()) {
    throw std::invalid_argument("Demonstration: t has " + std::to_string(demo.t.size()) + " entries, expected " +
                                std::to_string(demo.pos.cols()) + " (one per sample)");
  }
  if (!demo.pos.allFinite() || !demo.vel.allFinite() || !demo.t.allFinite()) {
    throw std::invalid_argument("Demonstration: pos, vel and t must be finite");
  }
  for (Eigen::Index j = 1; j < demo.t.size(); ++j) {
    if (!(demo.t[j] > demo.t[j - 1])) {
      throw std::invalid_argument("Demonstration: t must be strictly increasing, but t[" + std::to_string(j) +
                                  "] = " + std::to_string(demo.t[j]) + " <= t[" + std::to_string(j - 1) +
                                  "] = " + std::to_string(demo.t[j - 1]));
    }
  }
}

std::vector<Demonstration> rollout_demonstrations(const DynamicalSystem& ds, const std::vector<Eigen::VectorXd>& starts,
                                                  double dt, std::size_t samples) {
  if (!(std::isfinite(dt) && dt > 0.0)) {
    throw std::invalid_argument("rollout_demonstrations: dt must be finite and > 0, got " + std::to_string(dt));
  }
  if (samples < 2) {
    throw std::invalid_argument("rollout_demonstrations: samples must be >= 2, got " + std::to_string(samples));
  }
  const auto d = static_cast<Eigen::Index>(ds.dim());
  const auto n = static_cast<Eigen::Index>(samples);
  std::vector<Demonstration> demos;
  demos.reserve(starts.size());
  for (std::size_t s = 0; s < starts.size(); ++s) {
    if (starts[s].size() != d || !starts[s].allFinite()) {
      throw std::invalid_argument("rollout_demonstrations: start " + std::to_string(s) + " must be finite of size " +
                                  std::to_string(d) + ", got size " + std::to_string(starts[s].size()));
    }
    Demonstration demo{Eigen::MatrixXd(d, n), Eigen::MatrixXd(d, n), Eigen::VectorXd(n)};
    Eigen::VectorXd xi = starts[s];
    for (Eigen::Index j = 0; j < n; ++j) {
      demo.pos.col(j) = xi;
      ds.evaluate({xi.data(), ds.dim()}, {demo.vel.col(j).data(), ds.dim()});
      demo.t[j] = static_cast<double>(j) * dt;
      xi += dt * demo.vel.col(j);
    }
    demos.push_back(std::move(demo));
  }
  return demos;
}

}  // namespace pma
