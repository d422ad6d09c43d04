// lib/tds: roots checked against independent computations (Lambert W closed form, the exact crossing of
// DDE (16) from |P(i w)| = |Q(i w)|, residuals computed here from the quasi-polynomial, the argument principle
// and Newton from a grid), convergence in the order, dense vs sparse, sweeps, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <numbers>
#include <random>
#include <sstream>
#include <vector>

#include "wncs/core/error.hpp"
#include "wncs/tds/crossing.hpp"
#include "wncs/tds/dde.hpp"
#include "wncs/tds/roots.hpp"

using namespace wncs;
using namespace wncs::tds;

namespace {

constexpr double pi = std::numbers::pi;

/// Lambert W, branch k (w e^w = z), by Newton on the branch equation w + Log w = Log z + 2 pi i k, which picks
/// the branch unambiguously for z off the segment [-1/e, 0] (the tests keep z < -1/e or z > 0).
cplx lambert_w(cplx z, int k) {
  const cplx L = std::log(z) + cplx(0, 2 * pi * k);
  cplx w = L - std::log(L);
  if (k == 0 && std::abs(z) < 0.25) w = z;
  if (k == 0 && std::abs(z + std::exp(-1.0)) < 0.3) {  // near the branch point: W = -1 + p - p^2/3, p = sqrt(2(ez+1))
    const cplx p = std::sqrt(2.0 * (std::exp(1.0) * z + 1.0));
    w = -1.0 + p - p * p / 3.0;
  }
  for (int it = 0; it < 100; ++it) {
    const cplx step = (w + std::log(w) - L) / (1.0 + 1.0 / w);
    w -= step;
    if (std::abs(step) < 1e-15 * (1 + std::abs(w))) break;
  }
  return w;
}

/// Roots of s = a + b e^{-s tau} from the branches -K..K: s = a + W_k(b tau e^{-a tau}) / tau.
std::vector<cplx> lambert_roots(double a, double b, double tau, int K) {
  std::vector<cplx> r;
  for (int k = -K; k <= K; ++k) {
    const cplx z = b * tau * std::exp(-a * tau);
    const cplx w = lambert_w(z, k);
    EXPECT_LT(std::abs(w * std::exp(w) - z), 1e-12 * (1 + std::abs(z))) << "Lambert W branch " << k;
    r.push_back(a + w / tau);
  }
  std::sort(r.begin(), r.end(),
            [](cplx x, cplx y) { return x.real() != y.real() ? x.real() > y.real() : x.imag() > y.imag(); });
  return r;
}

Dde scalar(double a, double b, double tau) {
  Dde d;
  d.A0 = Eigen::MatrixXd::Constant(1, 1, a);
  d.A = {Eigen::MatrixXd::Constant(1, 1, b)};
  d.delays = {tau};
  return d;
}

bool has_root(const std::vector<cplx>& set, cplx s, double tol) {
  for (cplx x : set)
    if (std::abs(x - s) <= tol * (1 + std::abs(s))) return true;
  return false;
}

CriticalOptions crit(double max_tau, int sweep_grid = 200) {
  CriticalOptions o;
  o.max_tau = max_tau;
  o.sweep_grid = sweep_grid;
  return o;
}
SweepOptions threads(int n) {
  SweepOptions o;
  o.threads = n;
  return o;
}
RootsOptions count(int k) {
  RootsOptions o;
  o.count = k;
  return o;
}

/// DDE (16) exactly as the paper prints it (Ki read per second): the named reproduction.
DdeSpec paper() { return dde_from_config(Config::builtin_default(), 0.2, wncs::PiModel::dde16_as_printed); }

/// The exact crossing of P(s) + Q(s) e^{-s tau} for the paper's loop, computed here independently:
/// |P(i w)|^2 = |Q(i w)|^2 is a quadratic in w^2; then w tau = arg(-P/Q) mod 2 pi.
struct Exact {
  double omega, tau;
};
Exact paper_exact_crossing() {
  const double a = 3.888, kq1 = 1.69 * 4.159, kq0 = 0.1488 * 4.159;  // P = s^2 + a s, Q = kq1 s + kq0
  // w^4 + (a^2 - kq1^2) w^2 - kq0^2 = 0
  const double B = a * a - kq1 * kq1, C = -kq0 * kq0;
  const double w2 = (-B + std::sqrt(B * B - 4 * C)) / 2;
  const double w = std::sqrt(w2);
  const cplx s(0, w);
  const cplx P = s * s + a * s, Q = kq1 * s + kq0;
  double phase = std::arg(-P / Q);  // e^{-i w tau} = -P/Q
  double theta = -phase;            // w tau = -arg(-P/Q) mod 2 pi
  while (theta < 0) theta += 2 * pi;
  return {w, theta / w};
}

}  // namespace

TEST(Dde_LoopDde, CharacteristicMatrixIsTheQuasiPolynomialOfEq15) {
  // A second-order plant with other gains: det Delta(s) = (s den + (Kp s + Ki) num e^{-s tau}) / lead.
  System sys;
  sys.plant.tf.num = Poly{2.0, 0.5};
  sys.plant.tf.den = Poly{3.0, 4.0, 2.0};
  sys.pi.kp = 0.7;
  sys.pi.ki = 0.2;
  sys.T = 0.05;
  const double tau = 0.37;
  // As printed (eq. (15)): Ki is the coefficient of 1/s; as built (the default): Ki/T, eq. (3) sums per period.
  for (const auto [model, ki_c] :
       {std::pair{wncs::PiModel::dde16_as_printed, 0.2}, std::pair{wncs::PiModel::as_built, 4.0}}) {
    const Dde d = model == wncs::PiModel::as_built ? loop_dde(sys, tau) : loop_dde(sys, tau, model);
    ASSERT_EQ(d.dim(), 3);
    const Poly P = Poly{0.0, 1.0} * sys.plant.tf.den, Q = Poly{ki_c, 0.7} * sys.plant.tf.num;
    for (cplx s : {cplx(0.3, 1.1), cplx(-2.0, 5.0), cplx(1.0, -0.4)}) {
      const cplx want = (P(s) + Q(s) * std::exp(-s * tau)) / P.lead();
      EXPECT_LT(std::abs(characteristic_matrix(d, s).determinant() - want), 1e-12 * std::abs(want));
    }
  }
}

