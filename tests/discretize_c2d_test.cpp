// lib/discretize: every c2d method of python-control / scipy (zoh, foh, impulse, matched, tustin with
// prewarp, gbt, euler, backward_diff), biproper plants, fractional dead time (modified z-transform) and
// state-space input. Checked against closed forms and against the values published in
//   scipy/signal/tests/test_cont2discrete.py (class TestC2D, TestC2dLti) and
//   python-control control/tests/discrete_test.py (test_sample_tf, test_sample_system_prewarp, test_sample_ss)
//   and control/tests/lti_test.py (test_damp: matched poles are e^{pT}).
// Those suites give discrete state-space matrices; a transfer function is compared with them through the
// frequency response C (zI - A)^-1 B + D at points on the unit circle (a realisation-free comparison).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>

#include "wncs/core/error.hpp"
#include "wncs/core/state_space.hpp"
#include "wncs/discretize/plant.hpp"

using namespace wncs;
using namespace wncs::discretize;
using cd = std::complex<double>;

namespace {

using Rows = std::vector<std::vector<double>>;

cd ss_eval(const Rows& A, const std::vector<double>& B, const std::vector<double>& C, double D, cd z) {
  const auto n = static_cast<Eigen::Index>(A.size());
  Eigen::MatrixXcd M(n, n);
  Eigen::VectorXcd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j)
      M(i, j) = (i == j ? z : cd(0.0)) - A[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
    b(i) = B[static_cast<std::size_t>(i)];
  }
  Eigen::VectorXcd x = M.fullPivLu().solve(b);
  cd y = D;
  for (Eigen::Index i = 0; i < n; ++i) y += C[static_cast<std::size_t>(i)] * x(i);
  return y;
}

Plant ss_plant(const Rows& A, const std::vector<double>& B, const std::vector<double>& C, double D) {
  return Plant{ss_to_tf(StateSpace{A, B, C, D}), 0.0};
}

// |H(z) - Href(z)| <= tol max|Href| at 12 points of the unit circle (relative to the largest response, as
// the response of a low-pass plant near Nyquist is far below the precision of the printed matrices).
void expect_same_response(const DiscreteTf& g, const Rows& Ad, const std::vector<double>& Bd,
                          const std::vector<double>& Cd, double Dd, double tol, const std::string& what) {
  double scale = 0;
  for (int i = 0; i < 12; ++i)
    scale = std::max(scale, std::abs(ss_eval(Ad, Bd, Cd, Dd, std::polar(1.0, 0.05 + 0.27 * i))));
  for (int i = 0; i < 12; ++i) {
    const cd z = std::polar(1.0, 0.05 + 0.27 * i);
    const cd ref = ss_eval(Ad, Bd, Cd, Dd, z);
    EXPECT_LE(std::abs(g(z) - ref), tol * scale) << what << " at z = " << z;
  }
}

// The scipy TestC2D system: A = I (2x2), B = [0.5, 0.5], three output rows C with D = [0, 0, -0.33].
const Rows kI2{{1.0, 0.0}, {0.0, 1.0}};
const std::vector<double> kB{0.5, 0.5};
const Rows kC{{0.75, 1.0}, {1.0, 1.0}, {1.0, 0.25}};
const std::vector<double> kD{0.0, 0.0, -0.33};

Rows diag2(double v) { return {{v, 0.0}, {0.0, v}}; }

// Step response y[n] of H (unit step from n = 0) by the difference equation.
std::vector<double> step(const DiscreteTf& g, int count) {
  std::vector<double> y(static_cast<std::size_t>(count), 0.0);
  for (std::size_t n = 0; n < y.size(); ++n) {
    double acc = 0;
    for (std::size_t k = 0; k < g.num.size() && k <= n; ++k) acc += g.num[k];
    for (std::size_t k = 1; k < g.den.size() && k <= n; ++k) acc -= g.den[k] * y[n - k];
    y[n] = acc / g.den[0];
  }
  return y;
}

}  // namespace

// ---- values published in scipy/signal/tests/test_cont2discrete.py -------------------------------------

