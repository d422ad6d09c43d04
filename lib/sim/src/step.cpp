#include "wncs/sim/step.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace wncs::sim {

StepMetrics::StepMetrics() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  rise_time = settling_time = overshoot_percent = undershoot_percent = peak = peak_time = steady_state_error = y_final =
      nan;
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
  s.y_final = yf;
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

void StepAccumulator::add(double y) {
  const std::size_t k = n_++;
  finite_ = finite_ && std::isfinite(y);
  if (k == 0) {
    ymax_ = ymin_ = peak_ = y;
    rise_max_.push_back({0, y, 0.0});
    rise_min_.push_back({0, y, 0.0});
  } else {
    if (y > ymax_) rise_max_.push_back({k, y, last_});
    if (y < ymin_) rise_min_.push_back({k, y, last_});
    ymax_ = std::max(ymax_, y);
    ymin_ = std::min(ymin_, y);
    if (std::abs(y) > std::abs(peak_)) {
      peak_ = y;
      ipeak_ = k;
    }
    above_.back().neighbour = y;  // sample k - 1 is the newest of both
    below_.back().neighbour = y;
    while (!above_.empty() && above_.back().y <= y) above_.pop_back();
    while (!below_.empty() && below_.back().y >= y) below_.pop_back();
  }
  above_.push_back({k, y, 0.0});
  below_.push_back({k, y, 0.0});
  last_ = y;
}

StepMetrics StepAccumulator::finish() const {
  StepMetrics s;
  const std::size_t n = n_;
  if (n < 2) return s;
  const double yf = last_;
  if (!(std::isfinite(yf) && yf != 0.0) || !finite_) return s;
  s.valid = true;
  s.steady_state_error = setpoint_ - yf;
  s.y_final = yf;
  // z = y / yf is monotone in y: the first sample with z >= level is a strict record of the running maximum
  // (yf > 0) or minimum (yf < 0), with the same arithmetic as step_metrics.
  const std::vector<Sample>& records = yf > 0 ? rise_max_ : rise_min_;
  auto first_passage = [&](double level) {
    for (const Sample& r : records) {
      const double zk = r.y / yf;
      if (zk >= level) {
        if (r.k == 0) return 0.0;
        const double zp = r.neighbour / yf;
        return (static_cast<double>(r.k - 1) + (level - zp) / (zk - zp)) * T_;
      }
    }
    return -1.0;
  };
  const double t10 = first_passage(0.1), t90 = first_passage(0.9);
  if (t90 >= 0) s.rise_time = t90 - t10;
  const double zmax = std::max(ymax_ / yf, ymin_ / yf), zmin = std::min(ymax_ / yf, ymin_ / yf);
  s.overshoot_percent = 100 * (zmax > 1 ? zmax - 1 : 0.0);
  s.undershoot_percent = 100 * (zmin < 0 ? -zmin : 0.0);
  s.peak = std::abs(peak_);
  s.peak_time = static_cast<double>(ipeak_) * T_;
  // The last sample outside the band is above every later sample (outside above yf) or below them.
  s.settling_time = 0.0;
  const Sample* last_out = nullptr;
  for (const auto* stack : {&above_, &below_})
    for (auto it = stack->rbegin(); it != stack->rend(); ++it)
      if (it->k + 1 < n && std::abs(it->y / yf - 1) > band_) {
        if (!last_out || it->k > last_out->k) last_out = &*it;
        break;
      }
  if (last_out) {
    const double e0 = std::abs(last_out->y / yf - 1), e1 = std::abs(last_out->neighbour / yf - 1);
    s.settling_time = (static_cast<double>(last_out->k) + (e0 - band_) / (e0 - e1)) * T_;
  }
  return s;
}

}  // namespace wncs::sim