TEST(Critical_Auto, WindowFromTheSystemReachesTheFirstCrossing) {
  // First order b/(s + a) with PI Kp + kc/s: |P| = |Q| at w^2 = (-B + sqrt(B^2 + 4 b^2 kc^2))/2, B = a^2 - b^2 Kp^2
  // (closed form), tau = (-arg(-P/Q) mod 2 pi)/w. A slow plant (a = 0.001, time scale ~1/0.0016 s at zero delay)
  // and a tiny crossing frequency: the window widens to 2 pi / w_min and finds it.
  System sys;
  sys.plant.tf.num = Poly{0.002};
  sys.plant.tf.den = Poly{0.001, 1.0};
  sys.pi.kp = 3.0;
  sys.pi.ki = 0.0005;
  sys.T = 1.0;
  const double a = 0.001, b = 0.002, kp = 3.0, kc = 0.0005;
  const double B = a * a - b * b * kp * kp, w = std::sqrt((-B + std::sqrt(B * B + 4 * b * b * kc * kc)) / 2);
  const cplx s(0, w), P = s * s + a * s, Q = b * (kp * s + kc);
  double th = -std::arg(-P / Q);
  while (th < 0) th += 2 * pi;
  AutoWindow win;
  const CriticalResult r = critical_delay_auto(loop_dde(sys, 0.0), {}, win);
  ASSERT_TRUE(r.tau_crit.has_value());
  EXPECT_NEAR(*r.tau_crit, th / w, 1e-8 * th / w);
  EXPECT_GE(win.max_tau, *r.tau_crit);
  EXPECT_FALSE(win.capped);
  // x' = -2 x + x(t - tau): |s + 2| > 1 on the whole axis, no crossing frequency: stable for every delay.
  const CriticalResult n = critical_delay_auto(scalar(-2.0, 1.0, 0.2), {}, win);
  EXPECT_TRUE(n.stable_at_zero);
  EXPECT_FALSE(n.tau_crit.has_value());
  EXPECT_TRUE(n.omegas.empty());
}

TEST(Dde_LoopDde, PaperSystemGivesDde16) {
  const Dde d = paper().at(0.1);
  EXPECT_NEAR(d.A0(1, 1), -3.888, 1e-15);
  EXPECT_NEAR(d.A[0](1, 1), -1.69 * 4.159, 1e-12);    // 7.0287 in eq. (15)
  EXPECT_NEAR(d.A[0](1, 0), -0.1488 * 4.159, 1e-12);  // 0.6188 in eq. (15)
  EXPECT_TRUE(paper().is_paper);
}

TEST(Dde_LoopDde, RejectsNeutralLoop) {
  System sys;
  sys.plant.tf.num = Poly{1.0, 1.0};  // biproper plant with Kp != 0: deg Q = 2 = deg P -> neutral
  sys.plant.tf.den = Poly{1.0, 1.0};
  EXPECT_THROW(loop_dde(sys, 0.1), InputError);
}

TEST(Dde_Validate, RejectsBadShapesAndDelays) {
  Dde d = scalar(-1, 0.5, 0.2);
  d.delays = {-0.1};
  EXPECT_THROW(validate(d), InputError);
  d.delays = {std::nan("")};
  EXPECT_THROW(validate(d), InputError);
  d = scalar(-1, 0.5, 0.2);
  d.A = {Eigen::MatrixXd::Zero(2, 2)};
  EXPECT_THROW(validate(d), InputError);
  d = scalar(-1, 0.5, 0.2);
  d.A0(0, 0) = INFINITY;
  EXPECT_THROW(validate(d), InputError);
  d = scalar(-1, 0.5, 0.2);
  d.delays = {0.1, 0.2};
  EXPECT_THROW(validate(d), InputError);
  EXPECT_THROW(rightmost_roots(scalar(-1, 0.5, 0.2), count(0)), InputError);
}

TEST(Roots_Scalar, MatchLambertWClosedFormOnSeveralBranches) {
  struct Case {
    double a, b, tau;
  };
  for (const Case c : {Case{-1.0, -2.0, 1.0}, Case{0.5, -1.5, 0.7}, Case{-0.3, 0.8, 2.0}, Case{-2.0, -5.0, 0.2}}) {
    const std::vector<cplx> exact = lambert_roots(c.a, c.b, c.tau, 12);
    for (std::size_t i = 1; i < exact.size(); ++i) ASSERT_GT(std::abs(exact[i] - exact[i - 1]), 1e-6);  // distinct
    RootsOptions opt;
    opt.count = 9;
    const RootsResult r = rightmost_roots(scalar(c.a, c.b, c.tau), opt);
    ASSERT_TRUE(r.converged) << r.message;
    ASSERT_GE(r.roots.size(), 9u);
    for (std::size_t i = 0; i < r.roots.size(); ++i) {
      // the i-th rightmost root is the i-th rightmost of the Lambert branches
      EXPECT_LT(std::abs(r.roots[i].s - exact[i]), 1e-10 * (1 + std::abs(exact[i])))
          << "a=" << c.a << " b=" << c.b << " tau=" << c.tau << " root " << i << " " << r.roots[i].s << " vs "
          << exact[i];
    }
  }
}