TEST(C2d_Scipy, TestC2D_test_zoh) {
  // ad_truth = 1.648721270700128 I, bd_truth = 0.324360635350064, cd = cc, dd = dc; dt = 0.5.
  for (std::size_t r = 0; r < 3; ++r) {
    auto g = discretize_plant(ss_plant(kI2, kB, kC[r], kD[r]), 0.5, Method::zoh);
    expect_same_response(g, diag2(1.648721270700128), {0.324360635350064, 0.324360635350064}, kC[r], kD[r], 1e-12,
                         "zoh row " + std::to_string(r));
  }
}

TEST(C2d_Scipy, TestC2D_test_foh) {
  // bd_truth = 0.420839287058789, dd_truth = [0.260262223725224, 0.297442541400256, -0.144098411624840].
  const std::vector<double> dd{0.260262223725224, 0.297442541400256, -0.144098411624840};
  for (std::size_t r = 0; r < 3; ++r) {
    auto g = discretize_plant(ss_plant(kI2, kB, kC[r], kD[r]), 0.5, Method::foh);
    expect_same_response(g, diag2(1.648721270700128), {0.420839287058789, 0.420839287058789}, kC[r], dd[r], 1e-12,
                         "foh row " + std::to_string(r));
  }
}

TEST(C2d_Scipy, TestC2D_test_impulse) {
  // D = 0; bd_truth = 0.412180317675032, dd_truth = [0.4375, 0.5, 0.3125].
  const std::vector<double> dd{0.4375, 0.5, 0.3125};
  for (std::size_t r = 0; r < 3; ++r) {
    auto g = discretize_plant(ss_plant(kI2, kB, kC[r], 0.0), 0.5, Method::impulse);
    expect_same_response(g, diag2(1.648721270700128), {0.412180317675032, 0.412180317675032}, kC[r], dd[r], 1e-12,
                         "impulse row " + std::to_string(r));
  }
  // scipy refuses impulse invariance with D != 0; so do we.
  EXPECT_THROW(discretize_plant(ss_plant(kI2, kB, kC[2], -0.33), 0.5, Method::impulse), InputError);
}

TEST(C2d_Scipy, TestC2D_test_gbt_euler_backward_bilinear) {
  struct Case {
    Method m;
    double alpha, dt, ad, bd;
    Rows cd;
    std::vector<double> dd;
  };
  const std::vector<Case> cases{
      // test_gbt, alpha = 1/3
      {Method::gbt, 1.0 / 3.0, 0.5, 1.6, 0.3, {{0.9, 1.2}, {1.2, 1.2}, {1.2, 0.3}}, {0.175, 0.2, -0.205}},
      // test_euler
      {Method::euler, 0, 0.5, 1.5, 0.25, kC, kD},
      // test_backward_diff
      {Method::backward_diff, 0, 0.5, 2.0, 0.5, {{1.5, 2.0}, {2.0, 2.0}, {2.0, 0.5}}, {0.875, 1.0, 0.295}},
      // test_bilinear, dt = 0.5 and dt = 1/3
      {Method::tustin,
       0,
       0.5,
       5.0 / 3.0,
       1.0 / 3.0,
       {{1.0, 4.0 / 3.0}, {4.0 / 3.0, 4.0 / 3.0}, {4.0 / 3.0, 1.0 / 3.0}},
       {0.291666666666667, 1.0 / 3.0, -0.121666666666667}},
      {Method::tustin, 0, 1.0 / 3.0, 1.4, 0.2, {{0.9, 1.2}, {1.2, 1.2}, {1.2, 0.3}}, {0.175, 0.2, -0.205}},
  };
  for (const auto& c : cases)
    for (std::size_t r = 0; r < 3; ++r) {
      C2dOptions opt;
      opt.alpha = c.alpha;
      auto g = discretize_plant(ss_plant(kI2, kB, kC[r], kD[r]), c.dt, c.m, opt);
      // The printed 15-digit decimals (0.291666666666667) limit the agreement to about 1e-14.
      expect_same_response(g, diag2(c.ad), {c.bd, c.bd}, c.cd[r], c.dd[r], 1e-12,
                           method_name(c.m) + " row " + std::to_string(r));
    }
}

