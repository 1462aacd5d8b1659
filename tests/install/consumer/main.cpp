// ISE and IAE of two samples with h = 0.5 (docs/math.md §6): e_0 = (3, 4), e_1 = 0, so ISE = 0.5 * 25 and
// IAE = 0.5 * 5, exact in binary floating point.
#include <cstdio>
#include <vector>

#include "metrics/metrics.hpp"

int main() {
  pma::MetricsAccumulator m(0.5, Eigen::Vector2d(0.0, 0.0));
  m.add(0, std::vector<double>{3.0, 4.0}, std::vector<double>{0.0, 0.0});
  m.add(1, std::vector<double>{0.0, 0.0}, std::vector<double>{0.0, 0.0});
  const pma::Metrics r = m.result();
  std::printf("ise %.17g iae %.17g\n", r.ise, r.iae);
  return r.ise == 12.5 && r.iae == 2.5 ? 0 : 1;
}