TEST(Roots_Paper, EveryRootSatisfiesTheQuasiPolynomial) {
  for (double tau : {0.0, 0.05, 0.2, 0.36573, 0.6, 1.5}) {
    const RootsResult r = rightmost_roots(paper().at(tau));
    ASSERT_TRUE(r.converged) << "tau=" << tau << ": " << r.message;
    ASSERT_GE(r.roots.size(), tau == 0.0 ? 2u : 4u);
    for (const auto& x : r.roots) {
      const cplx s = x.s;
      const cplx P = s * s + 3.888 * s, Qe = (1.69 * 4.159 * s + 0.1488 * 4.159) * std::exp(-s * tau);
      EXPECT_LT(std::abs(P + Qe) / (std::abs(P) + std::abs(Qe)), 1e-12) << "tau=" << tau << " s=" << s;
      EXPECT_LT(x.residual, 1e-12);
    }
    for (std::size_t i = 1; i < r.roots.size(); ++i) EXPECT_GE(r.roots[i - 1].s.real(), r.roots[i].s.real());
    for (const auto& x : r.roots)  // conjugates both listed
      if (x.s.imag() != 0.0) {
        bool found = false;
        for (const auto& y : r.roots) found = found || y.s == std::conj(x.s);
        EXPECT_TRUE(found) << x.s;
      }
  }
}

TEST(Critical_Paper, ExactCrossingOfDde16) {
  const Exact e = paper_exact_crossing();
  const CriticalResult c = critical_delay(paper().dde, crit(3.0));
  ASSERT_TRUE(c.tau_crit.has_value());
  EXPECT_TRUE(c.stable_at_zero);
  EXPECT_NEAR(*c.tau_crit, e.tau, 1e-11);
  EXPECT_NEAR(c.omega, e.omega, 1e-10);
  EXPECT_NEAR(*c.tau_crit, 0.36573, 5e-6);  // the value the issue states, checked against the closed form above
  // Every crossing of one frequency: tau_k = tau_0 + 2 pi k / omega, all destabilizing (Re ds/dtau > 0).
  ASSERT_EQ(c.crossings.size(), 3u);
  for (std::size_t k = 0; k < c.crossings.size(); ++k) {
    EXPECT_NEAR(c.crossings[k].tau, e.tau + 2 * pi * static_cast<double>(k) / e.omega, 1e-10);
    EXPECT_TRUE(c.crossings[k].destabilizing);
    EXPECT_LT(c.crossings[k].residual, 1e-13);
  }
  // The roots agree: a root on the axis at t_crit, stable just before, unstable just after.
  const RootsResult at = rightmost_roots(paper().at(*c.tau_crit));
  EXPECT_LT(std::abs(at.roots.front().s - cplx(0, e.omega)), 1e-9);
  EXPECT_LT(rightmost_roots(paper().at(*c.tau_crit - 1e-3)).roots.front().s.real(), 0);
  EXPECT_GT(rightmost_roots(paper().at(*c.tau_crit + 1e-3)).roots.front().s.real(), 0);
}

TEST(Critical_Scalar, StabilizingAndDestabilizingCrossings) {
  // x' = a x + b x(t - tau), |b| > |a|: crossing at omega = sqrt(b^2 - a^2); a = -1, b = -2 is stable at tau = 0.
  const double a = -1, b = -2, w = std::sqrt(b * b - a * a);
  const CriticalResult c = critical_delay(scalar(a, b, 1.0), crit(10.0));
  ASSERT_TRUE(c.tau_crit.has_value());
  // i w = a + b e^{-i w tau}  ->  e^{-i w tau} = (i w - a) / b
  double theta = -std::arg(cplx(-a, w) / b);
  while (theta < 0) theta += 2 * pi;
  EXPECT_NEAR(*c.tau_crit, theta / w, 1e-11);
  EXPECT_NEAR(c.omega, w, 1e-11);
  // A delay-independent stable case: |b| < -a has no crossing at all.
  const CriticalResult none = critical_delay(scalar(-2.0, 1.0, 1.0), crit(10.0));
  EXPECT_FALSE(none.tau_crit.has_value());
  EXPECT_TRUE(none.crossings.empty());
  EXPECT_TRUE(none.stable_at_zero);
}

TEST(Roots_Order, CollocationEigenvaluesConvergeWithTheOrder) {
  const Dde d = paper().at(0.3);
  const cplx exact = rightmost_roots(d).roots.front().s;
  double prev = INFINITY;
  for (int N : {2, 3, 4, 5, 6}) {  // spectral convergence: the error falls with every order until round-off
    double best = INFINITY;
    for (cplx e : collocation_eigenvalues(d, N)) best = std::min(best, std::abs(e - exact));
    if (prev > 1e-12) {
      EXPECT_LT(best, prev) << "N=" << N;
    }
    prev = best;
  }
  EXPECT_LT(prev, 1e-8);
  // Any order high enough gives the same refined roots as the automatic search.
  const RootsResult r_auto = rightmost_roots(d);
  for (int N : {10, 20, 40}) {
    RootsOptions o;
    o.order = N;
    const RootsResult r = rightmost_roots(d, o);
    ASSERT_EQ(r.roots.size(), r_auto.roots.size());
    for (std::size_t i = 0; i < r.roots.size(); ++i) EXPECT_LT(std::abs(r.roots[i].s - r_auto.roots[i].s), 1e-11);
  }
}

namespace {
/// x' = A0 x + c x(t - tau) with A0 = tridiag(1, -2, 1) (n x n): decouples into scalar DDEs s = mu_j + c e^{-s tau},
/// mu_j = -2 + 2 cos(j pi / (n + 1)), so every root is a Lambert W root.
Dde chain(int n, double c, double tau) {
  Dde d;
  d.A0 = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    d.A0(i, i) = -2;
    if (i + 1 < n) d.A0(i, i + 1) = d.A0(i + 1, i) = 1;
  }
  d.A = {c * Eigen::MatrixXd::Identity(n, n)};
  d.delays = {tau};
  return d;
}
}  // namespace