TEST(C2d_Scipy, TestC2D_test_transferfunction_biproper_zoh) {
  // (0.25 s^2 + 0.25 s + 0.5)/(0.75 s^2 + 0.75 s + 1) at dt = 0.5 (a biproper plant):
  // numd = [1/3, -0.427419169438754, 0.221654141101125], dend = [1, -1.351394049721225, 0.606530659712634].
  Plant pl{TransferFunction{Poly{0.5, 0.25, 0.25}, Poly{1.0, 0.75, 0.75}}, 0.0};
  auto g = discretize_plant(pl, 0.5, Method::zoh);
  const std::vector<double> num{1.0 / 3.0, -0.427419169438754, 0.221654141101125};
  const std::vector<double> den{1.0, -1.351394049721225, 0.606530659712634};
  ASSERT_EQ(g.num.size(), 3u);
  ASSERT_EQ(g.den.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(g.num[k], num[k], 1e-14) << k;
    EXPECT_NEAR(g.den[k], den[k], 1e-14) << k;
  }
}

TEST(C2d_Scipy, TestC2D_test_zerospolesgain_zoh) {
  // zeros 0.5, -0.5; poles +-j/sqrt(2); k = 1; dt = 0.5 -> zeros [1.23371727305860, 0.735356894461267],
  // poles 0.938148335039729 +- 0.346233593780536j, k = 1.
  Plant pl{TransferFunction{Poly{-0.25, 0.0, 1.0}, Poly{0.5, 0.0, 1.0}}, 0.0};
  auto g = discretize_plant(pl, 0.5, Method::zoh);
  EXPECT_NEAR(g.num[0], 1.0, 1e-14);  // k_d = 1 (num and den monic)
  auto zeros = Poly::from_descending(g.num).roots();
  ASSERT_EQ(zeros.size(), 2u);
  std::vector<double> zr{zeros[0].real(), zeros[1].real()};
  std::sort(zr.begin(), zr.end());
  EXPECT_NEAR(zr[0], 0.735356894461267, 1e-13);
  EXPECT_NEAR(zr[1], 1.23371727305860, 1e-13);
  auto poles = g.poles();
  ASSERT_EQ(poles.size(), 2u);
  for (auto p : poles) {
    EXPECT_NEAR(p.real(), 0.938148335039729, 1e-13);
    EXPECT_NEAR(std::abs(p.imag()), 0.346233593780536, 1e-13);
  }
}

TEST(C2d_Scipy, TestC2D_test_gbt_with_sio_tf_and_zpk) {
  // A = -1, B = 1, C = 1, D = 0.5, h = 1, alpha = 0.25: the test's explicit scalar formulas
  // Ad = (1 + (1 - alpha) h A)/(1 - alpha h A), Bd = h B/(1 - alpha h A), Cd = C/(1 - alpha h A), Dd = D + alpha C Bd
  // (C the continuous one).
  const double A = -1, B = 1, C = 1, D = 0.5, h = 1, al = 0.25;
  const double Ad = (1 + (1 - al) * h * A) / (1 - al * h * A), Bd = h * B / (1 - al * h * A), Cd = C / (1 - al * h * A),
               Dd = D + al * C * Bd;
  C2dOptions opt;
  opt.alpha = al;
  auto g = discretize_plant(ss_plant({{A}}, {B}, {C}, D), h, Method::gbt, opt);
  ASSERT_EQ(g.num.size(), 2u);
  EXPECT_NEAR(g.num[0], Dd, 1e-15);
  EXPECT_NEAR(g.num[1], Cd * Bd - Dd * Ad, 1e-15);
  EXPECT_NEAR(g.den[1], -Ad, 1e-15);
}

