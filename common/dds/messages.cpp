#include "common/dds/messages.hpp"

#include <stdexcept>

namespace pma::net {

void validate_run_id(std::string_view run_id) {
  if (run_id.empty() || run_id.size() > kMaxRunId ||
      run_id.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-") !=
          std::string_view::npos) {
    throw std::invalid_argument("run id: expected 1 to 64 characters of letters, digits, '_', '.' and '-', got '" +
                                std::string(run_id) + "'");
  }
}

void to_sequence(std::span<const double> values, std::vector<double>& out, std::size_t bound) {
  if (values.size() > bound) {
    throw std::invalid_argument("sample: " + std::to_string(values.size()) + " values exceed the bound of " +
                                std::to_string(bound));
  }
  out.assign(values.begin(), values.end());
}

std::string check_sample(const std::vector<double>& values, std::size_t dim, std::string_view what) {
  if (values.size() != dim) {
    return std::string(what) + " has dimension " + std::to_string(values.size()) + ", expected " +
           std::to_string(dim);
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      return std::string(what) + "[" + std::to_string(i) + "] is not finite (" + std::to_string(values[i]) + ")";
    }
  }
  return {};
}

std::string bounded(std::string_view text, std::size_t bound) {
  return std::string(text.substr(0, bound));
}

}  // namespace pma::net