TEST(Roots_Paths, DenseAndSparseAgreeAndMatchLambertW) {
  const int n = 6;  // small enough for the sanitizer build; bench/ runs n (N + 1) = 5000
  const double c = -0.8, tau = 0.5;
  const Dde d = chain(n, c, tau);
  std::vector<cplx> exact;
  for (int j = 1; j <= n; ++j)
    for (cplx s : lambert_roots(-2 + 2 * std::cos(j * pi / (n + 1)), c, tau, 3)) exact.push_back(s);
  RootsOptions o;
  o.count = 6;
  o.order = 30;  // n (N + 1) = 186
  o.path = Path::dense;
  const RootsResult dense = rightmost_roots(d, o);
  o.path = Path::sparse;
  const RootsResult sparse = rightmost_roots(d, o);
  EXPECT_EQ(dense.path, Path::dense);
  EXPECT_EQ(sparse.path, Path::sparse);
  ASSERT_EQ(dense.roots.size(), sparse.roots.size());
  ASSERT_GE(dense.roots.size(), 6u);
  for (std::size_t i = 0; i < dense.roots.size(); ++i) {
    EXPECT_LT(std::abs(dense.roots[i].s - sparse.roots[i].s), 1e-10) << i;
    EXPECT_TRUE(has_root(exact, dense.roots[i].s, 1e-10)) << dense.roots[i].s;
  }
  // The automatic choice goes sparse above the threshold and still finds the same roots.
  RootsOptions big;
  big.count = 6;
  big.order = 30;
  big.sparse_threshold = 100;  // n (N + 1) = 186 > 100
  const RootsResult r = rightmost_roots(d, big);
  EXPECT_EQ(r.path, Path::sparse);
  ASSERT_EQ(r.roots.size(), dense.roots.size());
  for (std::size_t i = 0; i < r.roots.size(); ++i) EXPECT_LT(std::abs(r.roots[i].s - dense.roots[i].s), 1e-10);
}

namespace {
/// The 3-state, two-delay example of examples/dde-3state.toml.
Dde three_state() {
  const Config cfg = Config::from_file(std::string(WNCS_SOURCE_DIR) + "/examples/dde-3state.toml");
  const DdeSpec spec = dde_from_config(cfg);
  EXPECT_FALSE(spec.from_loop);
  return spec.dde;
}

/// Zeros of det Delta inside the rectangle [x0, x1] x [y0, y1] by the argument principle (winding number of
/// det Delta along the boundary, in small steps so that the phase increment stays below pi).
int argument_principle(const Dde& d, double x0, double x1, double y0, double y1) {
  const std::vector<cplx> corners{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}, {x0, y0}};
  double total = 0;
  cplx prev = characteristic_matrix(d, corners[0]).determinant();
  for (int e = 0; e < 4; ++e) {
    const int steps = 20000;
    for (int i = 1; i <= steps; ++i) {
      const cplx s = corners[e] + (corners[e + 1] - corners[e]) * (static_cast<double>(i) / steps);
      const cplx f = characteristic_matrix(d, s).determinant();
      total += std::arg(f / prev);
      prev = f;
    }
  }
  return static_cast<int>(std::lround(total / (2 * pi)));
}
}  // namespace

TEST(Roots_ThreeStateTwoDelays, ArgumentPrincipleAndGridNewtonFindTheSameRoots) {
  const Dde d = three_state();
  ASSERT_EQ(d.dim(), 3);
  ASSERT_EQ(d.delays.size(), 2u);
  RootsOptions o;
  o.count = 12;
  const RootsResult r = rightmost_roots(d, o);
  ASSERT_TRUE(r.converged) << r.message;
  for (const auto& x : r.roots) EXPECT_LT(x.residual, 1e-12);
  // All roots right of x0 lie in |s| <= ||A0|| + sum ||A_k|| e^{-x0 tau_k}: a rectangle the contour encloses.
  const double x0 = r.roots.back().s.real() + 0.05 * (1 + std::abs(r.roots.back().s.real()));
  double R = d.A0.norm();
  for (std::size_t k = 0; k < d.A.size(); ++k) R += d.A[k].norm() * std::exp(-x0 * d.delays[k]);
  R += 1;
  std::size_t inside = 0;
  for (const auto& x : r.roots) inside += x.s.real() > x0;
  EXPECT_EQ(argument_principle(d, x0, R, -R, R), static_cast<int>(inside));
  // Newton from a fine grid of starts in the rectangle: every root it finds there is in our list.
  std::vector<cplx> ours;
  for (const auto& x : r.roots) ours.push_back(x.s);
  int found = 0;
  for (int i = 0; i <= 30; ++i)
    for (int j = 0; j <= 30; ++j) {
      const cplx s0(x0 + (R - x0) * i / 30.0, R * j / 30.0);
      const NewtonResult nr = newton_refine(d, s0);
      if (!nr.converged || nr.root.residual > 1e-12 || nr.root.s.real() <= x0 || std::abs(nr.root.s.imag()) > R)
        continue;
      ++found;
      EXPECT_TRUE(has_root(ours, nr.root.s, 1e-9))
          << "grid Newton found " << nr.root.s << " which the spectral method missed";
    }
  EXPECT_GT(found, 0);
}