TEST(C2d_Scipy, TestC2dLti_test_c2d_ss) {
  // A = [[-0.3, 0.1], [0.2, -0.7]], B = [0, 1], C = [1, 0], D = 0, dt = 0.05 (zoh):
  // A_res = [[0.985136404135682, 0.004876671474795], [0.009753342949590, 0.965629718236502]],
  // B_res = [0.000122937599964, 0.049135527547844].
  auto g = discretize_plant(ss_plant({{-0.3, 0.1}, {0.2, -0.7}}, {0, 1}, {1, 0}, 0), 0.05, Method::zoh);
  expect_same_response(g, {{0.985136404135682, 0.004876671474795}, {0.009753342949590, 0.965629718236502}},
                       {0.000122937599964, 0.049135527547844}, {1, 0}, 0.0, 1e-12, "c2d_ss");
}

// ---- values published in python-control's test suite ----------------------------------------------------

TEST(C2d_PythonControl, discrete_test_test_sample_tf_double_integrator) {
  // 1/s^2, zoh: numd = 0.5 h^2 [1, 1] (z^1, z^0), dend = [1, -2, 1], h in (0.1, 0.5, 1, 2).
  Plant pl{TransferFunction{Poly{1.0}, Poly{0.0, 0.0, 1.0}}, 0.0};
  for (double h : {0.1, 0.5, 1.0, 2.0}) {
    auto g = discretize_plant(pl, h, Method::zoh);
    ASSERT_EQ(g.num.size(), 3u);
    EXPECT_NEAR(g.num[0], 0.0, 1e-15);
    EXPECT_NEAR(g.num[1], 0.5 * h * h, 1e-13 * h * h);
    EXPECT_NEAR(g.num[2], 0.5 * h * h, 1e-13 * h * h);
    EXPECT_NEAR(g.den[1], -2.0, 1e-14);
    EXPECT_NEAR(g.den[2], 1.0, 1e-14);
  }
}

TEST(C2d_PythonControl, discrete_test_test_sample_ss_double_integrator) {
  // Both realisations of the double integrator: Ad = I + h A, Bd = h B + h^2/2 A B, C, D unchanged.
  for (double h : {0.1, 0.5, 1.0, 2.0}) {
    auto g1 = discretize_plant(ss_plant({{0, 1}, {0, 0}}, {0, 1}, {1, 0}, 0), h, Method::zoh);
    expect_same_response(g1, {{1, h}, {0, 1}}, {0.5 * h * h, h}, {1, 0}, 0, 1e-12, "sys1");
    auto g2 = discretize_plant(ss_plant({{0, 0}, {1, 0}}, {1, 0}, {0, 1}, 0), h, Method::zoh);
    expect_same_response(g2, {{1, 0}, {h, 1}}, {h, 0.5 * h * h}, {0, 1}, 0, 1e-12, "sys2");
  }
}

TEST(C2d_PythonControl, discrete_test_test_sample_system_prewarp) {
  // siso_tf1c = (s + 1)/(s^2 + 2 s + 1), wwarp = 50, Ts = 0.025: G_d(e^{j w Ts}) = G(j w) at w = wwarp.
  Plant pl{TransferFunction{Poly{1.0, 1.0}, Poly{1.0, 2.0, 1.0}}, 0.0};
  C2dOptions opt;
  opt.prewarp = 50;
  auto g = discretize_plant(pl, 0.025, Method::tustin, opt);
  const cd ref = pl.tf(cd(0, 50));
  EXPECT_LE(std::abs(g(std::polar(1.0, 50 * 0.025)) - ref), 1e-13 * std::abs(ref));
  // Without prewarp the plain Tustin misses it (the frequency is warped).
  auto g0 = discretize_plant(pl, 0.025, Method::tustin);
  EXPECT_GT(std::abs(g0(std::polar(1.0, 50 * 0.025)) - ref), 1e-3 * std::abs(ref));
  opt.prewarp = M_PI / 0.025;  // Nyquist: tan(pi/2), refused
  EXPECT_THROW(discretize_plant(pl, 0.025, Method::tustin, opt), InputError);
  opt.prewarp = -1;
  EXPECT_THROW(discretize_plant(pl, 0.025, Method::tustin, opt), InputError);
}

