#include "wncs/sim/step.hpp"

#include <cmath>
#include <cstddef>
#include <limits>

namespace wncs::sim {

StepMetrics::StepMetrics() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  rise_time = settling_time = overshoot_percent = undershoot_percent = peak = peak_time = steady_state_error = nan;
}

StepMetrics step_metrics(const std::vector<double>& y, double T, double setpoint, double band) {
  StepMetrics s;
  const std::size_t n = y.size();
  if (n < 2) return s;
  const double yf = y.back();
  if (!(std::isfinite(yf) && yf != 0.0)) return s;
  for (double v : y)
    if (!std::isfinite(v)) return s;
  s.valid = true;
  s.steady_state_error = setpoint - yf;
  auto z = [&](std::size_t k) { return y[k] / yf; };
  // One forward pass: the 10 % and 90 % crossings, the extremes of z, the peak of |y|.
  double t10 = -1, t90 = -1, zmax = z(0), zmin = z(0);
  std::size_t ipeak = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double zk = z(k);
    auto crossing = [&](double level) {
      return k == 0 ? 0.0 : (static_cast<double>(k - 1) + (level - z(k - 1)) / (zk - z(k - 1))) * T;
    };
    if (t10 < 0 && zk >= 0.1) t10 = crossing(0.1);
    if (t90 < 0 && zk >= 0.9) t90 = crossing(0.9);
    if (zk > zmax) zmax = zk;
    if (zk < zmin) zmin = zk;
    if (std::abs(y[k]) > std::abs(y[ipeak])) ipeak = k;
  }
  if (t90 >= 0) s.rise_time = t90 - t10;
  s.overshoot_percent = 100 * (zmax > 1 ? zmax - 1 : 0.0);
  s.undershoot_percent = 100 * (zmin < 0 ? -zmin : 0.0);
  s.peak = std::abs(y[ipeak]);
  s.peak_time = static_cast<double>(ipeak) * T;
  // Settling: scan back from the end (z(n-1) = 1 is inside) to the last sample outside the band.
  s.settling_time = 0.0;
  for (std::size_t k = n - 1; k-- > 0;) {
    const double e0 = std::abs(z(k) - 1);
    if (e0 > band) {
      const double e1 = std::abs(z(k + 1) - 1);
      s.settling_time = (static_cast<double>(k) + (e0 - band) / (e0 - e1)) * T;
      break;
    }
  }
  return s;
}

}  // namespace wncs::sim