TEST(Critical_SeveralDelays, BisectionLandsOnTheImaginaryAxis) {
  const Dde d = three_state();
  const CriticalResult c = critical_delay(d, crit(5.0, 40));
  EXPECT_EQ(c.method, "sweep + bisection");
  ASSERT_TRUE(c.stable_at_zero);
  ASSERT_TRUE(c.tau_crit.has_value()) << "the example is chosen to lose stability below 5 s";
  const double alpha = *c.tau_crit / d.max_delay();
  Dde at = d;
  for (double& t : at.delays) t *= alpha;
  const RootsResult r = rightmost_roots(at);
  EXPECT_LT(std::abs(r.roots.front().s.real()), 1e-9);
  EXPECT_LT(root_residual(at, cplx(0, c.omega)), 1e-9);
}

TEST(Sweep_Paper, MatchesPointSolvesKeepsIdentityAndIsDeterministic) {
  std::vector<double> taus;
  for (int i = 0; i <= 100; ++i) taus.push_back(0.001 + i * 0.01);
  const Dde d = paper().at(0.1);
  const SweepResult s2 = sweep_roots(d, taus, threads(2));
  const SweepResult s1 = sweep_roots(d, taus, threads(1));
  ASSERT_TRUE(s2.converged);
  ASSERT_EQ(s2.points.size(), taus.size());
  for (std::size_t i = 0; i < taus.size(); ++i) {
    ASSERT_EQ(s1.points[i].roots.size(), s2.points[i].roots.size());
    for (std::size_t k = 0; k < s1.points[i].roots.size(); ++k) {
      EXPECT_EQ(s1.points[i].roots[k].s, s2.points[i].roots[k].s);
      EXPECT_EQ(s1.points[i].branch[k], s2.points[i].branch[k]);
    }
  }
  for (std::size_t i = 0; i < taus.size(); i += 3) {  // continuation found the same roots as point solves
    const RootsResult r = rightmost_roots(d.with_delay(taus[i]));
    ASSERT_EQ(s2.points[i].roots.size(), r.roots.size()) << "tau=" << taus[i];
    for (std::size_t k = 0; k < r.roots.size(); ++k)
      EXPECT_LT(std::abs(r.roots[k].s - s2.points[i].roots[k].s), 1e-9 * (1 + std::abs(r.roots[k].s)))
          << "tau=" << taus[i];
  }
  // A coarse grid (delay doubling from one point to the next) must not lose roots either.
  const std::vector<double> coarse{0.1, 0.2, 0.3, 0.4, 0.5};
  const SweepResult sc = sweep_roots(d, coarse, threads(1));
  for (std::size_t i = 0; i < coarse.size(); ++i) {
    const RootsResult r = rightmost_roots(d.with_delay(coarse[i]));
    ASSERT_EQ(sc.points[i].roots.size(), r.roots.size());
    for (std::size_t k = 0; k < r.roots.size(); ++k)
      EXPECT_LT(std::abs(r.roots[k].s - sc.points[i].roots[k].s), 1e-9 * (1 + std::abs(r.roots[k].s)))
          << "tau=" << coarse[i];
  }
  // Identity: away from the real-root collision near tau = 0.045 (where roots move like a square root), a branch
  // moves continuously, its conjugate shares its number, and the rightmost pair keeps one number.
  // (Point solves at 101 delays already matched; identity is the only thing the sweep adds.)
  int rightmost_pair = -1;
  for (std::size_t i = 1; i < taus.size(); ++i) {
    const auto& p = s2.points[i];
    const auto& q = s2.points[i - 1];
    for (std::size_t k = 0; k < p.roots.size(); ++k) {
      for (std::size_t j = 0; j < p.roots.size(); ++j)
        if (p.roots[j].s == std::conj(p.roots[k].s)) {
          EXPECT_EQ(p.branch[j], p.branch[k]);
        }
      if (taus[i] < 0.1 || std::abs(p.roots[k].s) > 30) continue;
      for (std::size_t m = 0; m < q.roots.size(); ++m)
        if (p.branch[k] == q.branch[m] && p.roots[k].s.imag() >= 0 && q.roots[m].s.imag() >= 0) {
          EXPECT_LT(std::abs(p.roots[k].s - q.roots[m].s), 3.0) << "tau=" << taus[i];
        }
    }
    if (taus[i] >= 0.1 && p.roots.front().s.imag() != 0) {  // wherever the pair is rightmost: one number
      if (rightmost_pair == -1) rightmost_pair = p.branch.front();
      EXPECT_EQ(p.branch.front(), rightmost_pair) << "tau=" << p.tau;
    }
  }
  // The real parts cross zero where critical_delay says.
  const double tc = *critical_delay(d).tau_crit;
  for (const auto& p : s2.points)
    if (std::abs(p.tau - tc) > 1e-3) {
      EXPECT_EQ(p.roots.front().s.real() > 0, p.tau > tc) << p.tau;
    }
}

// ---- wrong answers that looked right -----------------------------------------------------------------
namespace {
/// x' = -x + y(t - tau), y' = -y: det Delta(s) = (s + 1)^2 for every tau (A1 is nilpotent), so the only root
/// is s = -1, double. Closed form, independent of the method.
Dde double_root(double tau) {
  Dde d;
  d.A0 = -Eigen::MatrixXd::Identity(2, 2);
  Eigen::MatrixXd A1 = Eigen::MatrixXd::Zero(2, 2);
  A1(0, 1) = 1;
  d.A = {A1};
  d.delays = {tau};
  return d;
}
}  // namespace