TEST(C2d_PythonControl, lti_test_test_damp_matched_poles) {
  // 1/(s^2 + 2 zeta wn s + wn^2), zeta = 0.1, wn = 42, dt = 0.001: matched poles are e^{p dt}.
  const double zeta = 0.1, wn = 42, dt = 0.001;
  Plant pl{TransferFunction{Poly{1.0}, Poly{wn * wn, 2 * zeta * wn, 1.0}}, 0.0};
  auto g = discretize_plant(pl, dt, Method::matched);
  const cd p = std::exp(cd(-wn * zeta, wn * std::sqrt(1 - zeta * zeta)) * dt);
  for (auto z : g.poles()) {
    EXPECT_NEAR(z.real(), p.real(), 1e-13);
    EXPECT_NEAR(std::abs(z.imag()), p.imag(), 1e-13);
  }
  EXPECT_NEAR(g.dc_gain(), 1.0 / (wn * wn), 1e-12 / (wn * wn));
}

// ---- closed forms -----------------------------------------------------------------------------------

TEST(C2d_Closed, FohOfFirstOrder) {
  // Triangle hold of 1/(s + a): (z-1)^2/(T z) Z{1/(s^2 (s + a))} = 1/a - (1 - e^{-aT}) (z - 1)/(a^2 T (z - e^{-aT})).
  const double a = 3.888, T = 0.02, e = std::exp(-a * T);
  Plant pl{TransferFunction{Poly{1.0}, Poly{a, 1.0}}, 0.0};
  auto g = discretize_plant(pl, T, Method::foh);
  for (double th : {0.0, 0.3, 1.0, 2.5, 3.1}) {
    const cd z = std::polar(1.0, th);
    const cd ref = 1.0 / a - (1 - e) * (z - 1.0) / (a * a * T * (z - e));
    EXPECT_NEAR(std::abs(g(z) - ref), 0.0, 1e-15) << th;  // |ref| from 0.26 (DC) down to 2e-4 (Nyquist)
  }
}

TEST(C2d_Closed, FohRampInvariance) {
  // scipy TestC2dInvariants.test_linear_invariant, on 2/((s+1)(s+3)): the FOH model's response to the sampled
  // ramp u[n] = nT equals the continuous ramp response y(t) = 2 (t/3 - 4/9 + e^{-t}/2 - e^{-3t}/18).
  Plant pl{TransferFunction{Poly{2.0}, Poly{3.0, 4.0, 1.0}}, 0.0};
  const double T = 0.1;
  auto g = discretize_plant(pl, T, Method::foh);
  std::vector<double> y(40, 0.0);
  for (std::size_t n = 0; n < y.size(); ++n) {
    double acc = 0;
    for (std::size_t k = 0; k < g.num.size() && k <= n; ++k) acc += g.num[k] * static_cast<double>(n - k) * T;
    for (std::size_t k = 1; k < g.den.size() && k <= n; ++k) acc -= g.den[k] * y[n - k];
    y[n] = acc;
    const double t = static_cast<double>(n) * T;
    EXPECT_NEAR(y[n], 2 * (t / 3 - 4.0 / 9 + std::exp(-t) / 2 - std::exp(-3 * t) / 18), 1e-13) << n;
  }
}

TEST(C2d_Closed, ImpulseOfFirstOrder) {
  // K/(s + a): T sum K e^{-akT} z^-k = K T / (1 - e^{-aT} z^-1) (MATLAB's and scipy's T scaling).
  const double K = 4.159, a = 3.888, T = 0.02;
  Plant pl{TransferFunction{Poly{K}, Poly{a, 1.0}}, 0.0};
  auto g = discretize_plant(pl, T, Method::impulse);
  ASSERT_EQ(g.num.size(), 2u);
  EXPECT_NEAR(g.num[0], K * T, 1e-15);
  EXPECT_NEAR(g.num[1], 0.0, 1e-15);
  EXPECT_NEAR(g.den[1], -std::exp(-a * T), 1e-15);
}

