#include "wncs/tds/crossing.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "wncs/core/error.hpp"

namespace wncs::tds {

namespace {

constexpr double two_pi = 2.0 * std::numbers::pi;

Eigen::VectorXcd eig_on_circle(const Dde& d, double theta) {
  Eigen::MatrixXcd M = d.A0.cast<cplx>() + std::exp(cplx(0, -theta)) * d.A[0].cast<cplx>();
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(M, false);
  return es.eigenvalues();
}

int count_right(const Eigen::VectorXcd& ev) {
  int c = 0;
  for (const auto& e : ev)
    if (e.real() > 0) ++c;
  return c;
}

/// Re ds/dtau at the root s = i omega of delay tau: - w^H Delta_tau v / w^H Delta_s v.
double crossing_speed(const Dde& d, cplx s) {
  const Eigen::MatrixXcd M = characteristic_matrix(d, s);
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto n = M.rows();
  const Eigen::VectorXcd v = svd.matrixV().col(n - 1), w = svd.matrixU().col(n - 1);
  Eigen::MatrixXcd Dtau = Eigen::MatrixXcd::Zero(n, n);
  for (std::size_t k = 0; k < d.A.size(); ++k) Dtau += s * std::exp(-s * d.delays[k]) * d.A[k].cast<cplx>();
  const cplx num = w.dot(Dtau * v), den = w.dot(characteristic_matrix_ds(d, s) * v);
  return (-num / den).real();
}

double rightmost_re(const Dde& d, const RootsOptions& ro) {
  RootsOptions o = ro;
  o.count = 1;
  RootsResult r = rightmost_roots(d, o);
  // A sign judged from roots that are not all there would be a quiet wrong answer: say why instead.
  if (!r.converged || r.roots.empty())
    throw InputError(fmt::format("the rightmost root at delays {} could not be verified: {}", fmt::join(d.delays, ", "),
                                 r.message.empty() ? "no root found" : r.message));
  return r.roots.front().s.real();
}

void single_delay(const Dde& d, const CriticalOptions& opt, CriticalResult& res) {
  res.method = "exact crossing conditions";
  const int G = opt.theta_grid;
  std::vector<int> counts(static_cast<std::size_t>(G) + 1);
  for (int i = 0; i <= G; ++i) counts[static_cast<std::size_t>(i)] = count_right(eig_on_circle(d, two_pi * i / G));
  for (int i = 0; i < G; ++i) {
    if (counts[static_cast<std::size_t>(i)] == counts[static_cast<std::size_t>(i) + 1]) continue;
    double a = two_pi * i / G, b = two_pi * (i + 1) / G;
    const int ca = counts[static_cast<std::size_t>(i)];
    for (int it = 0; it < 80 && b - a > 1e-15; ++it) {
      const double m = 0.5 * (a + b);
      (count_right(eig_on_circle(d, m)) == ca ? a : b) = m;
    }
    const double theta = 0.5 * (a + b);
    const Eigen::VectorXcd ev = eig_on_circle(d, theta);
    Eigen::Index best = 0;
    for (Eigen::Index j = 1; j < ev.size(); ++j)
      if (std::abs(ev[j].real()) < std::abs(ev[best].real())) best = j;
    const double omega = ev[best].imag();
    if (!(omega > 1e-12)) continue;  // omega < 0 is the mirror of the crossing at 2 pi - theta; 0 is not a crossing
    res.omegas.push_back(omega);
    int listed = 0;
    for (long k = 0;; ++k) {
      const double tau_dde = (theta + two_pi * k) / omega;
      const double tau = tau_dde - opt.offset;
      if (tau > opt.max_tau) break;
      if (tau < 0) continue;
      if (listed++ >= opt.max_crossings) {  // every frequency lists at most the bound; cut after sorting
        res.truncated = true;
        break;
      }
      const Dde dk = d.with_delay(tau_dde);
      Crossing c;
      c.tau = tau;
      c.omega = omega;
      c.re_dsdtau = crossing_speed(dk, cplx(0, omega));
      c.destabilizing = c.re_dsdtau > 0;
      c.residual = root_residual(dk, cplx(0, omega));
      res.crossings.push_back(c);
    }
  }
  std::sort(res.omegas.begin(), res.omegas.end());
  std::sort(res.crossings.begin(), res.crossings.end(),
            [](const Crossing& x, const Crossing& y) { return x.tau != y.tau ? x.tau < y.tau : x.omega < y.omega; });
  if (res.crossings.size() > static_cast<std::size_t>(opt.max_crossings)) {
    res.crossings.resize(static_cast<std::size_t>(opt.max_crossings));
    res.truncated = true;
  }
}

void several_delays(const Dde& d, const CriticalOptions& opt, CriticalResult& res) {
  res.method = "sweep + bisection";
  const double tmax0 = d.max_delay();
  if (!(tmax0 > 0)) return;
  auto scaled = [&](double alpha) {
    Dde s = d;
    for (double& t : s.delays) t *= alpha;
    return s;
  };
  const double amax = opt.max_tau / tmax0;
  const int M = opt.sweep_grid;
  double a_prev = 0, f_prev = rightmost_re(d.with_delay(0.0), opt.roots);
  for (int i = 1; i <= M; ++i) {
    const double a = amax * i / M;
    const double f = rightmost_re(scaled(a), opt.roots);
    if ((f_prev < 0) != (f < 0)) {
      double lo = a_prev, hi = a, flo = f_prev;
      for (int it = 0; it < 60 && hi - lo > 1e-14 * (1 + hi); ++it) {
        const double m = 0.5 * (lo + hi);
        const double fm = rightmost_re(scaled(m), opt.roots);
        if ((fm < 0) == (flo < 0))
          lo = m, flo = fm;
        else
          hi = m;
      }
      const double am = 0.5 * (lo + hi);
      RootsOptions o = opt.roots;
      o.count = 1;
      const Dde dm = scaled(am);
      RootsResult r = rightmost_roots(dm, o);
      Crossing c;
      c.tau = am * tmax0;
      c.omega = r.roots.empty() ? 0.0 : std::abs(r.roots.front().s.imag());
      c.destabilizing = f_prev < 0;
      c.re_dsdtau = (f - f_prev) / ((a - a_prev) * tmax0);
      c.residual = root_residual(dm, cplx(0, c.omega));
      res.crossings.push_back(c);
    }
    a_prev = a;
    f_prev = f;
  }
}

}  // namespace

CriticalResult critical_delay(const Dde& d, const CriticalOptions& opt) {
  validate(d);
  if (d.dim() > kMaxCrossingStates)
    throw InputError(
        fmt::format("the crossing scan solves an n x n eigenproblem at each of thousands of points: at "
                    "most {} states (this DDE has {}); analyze roots --tau handles up to {}",
                    kMaxCrossingStates, d.dim(), kMaxDdeStates));
  if (!(opt.max_tau > 0) || !std::isfinite(opt.max_tau))
    throw InputError(fmt::format("max-tau must be finite and > 0, got {}", opt.max_tau));
  if (!(opt.offset >= 0) || !std::isfinite(opt.offset))
    throw InputError(fmt::format("the delay offset (dead time) must be finite and >= 0, got {}", opt.offset));
  if (opt.theta_grid < 64) throw InputError(fmt::format("theta_grid must be >= 64, got {}", opt.theta_grid));
  if (opt.sweep_grid < 8) throw InputError(fmt::format("sweep_grid must be >= 8, got {}", opt.sweep_grid));
  if (opt.max_crossings < 1) throw InputError(fmt::format("max_crossings must be >= 1, got {}", opt.max_crossings));
  CriticalResult res;
  const Dde start = d.delays.size() == 1 ? d.with_delay(opt.offset) : d.with_delay(0.0);
  res.rightmost_at_zero = rightmost_re(start, opt.roots);
  res.stable_at_zero = res.rightmost_at_zero < 0;
  if (d.delays.size() == 1)
    single_delay(d, opt, res);
  else
    several_delays(d, opt, res);
  if (!res.stable_at_zero) {
    res.tau_crit = 0.0;
    res.omega = 0.0;
  } else {
    for (const auto& c : res.crossings)
      if (c.destabilizing) {
        res.tau_crit = c.tau;
        res.omega = c.omega;
        break;
      }
  }
  return res;
}

double time_scale(const Dde& d, double floor) {
  validate(d);
  Eigen::MatrixXd M = d.A0;
  for (const auto& a : d.A) M += a;
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
  const double scale = 1.0 + M.cwiseAbs().maxCoeff();
  double slow = 0.0;  // the smallest non-zero |lambda|
  for (const auto& e : ev)
    if (std::abs(e) > 1e-12 * scale && (slow == 0.0 || std::abs(e) < slow)) slow = std::abs(e);
  return std::max(slow > 0 ? 1.0 / slow : 1.0, floor);
}

CriticalResult critical_delay_auto(const Dde& d, CriticalOptions opt, AutoWindow& w) {
  w = {};
  w.time_scale = time_scale(d, opt.offset);
  w.max_tau = std::min(kAutoWindowScales * w.time_scale, kMaxAutoTau);
  opt.max_tau = w.max_tau;
  CriticalResult r = critical_delay(d, opt);
  if (d.delays.size() != 1 || !r.stable_at_zero || r.tau_crit || r.omegas.empty()) return r;
  const double reach = 2.0 * std::numbers::pi / r.omegas.front() * (1.0 + 1e-9);
  if (reach <= w.max_tau) return r;
  w.to_first_crossing = true;
  w.capped = reach > kMaxAutoTau;
  w.max_tau = std::min(reach, kMaxAutoTau);
  opt.max_tau = w.max_tau;
  return critical_delay(d, opt);
}

}  // namespace wncs::tds