TEST(Roots_Residual, NeverPassesThroughOverflowOrUnderflow) {
  const Dde d = double_root(20);
  // -36 + 48j was reported with residual 0: e^{-Re(s) tau} = e^{720} overflowed the scale. It is no root
  // (det = (s+1)^2 = 3.5e3 there); the residual must not read as a pass.
  const cplx fake(-36.0554790806, 47.7293887653);
  EXPECT_FALSE(root_residual(d, fake) <= 1e-9) << root_residual(d, fake);
  const NewtonResult nr = newton_refine(d, fake);
  if (nr.converged) {
    EXPECT_LT(std::abs(nr.root.s + 1.0), 1e-4) << nr.root.s;  // only the true root may be accepted
  }
  // A root at a large exponent that is representable: s = -1 at tau = 100 (e^{100}): residual stays tiny.
  EXPECT_LT(root_residual(double_root(100), cplx(-1, 0)), 1e-15);
  // Non-finite input is never a pass.
  EXPECT_FALSE(root_residual(d, cplx(NAN, 0)) <= 1.0);
  EXPECT_FALSE(newton_refine(d, cplx(INFINITY, 1)).converged);
}

TEST(Roots_DoubleRoot, FoundWithMultiplicityAtEveryDelayAndNoSpuriousRoot) {
  for (double tau : {0.5, 8.0, 10.0, 20.0, 40.0, 100.0}) {
    RootsOptions o;
    o.count = 2;
    const RootsResult r = rightmost_roots(double_root(tau), o);
    ASSERT_TRUE(r.converged) << "tau=" << tau << ": " << r.message;
    ASSERT_EQ(r.roots.size(), 1u) << "tau=" << tau;
    EXPECT_EQ(r.roots[0].multiplicity, 2) << "tau=" << tau;
    EXPECT_LT(std::abs(r.roots[0].s + 1.0), 1e-6) << "tau=" << tau << " " << r.roots[0].s;
    // Asking for more roots than exist: the same single double root, reported as all there is.
    const RootsResult r4 = rightmost_roots(double_root(tau), count(4));
    ASSERT_TRUE(r4.converged) << "tau=" << tau << ": " << r4.message;
    EXPECT_TRUE(r4.exhausted);
    ASSERT_EQ(r4.roots.size(), 1u);
    EXPECT_EQ(r4.roots[0].multiplicity, 2);
  }
  // Fixed high orders at long delays returned -36 +- 48j: now only -1 (double) passes, and the short list is
  // reported as not converged (a fixed order cannot prove there are no more roots).
  for (auto [N, tau] : {std::pair{200, 20.0}, std::pair{150, 40.0}}) {
    RootsOptions o = count(4);
    o.order = N;
    const RootsResult r = rightmost_roots(double_root(tau), o);
    EXPECT_FALSE(r.converged);
    for (const auto& x : r.roots) EXPECT_LT(std::abs(x.s + 1.0), 1e-6) << "N=" << N << " " << x.s;
  }
}

TEST(Roots_Multiplicity, ArgumentPrincipleCountsTheDoubleRoot) {
  EXPECT_EQ(count_roots_in_circle(double_root(5), cplx(-1, 0), 0.1), 2);
  EXPECT_EQ(count_roots_in_circle(double_root(5), cplx(-3, 0), 0.5), 0);
}

TEST(Roots_Verdicts, StableMarginalUnstableWithTheTolerance) {
  // x' = 0 x(t - 1): det Delta = s, the single root 0 (simple): marginally stable, not "UNSTABLE".
  const RootsResult z = rightmost_roots(scalar(0.0, 0.0, 1.0), count(4));
  ASSERT_TRUE(z.converged) << z.message;
  ASSERT_EQ(z.roots.size(), 1u);
  EXPECT_EQ(z.roots[0].s, cplx(0, 0));
  EXPECT_TRUE(z.exhausted);
  const Stability st = classify(z.roots, 1e-9);
  EXPECT_EQ(st.verdict, Verdict::marginal);
  EXPECT_EQ(st.tolerance, 1e-9);
  // s = a + b e^{-s tau} with a = -b: s = 0 is a root (simple since 1 + b tau != 0); Lambert W gives the rest.
  EXPECT_EQ(classify(rightmost_roots(scalar(-1.0, 1.0, 0.5)).roots).verdict, Verdict::marginal);
  EXPECT_EQ(classify(rightmost_roots(scalar(-1.0, -2.0, 1.0)).roots).verdict,
            lambert_roots(-1.0, -2.0, 1.0, 3).front().real() < 0 ? Verdict::stable : Verdict::unstable);
  EXPECT_EQ(classify(rightmost_roots(scalar(0.5, -0.2, 1.0)).roots).verdict, Verdict::unstable);
  // A double root on the axis is not marginal.
  std::vector<Root> dbl{Root{cplx(0, 0), 0.0, 1, 2}};
  EXPECT_EQ(classify(dbl).verdict, Verdict::unstable);
}

TEST(Roots_Convergence, NoFalseAlarmOnRightAnswers) {
  for (double tau : {1.0, 4.0, 8.0}) {
    const RootsResult r = rightmost_roots(double_root(tau), count(4));
    EXPECT_TRUE(r.converged) << "tau=" << tau << ": " << r.message;
  }
  // A near-double root: A0 = [[-1, 1], [0, -1 - 1e-6]] with the nilpotent A1 above: det = (s + 1)(s + 1 + 1e-6).
  Dde d = double_root(2.0);
  d.A0(1, 1) = -1 - 1e-6;
  d.A0(0, 1) = 1;
  const RootsResult r = rightmost_roots(d, count(2));
  ASSERT_TRUE(r.converged) << r.message;
  int total = 0;
  for (const auto& x : r.roots) {
    total += x.multiplicity;
    EXPECT_LT(std::abs(x.s + 1.0), 1e-5) << x.s;
  }
  EXPECT_EQ(total, 2);
}

