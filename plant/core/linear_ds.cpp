#include "plant/core/linear_ds.hpp"

#include <Eigen/Eigenvalues>
#include <stdexcept>
#include <string>

namespace pma {

LinearDs::LinearDs(Eigen::MatrixXd a, Eigen::VectorXd attractor) : a_(std::move(a)), attractor_(std::move(attractor)) {
  if (a_.rows() == 0 || a_.rows() != a_.cols()) {
    throw std::invalid_argument("LinearDs: A must be a non-empty square matrix, got " + std::to_string(a_.rows()) +
                                "x" + std::to_string(a_.cols()));
  }
  if (attractor_.size() != a_.rows()) {
    throw std::invalid_argument("LinearDs: attractor has dimension " + std::to_string(attractor_.size()) +
                                ", expected " + std::to_string(a_.rows()) + " (the size of A)");
  }
  if (!a_.allFinite() || !attractor_.allFinite()) {
    throw std::invalid_argument("LinearDs: A and the attractor must be finite");
  }
  const Eigen::VectorXcd eig = Eigen::EigenSolver<Eigen::MatrixXd>(a_, false).eigenvalues();
  for (Eigen::Index i = 0; i < eig.size(); ++i) {
    if (!(eig[i].real() < 0.0)) {
      throw std::invalid_argument("LinearDs: A must be Hurwitz, but it has an eigenvalue with real part " +
                                  std::to_string(eig[i].real()));
    }
  }
}

void LinearDs::evaluate(std::span<const double> xi, std::span<double> xi_dot) const {
  // Plain loops: for the d = 2..7 of reaching motions they beat Eigen's dynamic-size GEMV dispatch.
  const LinearDsTables t = tables();
  switch (t.d) {
    case 1: return linear_ds_kernel<1>(t, xi.data(), xi_dot.data());
    case 2: return linear_ds_kernel<2>(t, xi.data(), xi_dot.data());
    case 3: return linear_ds_kernel<3>(t, xi.data(), xi_dot.data());
    default: return linear_ds_kernel<0>(t, xi.data(), xi_dot.data());
  }
}

}  // namespace pma
