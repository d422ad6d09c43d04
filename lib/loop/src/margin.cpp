#include "wncs/loop/margin.hpp"

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include "wncs/core/error.hpp"
#include "wncs/core/poly.hpp"
#include "wncs/discretize/plant.hpp"

namespace wncs::loop {

namespace {

std::vector<double> mul(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> r(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) r[i + j] += a[i] * b[j];
  return r;
}

struct QLoop {
  std::vector<double> a, b;  // (1 - q) A(q) and (Kp (1 - q) + Ki q) B(q), ascending in q = z^-1
};

QLoop q_loop(const System& sys) {
  auto g = discretize::discretize_plant(sys.plant, sys.T, discretize::Method::zoh);
  const double kp = sys.pi.kp, ki = sys.pi.ki;
  return {mul({1.0, -1.0}, g.den), mul({kp, ki - kp}, g.num)};
}

std::vector<double> characteristic(const QLoop& l, int d) {
  std::size_t n = std::max(l.a.size(), l.b.size() + static_cast<std::size_t>(d));
  std::vector<double> p(n, 0.0);  // ascending in q
  for (std::size_t i = 0; i < l.a.size(); ++i) p[i] += l.a[i];
  for (std::size_t i = 0; i < l.b.size(); ++i) p[i + static_cast<std::size_t>(d)] += l.b[i];
  // Multiply by z^(n-1): coefficient of z^j is p[n-1-j].
  return std::vector<double>(p.rbegin(), p.rend());
}

double polynomial_radius(const std::vector<double>& z_ascending) {
  Poly p(z_ascending);
  double r = 0.0;
  for (auto root : p.roots()) r = std::max(r, std::abs(root));
  return r;
}

}  // namespace

std::vector<double> sampled_loop_characteristic(const System& sys, int d) {
  if (d < 0) throw InputError("delay in samples must be >= 0, got " + std::to_string(d));
  return characteristic(q_loop(sys), d);
}

SampledLoopMargin sampled_loop_margin(const System& sys, int max_delay_samples) {
  if (max_delay_samples < 0)
    throw InputError("max_delay_samples must be >= 0, got " + std::to_string(max_delay_samples));
  const QLoop l = q_loop(sys);
  SampledLoopMargin m;
  for (int d = 0; d <= max_delay_samples; ++d) {
    double r = polynomial_radius(characteristic(l, d));
    m.spectral_radius.push_back(r);
    if (!(r < 1.0)) break;
    m.max_stable_delay_samples = d;
  }
  m.limited = m.max_stable_delay_samples == max_delay_samples;
  m.tau_crit = m.max_stable_delay_samples < 0 ? 0.0 : m.max_stable_delay_samples * sys.T;
  return m;
}

double continuous_delay_margin(const Plant& plant, double kp, double ki) {
  using C = std::complex<double>;
  auto L = [&](double w) {
    C s(0.0, w);
    return (kp + ki / s) * plant.tf(s) * std::exp(-s * plant.dead_time);
  };
  auto f = [&](double w) { return std::abs(L(w)) - 1.0; };
  const int n = 4000;
  const double lo = std::log(1e-4), hi = std::log(1e4);
  double best = std::numeric_limits<double>::infinity();
  double w0 = std::exp(lo), f0 = f(w0);
  for (int i = 1; i <= n; ++i) {
    double w1 = std::exp(lo + (hi - lo) * i / n), f1 = f(w1);
    if ((f0 > 0) != (f1 > 0)) {
      double a = w0, b = w1, fa = f0;
      for (int it = 0; it < 200 && b - a > 1e-14 * b; ++it) {
        double c = 0.5 * (a + b), fc = f(c);
        if ((fc > 0) == (fa > 0)) {
          a = c;
          fa = fc;
        } else {
          b = c;
        }
      }
      double w = 0.5 * (a + b);
      double phi = std::numbers::pi + std::arg(L(w));  // in (0, 2 pi]
      best = std::min(best, phi / w);
    }
    w0 = w1;
    f0 = f1;
  }
  return best;
}

}  // namespace wncs::loop
