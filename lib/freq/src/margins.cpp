#include "wncs/freq/margins.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "wncs/core/error.hpp"

namespace wncs::freq {

namespace {

constexpr double kPi = std::numbers::pi;

std::vector<double> conv(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> r(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) r[i + j] += a[i] * b[j];
  return r;
}

// Bisection of a sign change of f on [a, b] (f(a), f(b) of different signs) to 1e-13 relative.
template <class F>
double bisect(F f, double a, double b) {
  double fa = f(a);
  for (int it = 0; it < 200 && b - a > 1e-13 * b; ++it) {
    const double c = 0.5 * (a + b), fc = f(c);
    if ((fc < 0) == (fa < 0)) {
      a = c;
      fa = fc;
    } else {
      b = c;
    }
  }
  return 0.5 * (a + b);
}

// Margins of the response L(w) on the increasing grid w (and, for a sampled loop, the Nyquist end point).
Margins margins_on(const std::function<cplx(double)>& L, const std::vector<double>& w, bool nyquist_end) {
  Margins m;
  m.w_min = w.front();
  m.w_max = w.back();
  auto logmag = [&](double x) { return std::log(std::abs(L(x))); };
  auto imag = [&](double x) { return L(x).imag(); };
  cplx prev = L(w[0]);
  for (std::size_t i = 1; i < w.size(); ++i) {
    const cplx cur = L(w[i]);
    const double g0 = std::log(std::abs(prev)), g1 = std::log(std::abs(cur));
    if (std::isfinite(g0) && std::isfinite(g1) && (g0 < 0) != (g1 < 0)) {
      const double wc = bisect(logmag, w[i - 1], w[i]);
      const double arg = std::arg(L(wc));     // (-pi, pi]
      double pm = 180.0 + arg * 180.0 / kPi;  // (0, 360]
      if (pm > 180.0) pm -= 360.0;
      const double phi = std::fmod(kPi + arg, 2 * kPi);  // [0, 2 pi): the phase lag that reaches -1
      m.all_phase.push_back({wc, pm});
      m.all_delay.push_back({wc, phi / wc});
    }
    if ((prev.imag() < 0) != (cur.imag() < 0) && (prev.real() < 0 || cur.real() < 0)) {
      const double wp = bisect(imag, w[i - 1], w[i]);
      const cplx v = L(wp);
      // A sign change of Im L through a pole (|L| -> inf) or on the positive real axis is no phase crossover.
      if (v.real() < 0 && std::abs(v.imag()) <= 1e-6 * std::abs(v)) m.all_gain.push_back({wp, 1.0 / std::abs(v)});
    }
    prev = cur;
  }
  if (nyquist_end) {
    const cplx v = L(w.back());  // L(-1): real for real coefficients
    if (v.real() < 0 && std::abs(v.imag()) <= 1e-9 * std::abs(v) &&
        (m.all_gain.empty() || m.all_gain.back().w < w.back() * (1 - 1e-12)))
      m.all_gain.push_back({w.back(), -1.0 / v.real()});
  }
  for (const auto& c : m.all_gain)
    if (!m.gain || c.margin < m.gain->margin) m.gain = c;
  for (const auto& c : m.all_phase)
    if (!m.phase || std::abs(c.margin) < std::abs(m.phase->margin)) m.phase = c;
  for (const auto& c : m.all_delay)
    if (!m.delay || c.margin < m.delay->margin) m.delay = c;
  return m;
}

// Log grid of `per_decade` points per decade on [lo, hi], subdivided where the dead time turns the phase by
// more than 0.2 rad between points; at most max_points (the top is lowered to fit).
std::vector<double> grid(double lo, double hi, double dead_time, int per_decade = 400,
                         std::size_t max_points = 3000000) {
  const int n = std::max(2, static_cast<int>(std::ceil(std::log10(hi / lo) * per_decade)) + 1);
  std::vector<double> w;
  w.reserve(static_cast<std::size_t>(n));
  double last = lo;
  w.push_back(lo);
  for (int i = 1; i < n; ++i) {
    const double x = lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1));
    const int sub = dead_time > 0 ? static_cast<int>(std::ceil((x - last) * dead_time / 0.2)) : 1;
    for (int j = 1; j <= sub; ++j) w.push_back(last + (x - last) * j / sub);
    last = x;
    if (w.size() >= max_points) break;
  }
  return w;
}