TEST(C2d_Closed, MatchedWithZeroAndIntegrator) {
  // (s + 1)/((s + 2)(s + 3)), T = 0.1: k (z - e^-0.1)/((z - e^-0.2)(z - e^-0.3)), k from the DC gain 1/6.
  const double T = 0.1, e1 = std::exp(-0.1), e2 = std::exp(-0.2), e3 = std::exp(-0.3);
  Plant pl{TransferFunction{Poly{1.0, 1.0}, Poly{6.0, 5.0, 1.0}}, 0.0};
  auto g = discretize_plant(pl, T, Method::matched);
  const double k = (1.0 / 6) * (1 - e2) * (1 - e3) / (1 - e1);
  ASSERT_EQ(g.num.size(), 3u);
  EXPECT_NEAR(g.num[0], 0.0, 1e-15);
  EXPECT_NEAR(g.num[1], k, 1e-14);
  EXPECT_NEAR(g.num[2], -k * e1, 1e-14);
  EXPECT_NEAR(g.den[1], -(e2 + e3), 1e-14);
  EXPECT_NEAR(g.den[2], e2 * e3, 1e-14);
  // 1/(s (s + 1)): poles 1 and e^-T, gain T (1 - e^-T) so that G(z) ~ T/(z - 1) ~ 1/s at low frequency.
  Plant integ{TransferFunction{Poly{1.0}, Poly{0.0, 1.0, 1.0}}, 0.0};
  auto gi = discretize_plant(integ, T, Method::matched);
  EXPECT_NEAR(gi.num[2], T * (1 - e1), 1e-15);
  EXPECT_NEAR(gi.den[1], -(1 + e1), 1e-15);
  EXPECT_NEAR(gi.den[2], e1, 1e-15);
}

TEST(C2d_Closed, GbtEndpointsAreEulerTustinBackward) {
  Plant pl{TransferFunction{Poly{1.0, 0.5}, Poly{2.0, 0.3, 1.0}}, 0.0};
  const double T = 0.05;
  const std::vector<std::pair<double, Method>> pairs{
      {0.0, Method::euler}, {0.5, Method::tustin}, {1.0, Method::backward_diff}};
  for (auto [alpha, m] : pairs) {
    C2dOptions opt;
    opt.alpha = alpha;
    auto g = discretize_plant(pl, T, Method::gbt, opt), h = discretize_plant(pl, T, m);
    for (double th : {0.0, 0.7, 2.0, 3.0}) {
      const cd z = std::polar(1.0, th);
      EXPECT_NEAR(std::abs(g(z) - h(z)), 0.0, 1e-14 * std::abs(h(z))) << alpha << " " << th;
    }
  }
  C2dOptions bad;
  bad.alpha = 1.5;
  EXPECT_THROW(discretize_plant(pl, T, Method::gbt, bad), InputError);
}

TEST(C2d_Closed, BiproperZohTustinEuler) {
  // (s + 2)/(s + 5) = 1 - 3/(s + 5). ZOH: 1 - (3/5)(1 - e) z^-1/(1 - e z^-1), e = e^{-5T}.
  const double T = 0.02, e = std::exp(-5 * T);
  Plant pl{TransferFunction{Poly{2.0, 1.0}, Poly{5.0, 1.0}}, 0.0};
  auto z = discretize_plant(pl, T, Method::zoh);
  ASSERT_EQ(z.num.size(), 2u);
  EXPECT_NEAR(z.num[0], 1.0, 1e-15);
  EXPECT_NEAR(z.num[1], -e - 0.6 * (1 - e), 1e-15);
  EXPECT_NEAR(z.den[1], -e, 1e-15);
  // Tustin: ((2/T)(1 - q) + 2(1 + q)) / ((2/T)(1 - q) + 5(1 + q)), normalised.
  auto t = discretize_plant(pl, T, Method::tustin);
  const double d0 = 2 / T + 5;
  EXPECT_NEAR(t.num[0], (2 / T + 2) / d0, 1e-15);
  EXPECT_NEAR(t.num[1], (2 - 2 / T) / d0, 1e-15);
  EXPECT_NEAR(t.den[1], (5 - 2 / T) / d0, 1e-15);
  // Forward Euler: s = (1 - q)/(T q): ((1 - q) + 2 T q)/((1 - q) + 5 T q).
  auto f = discretize_plant(pl, T, Method::euler);
  EXPECT_NEAR(f.num[0], 1.0, 1e-15);
  EXPECT_NEAR(f.num[1], 2 * T - 1, 1e-15);
  EXPECT_NEAR(f.den[1], 5 * T - 1, 1e-15);
}