TEST(Roots_Bounds, HugeDelayIsRefusedNotAnsweredWrongly) {
  // At tau = 1e14 the paper's loop has ~1e13 roots just right of the axis (Re s tau ~ 27); the collocation
  // returned genuine roots that were not the rightmost. Exit with the reason instead.
  const RootsResult r = rightmost_roots(paper().at(1e14));
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("exceeds the bound"), std::string::npos) << r.message;
  // Many roots: whatever is returned is a root to 1e-12 (no residual-0 non-roots).
  const RootsResult many = rightmost_roots(paper().at(0.3), count(60));
  for (const auto& x : many.roots) {
    const cplx s = x.s;
    const cplx P = s * s + 3.888 * s, Qe = (1.69 * 4.159 * s + 0.1488 * 4.159) * std::exp(-s * 0.3);
    EXPECT_LT(std::abs(P + Qe) / (std::abs(P) + std::abs(Qe)), 1e-12) << s;
  }
}

// ---- randomized check against Newton from a grid and the argument principle -------------------
namespace {
/// Zeros of det Delta in the rectangle [x0, x1] x [y0, y1]: the winding number of det Delta (as e^{-L} Delta:
/// the argument is unchanged, nothing overflows), with adaptive steps so that the phase moves < pi/4 a step.
int rect_count(const Dde& d, double x0, double x1, double y0, double y1) {
  auto argdet = [&](cplx s) { return std::arg(characteristic_matrix(d, s).determinant()); };
  const std::vector<cplx> c{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}, {x0, y0}};
  double total = 0;
  for (int e = 0; e < 4; ++e) {
    cplx a = c[e];
    double pa = argdet(a);
    const cplx dir = c[e + 1] - c[e];
    // Steps short enough that e^{-s tau_k} turns by < 0.3 rad: the phase check below cannot alias.
    const double hmax = 0.3 / (std::max(d.max_delay(), 1e-3) * std::abs(dir));
    double t = 0, h = std::min(1.0 / 64, hmax);
    while (t < 1.0) {
      h = std::min(h, 1.0 - t);
      const double pb = argdet(c[e] + dir * (t + h));
      const double dphi = std::remainder(pb - pa, 2 * pi);
      if (std::abs(dphi) > pi / 4 && h * std::abs(dir) > 1e-12) {
        h /= 2;
        continue;
      }
      total += dphi;
      pa = pb;
      t += h;
      h = std::min(1.5 * h, hmax);
    }
  }
  return static_cast<int>(std::lround(total / (2 * pi)));
}
}  // namespace

// Seeded (WNCS_SEED overrides the seed, to explore more systems by hand).
TEST(Roots_Randomized, RootsMatchGridNewtonAndTheArgumentPrinciple) {
  std::mt19937 rng(std::getenv("WNCS_SEED") ? std::atoi(std::getenv("WNCS_SEED")) : 20261215);
  std::uniform_real_distribution<double> u(-1, 1), pos(0, 1);
  int systems = 0;
  for (int trial = 0; trial < 8; ++trial) {
    const int n = 2 + trial % 2;
    Dde d;
    // A0 = Q (diag(lambda) + T) Q^T, Q orthogonal, T strictly upper (non-normal, small skew part): one stiff
    // eigenvalue (down to -1e3) in half of the trials.
    Eigen::MatrixXd G(n, n), T = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) G(i, j) = u(rng), T(i, j) = j > i ? 0.5 * u(rng) : 0.0;
    const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(G).householderQ();
    for (int i = 0; i < n; ++i) T(i, i) = -0.2 - 2.0 * pos(rng);
    if (trial % 2 == 1) T(n - 1, n - 1) = -1e3 * (0.5 + 0.5 * pos(rng));
    d.A0 = Q * T * Q.transpose();
    const int ndel = 1 + trial % 3;
    for (int k = 0; k < ndel; ++k) {
      Eigen::MatrixXd A(n, n);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) A(i, j) = 0.3 * u(rng);
      d.A.push_back(A);
      d.delays.push_back(k == 0 ? (trial < 4 ? 1.0 + 9.0 * pos(rng) : 100.0 * (0.5 + 0.5 * pos(rng))) : 2.0 * pos(rng));
    }
    RootsOptions o = count(4);
    const RootsResult r = rightmost_roots(d, o);
    ASSERT_TRUE(r.converged) << "trial " << trial << ": " << r.message;
    ++systems;
    std::vector<cplx> ours;
    std::ostringstream listing;
    for (const auto& x : r.roots) listing << x.s << " m" << x.multiplicity << "  ";
    SCOPED_TRACE("trial " + std::to_string(trial) + " roots " + listing.str());
    for (const auto& x : r.roots) {
      EXPECT_LT(x.residual, 1e-12) << "trial " << trial;
      ours.push_back(x.s);
    }
    // x0 between two distinct real parts of the list: the roots right of it are all ours.
    std::size_t inside = 0;
    double x0 = NAN;
    for (std::size_t i = 0; i + 1 < r.roots.size(); ++i)
      if (r.roots[i].s.real() - r.roots[i + 1].s.real() > 1e-6 * (1 + std::abs(r.roots[i].s))) {
        x0 = 0.5 * (r.roots[i].s.real() + r.roots[i + 1].s.real());
        inside = 0;
        for (std::size_t j = 0; j <= i; ++j) inside += static_cast<std::size_t>(r.roots[j].multiplicity);
      }
    if (std::isnan(x0)) continue;
    // Every root right of x0 has, with v its unit eigenvector, s = v^H A0 v + sum e^{-s tau_k} v^H A_k v: so
    // Re s <= mu(A0) + E and |Im s| <= ||skew(A0)|| + E, E = sum ||A_k||_2 e^{-x0 tau_k} (mu: log-norm).
    double E = 0;
    for (std::size_t k = 0; k < d.A.size(); ++k) E += d.A[k].operatorNorm() * std::exp(-x0 * d.delays[k]);
    const Eigen::MatrixXd sym = 0.5 * (d.A0 + d.A0.transpose()), skew = 0.5 * (d.A0 - d.A0.transpose());
    const double x1 = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(sym).eigenvalues().maxCoeff() + E + 1;
    const double R = skew.operatorNorm() + E + 1;
    EXPECT_EQ(rect_count(d, x0, x1, -R, R), static_cast<int>(inside))
        << "trial " << trial << " x0 " << x0 << " R " << R;
    // Newton from a grid over the part of the rectangle near the axis: nothing right of x0 that we missed.
    const double Y = std::min(R, 3.0 + 2.0 * std::abs(ours.front().imag()));
    for (int i = 0; i <= 12; ++i)
      for (int j = 0; j <= 12; ++j) {
        const cplx s0(x0 + (x1 - x0) * i / 12.0, Y * j / 12.0);
        (void)0;
        const NewtonResult nr = newton_refine(d, s0);
        if (!nr.converged || nr.root.residual > 1e-12 || nr.root.s.real() <= x0) continue;
        EXPECT_TRUE(has_root(ours, nr.root.s, 1e-8)) << "trial " << trial << ": grid Newton found " << nr.root.s;
      }
  }
  EXPECT_GE(systems, 6);
}

