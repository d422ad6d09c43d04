// The settings a user's system file leaves open, from the user's loop.
#include "wncs/sim/defaults.hpp"

#include <algorithm>
#include <cmath>
#include <complex>

#include "wncs/core/poly.hpp"

namespace wncs::sim {

double largest_round_trip(const design::NetworkOptions& n) {
  switch (n.model) {
    case design::DelayModel::constant: return n.rtt_min;
    case design::DelayModel::uniform: return n.rtt_max;
    case design::DelayModel::bursty: return std::max(n.rtt_max, n.burst_max);
    case design::DelayModel::trace: {
      double m = 0;
      for (std::size_t i = 0; i < n.trace_forward.size() && i < n.trace_backward.size(); ++i)
        m = std::max(m, n.trace_forward[i] + n.trace_backward[i]);
      return m;
    }
  }
  return n.rtt_max;
}

namespace {

/// x rounded up to two significant digits (437 -> 440, 0.1234 -> 0.13).
double round_up_2(double x) {
  if (!(x > 0) || !std::isfinite(x)) return x;
  const int k = static_cast<int>(std::floor(std::log10(x))) - 1;  // x = m 10^k with m in [10, 100)
  const double m = std::ceil(x / std::pow(10.0, k) - 1e-9);
  return k >= 0 ? m * std::pow(10.0, k) : m / std::pow(10.0, -k);  // 14 / 10 = 1.4, not 14 x 0.1 = 1.4000000000000001
}

}  // namespace

DurationBasis default_duration(const System& sys, const design::NetworkOptions& network) {
  DurationBasis b;
  // The continuous loop as built, without delay: s den + (Kp s + Ki/T) num (the PI of eq. (3)).
  const Poly den = sys.plant.tf.den, num = sys.plant.tf.num;
  const Poly cl = Poly{0.0, 1.0} * den + Poly{sys.pi.ki / sys.T, sys.pi.kp} * num;
  double slowest_rate = INFINITY;
  for (const std::complex<double> p : cl.roots()) {
    if (!(p.real() < 0)) b.closed_loop_stable = false;
    slowest_rate = std::min(slowest_rate, std::abs(p.real()));
  }
  if (b.closed_loop_stable && std::isfinite(slowest_rate) && slowest_rate > 0) {
    b.tau_cl = 1.0 / slowest_rate;
  } else {
    b.closed_loop_stable = false;
    double tc = 0;  // the plant's slowest time constant over its nonzero poles
    for (const std::complex<double> p : den.roots())
      if (std::abs(p) > 0) tc = std::max(tc, 1.0 / std::abs(p));
    b.tau_cl = std::max(tc, 10 * sys.T);
  }
  b.largest_delay = largest_round_trip(network) + sys.plant.dead_time;
  const double lo = 100 * sys.T, hi = std::min(3600.0, 1e6 * sys.T);
  b.seconds = std::clamp(round_up_2(10 * b.tau_cl + 10 * b.largest_delay), std::min(lo, hi), hi);
  return b;
}

}  // namespace wncs::sim

namespace wncs::sim {

double mean_round_trip(const design::NetworkOptions& n) {
  switch (n.model) {
    case design::DelayModel::constant: return n.rtt_min;
    case design::DelayModel::uniform:
    case design::DelayModel::bursty: return 0.5 * (n.rtt_min + n.rtt_max);
    case design::DelayModel::trace: {
      double s = 0;
      const std::size_t k = std::min(n.trace_forward.size(), n.trace_backward.size());
      for (std::size_t i = 0; i < k; ++i) s += n.trace_forward[i] + n.trace_backward[i];
      return k ? s / static_cast<double>(k) : 0.0;
    }
  }
  return 0.5 * (n.rtt_min + n.rtt_max);
}

OpenSettings open_settings(const Config& cfg, bool user_file) {
  OpenSettings o;
  if (!user_file) return o;
  o.duration = !cfg.has("sim.duration");
  o.tm_fixed = !cfg.has("sim.tm_fixed");
  o.delay = !cfg.has("sim.delay");
  return o;
}

DurationBasis fill_open_settings(SimOptions& o, const System& sys, const OpenSettings& open) {
  if (open.tm_fixed) o.tm_fixed = mean_round_trip(o.network);
  DurationBasis b;
  if (open.duration) {
    b = default_duration(sys, o.network);
    o.duration = b.seconds;
  }
  return b;
}

}  // namespace wncs::sim