void validate(const TransferFunction& L, double dead_time) {
  if (L.num.is_zero() || L.den.is_zero()) throw InputError("loop transfer function must not be zero");
  if (!L.proper())
    throw InputError(
        fmt::format("loop transfer function must be proper (deg num {} > deg den {})", L.num.degree(), L.den.degree()));
  if (!std::isfinite(dead_time) || dead_time < 0)
    throw InputError(fmt::format("dead time must be >= 0, got {}", dead_time));
}

}  // namespace

std::function<cplx(double)> continuous_response(const TransferFunction& L, double dead_time) {
  return [L, dead_time](double w) {
    const cplx s(0.0, w);
    return L(s) * std::exp(-s * dead_time);
  };
}

std::function<cplx(double)> sampled_response(const discretize::DiscreteTf& L) {
  return [L](double w) { return L(std::polar(1.0, w * L.T)); };
}

Margins continuous_margins(const TransferFunction& L, double dead_time) {
  validate(L, dead_time);
  double rmin = std::numeric_limits<double>::infinity(), rmax = 0.0;
  for (const auto& p : {L.num, L.den})
    for (auto r : p.roots()) {
      const double a = std::abs(r);
      if (a > 1e-12) {
        rmin = std::min(rmin, a);
        rmax = std::max(rmax, a);
      }
    }
  double lo = 1e-3, hi = 1e3;
  if (rmax > 0) {
    lo = std::min(lo, 1e-3 * rmin);
    hi = std::max(hi, 1e3 * rmax);
  }
  auto f = continuous_response(L, dead_time);
  while (std::abs(f(hi)) > 1e-3 && hi < 1e12) hi *= 10;
  return margins_on(f, grid(lo, hi, dead_time), false);
}

Margins sampled_margins(const discretize::DiscreteTf& L) {
  if (!std::isfinite(L.T) || !(L.T > 0)) throw InputError(fmt::format("sample time T must be > 0, got {}", L.T));
  if (L.den.empty() || L.den[0] == 0.0) throw InputError("sampled loop: den[0] (the z^0 coefficient) must not be 0");
  const double nyq = kPi / L.T;
  return margins_on(sampled_response(L), grid(1e-6 * nyq, nyq, 0.0), true);
}

TransferFunction pi_loop(const TransferFunction& plant, double kp, double ki) {
  TransferFunction L;
  L.num = Poly(conv({ki, kp}, plant.num.c));
  L.den = Poly(conv({0.0, 1.0}, plant.den.c));
  return L;
}

discretize::DiscreteTf sampled_pi_loop(const discretize::DiscreteTf& g, double kp, double ki) {
  discretize::DiscreteTf L = g;
  L.num = conv({kp, ki - kp}, g.num);
  L.den = conv({1.0, -1.0}, g.den);
  return L;
}

std::vector<double> logspace(double lo, double hi, int n) {
  std::vector<double> w;
  for (int i = 0; i < n; ++i) w.push_back(lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1)));
  return w;
}

Bode bode(const std::function<cplx(double)>& response, const std::vector<double>& w) {
  Bode b;
  b.w = w;
  double last = 0.0, offset = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    const cplx v = response(w[i]);
    const double a = std::arg(v);
    if (i > 0) {
      while (a + offset - last > kPi) offset -= 2 * kPi;
      while (a + offset - last < -kPi) offset += 2 * kPi;
    }
    last = a + offset;
    b.mag_db.push_back(20 * std::log10(std::abs(v)));
    b.phase_deg.push_back(last * 180 / kPi);
  }
  return b;
}

}  // namespace wncs::freq