TEST(C2d_Closed, FractionalDeadTimeIsTheModifiedZTransform) {
  // K e^{-theta s}/(s + a), theta = d T + delta: z^-d (K/a) [(1 - e1) z^-1 + (e1 - e) z^-2]/(1 - e z^-1),
  // e = e^{-aT}, e1 = e^{-a(T - delta)} (modified z-transform, m = 1 - delta/T).
  const double K = 4.159, a = 3.888, T = 0.02;
  Plant pl{TransferFunction{Poly{K}, Poly{a, 1.0}}, 0.033};  // d = 1, delta = 0.013
  const double delta = 0.013, e = std::exp(-a * T), e1 = std::exp(-a * (T - delta));
  auto g = discretize_plant(pl, T, Method::zoh);
  for (double th : {0.0, 0.4, 1.3, 2.9}) {
    const cd z = std::polar(1.0, th), q = 1.0 / z;
    const cd ref = q * (K / a) * ((1 - e1) * q + (e1 - e) * q * q) / (1.0 - e * q);
    EXPECT_NEAR(std::abs(g(z) - ref), 0.0, 1e-13 * std::abs(ref)) << th;
  }
  // Sampled continuous step response y(kT) = (K/a)(1 - e^{-a (kT - theta)}) for kT > theta.
  auto y = step(g, 50);
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double t = static_cast<double>(k) * T - 0.033;
    EXPECT_NEAR(y[k], t > 0 ? K / a * (1 - std::exp(-a * t)) : 0.0, 1e-12) << k;
  }
  // Other methods refuse a fractional dead time with the reason.
  EXPECT_THROW(discretize_plant(pl, T, Method::tustin), InputError);
  EXPECT_THROW(discretize_plant(pl, T, Method::foh), InputError);
}

TEST(C2d_Closed, FractionalDeadTimeSecondOrderAndBiproper) {
  // 2/((s+1)(s+3)) e^{-0.25 s} at T = 0.1: step response 2/3 - e^{-t} + e^{-3t}/3 at t = kT - 0.25.
  Plant pl{TransferFunction{Poly{2.0}, Poly{3.0, 4.0, 1.0}}, 0.25};
  auto y = step(discretize_plant(pl, 0.1, Method::zoh), 60);
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double t = static_cast<double>(k) * 0.1 - 0.25;
    EXPECT_NEAR(y[k], t > 0 ? 2.0 / 3 - std::exp(-t) + std::exp(-3 * t) / 3 : 0.0, 1e-12) << k;
  }
  // (s + 2)/(s + 5) e^{-0.005 s}, T = 0.02: the step response 0.4 + 0.6 e^{-5t} starts at the first sample
  // after the dead time (the direct feed-through is delayed too).
  Plant bp{TransferFunction{Poly{2.0, 1.0}, Poly{5.0, 1.0}}, 0.005};
  auto yb = step(discretize_plant(bp, 0.02, Method::zoh), 30);
  for (std::size_t k = 0; k < yb.size(); ++k) {
    const double t = static_cast<double>(k) * 0.02 - 0.005;
    EXPECT_NEAR(yb[k], t > 0 ? 0.4 + 0.6 * std::exp(-5 * t) : 0.0, 1e-13) << k;
  }
}

TEST(C2d_Names, PythonControlAndScipySpellings) {
  EXPECT_EQ(method_from_name("foh"), Method::foh);
  EXPECT_EQ(method_from_name("bilinear"), Method::tustin);
  EXPECT_EQ(method_from_name("forward_diff"), Method::euler);
  EXPECT_EQ(method_from_name("backward_euler"), Method::backward_diff);
  EXPECT_EQ(method_from_name("impulse"), Method::impulse);
  EXPECT_EQ(method_from_name("matched"), Method::matched);
  EXPECT_EQ(method_from_name("gbt"), Method::gbt);
  EXPECT_THROW(method_from_name("nope"), InputError);
}
