#include "runtime/run_table.hpp"

namespace pma {

bool RunFilter::serves(const std::string& id) const {
  if (runs.empty() && prefixes.empty()) return true;
  if (runs.count(id) != 0) return true;
  for (const std::string& prefix : prefixes) {
    if (id.starts_with(prefix)) return true;
  }
  return false;
}

FinishedRuns::FinishedRuns(std::size_t capacity) : capacity_(capacity) {
  if (capacity_ == 0) throw std::invalid_argument("FinishedRuns: capacity must be >= 1");
}

void FinishedRuns::insert(const std::string& id) {
  if (!ids_.insert(id).second) return;
  order_.push_back(id);
  if (order_.size() > capacity_) {
    ids_.erase(order_.front());
    order_.pop_front();
  }
}

}  // namespace pma
