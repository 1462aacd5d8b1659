#pragma once

#include <stdexcept>
#include <string>

namespace pma {

/// A configuration or input-file error. The message always names the source (file and line, or the --set
/// override), the key, and what was expected: e.g.
///     scenarios/02_clf.yaml:14: controller.rho0: expected a number >= 0, got -1
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace pma