namespace {
/// x' = Q diag(a) Q^T x + Q diag(b) Q^T x(t - tau), Q a seeded random orthogonal matrix: dense coupling in the
/// given basis, yet det Delta(s) = prod_i (s - a_i - b_i e^{-s tau}), so every root is a Lambert W root.
Dde rotated_scalars(const std::vector<double>& a, const std::vector<double>& b, double tau, unsigned seed) {
  const int n = static_cast<int>(a.size());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd G(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) G(i, j) = u(rng);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(G).householderQ();
  Eigen::VectorXd da(n), db(n);
  for (int i = 0; i < n; ++i) da[i] = a[i], db[i] = b[i];
  Dde d;
  d.A0 = Q * da.asDiagonal() * Q.transpose();
  d.A = {Q * db.asDiagonal() * Q.transpose()};
  d.delays = {tau};
  return d;
}
}  // namespace

// Systems above 16 states refine from Arnoldi's eigenpairs (Rayleigh functional, inverse iteration with
// one frozen LU) instead of Newton on det Delta. Checked against the Lambert W roots of 40 decoupled scalar DDEs
// hidden by a random rotation, on the sparse path at the automatic order, and against the dense
// path with Newton at a fixed order.
TEST(Roots_EigenpairPath, RotatedScalarsMatchLambertWAndTheDensePath) {
  const int n = 40;
  const double tau = 0.7;
  std::vector<double> a(n), b(n);
  for (int i = 0; i < n; ++i) a[i] = -1.0 - 0.05 * i, b[i] = (i % 2 ? 0.6 : -0.9) * (1.0 + 0.01 * i);
  const Dde d = rotated_scalars(a, b, tau, 5);
  std::vector<cplx> exact;
  for (int i = 0; i < n; ++i)
    for (cplx s : lambert_roots(a[i], b[i], tau, 2)) exact.push_back(s);
  std::sort(exact.begin(), exact.end(),
            [](cplx x, cplx y) { return x.real() != y.real() ? x.real() > y.real() : x.imag() > y.imag(); });
  RootsOptions o;
  o.count = 6;
  o.path = Path::sparse;
  const RootsResult r = rightmost_roots(d, o);
  ASSERT_TRUE(r.converged) << r.message;
  ASSERT_GE(r.roots.size(), 6u);
  for (std::size_t i = 0; i < r.roots.size(); ++i) {
    EXPECT_LT(std::abs(r.roots[i].s - exact[i]), 1e-11 * (1 + std::abs(exact[i])))
        << i << ": " << r.roots[i].s << " vs " << exact[i];
    EXPECT_LE(r.roots[i].residual, 1e-13) << i;
    EXPECT_EQ(r.roots[i].multiplicity, 1) << i;
    // The pair's backward error bounds the one from the smallest singular value (root_residual) from above.
    EXPECT_LE(root_residual(d, r.roots[i].s), r.roots[i].residual * (1 + 1e-6) + 1e-300) << i;
  }
  RootsOptions od = o;
  od.order = 12;  // n (N + 1) = 520
  od.path = Path::dense;
  const RootsResult dense = rightmost_roots(d, od);
  ASSERT_EQ(dense.roots.size(), r.roots.size());
  for (std::size_t i = 0; i < r.roots.size(); ++i) EXPECT_LT(std::abs(dense.roots[i].s - r.roots[i].s), 1e-10) << i;
}

// Two equal scalar blocks give a semisimple double root of det Delta: Arnoldi returns it twice with good
// eigenvectors, and the pair path must not merge them into a simple root (Newton on det Delta and the argument
// principle decide the multiplicity).
TEST(Roots_EigenpairPath, RepeatedBlockIsADoubleRoot) {
  const int n = 24;
  const double tau = 0.7;
  std::vector<double> a(n), b(n);
  for (int i = 0; i < n; ++i) a[i] = -2.0 - 0.1 * i, b[i] = -0.5;
  a[1] = a[0] = -0.5;  // the rightmost scalar equation, twice
  const Dde d = rotated_scalars(a, b, tau, 9);
  const std::vector<cplx> exact = lambert_roots(-0.5, -0.5, tau, 1);
  RootsOptions o;
  o.count = 2;
  o.path = Path::sparse;
  const RootsResult r = rightmost_roots(d, o);
  ASSERT_TRUE(r.converged) << r.message;
  ASSERT_FALSE(r.roots.empty());
  EXPECT_LT(std::abs(r.roots[0].s - exact[0]), 1e-6) << r.roots[0].s << " vs " << exact[0];
  EXPECT_EQ(r.roots[0].multiplicity, 2) << r.roots[0].s;
}
