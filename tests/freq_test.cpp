// lib/freq: gain, phase and delay margins against python-control's control/tests/margin_test.py
// (the tsys fixture of test_stability_margins, test_zmore_margin, test_stability_margins_discrete,
// test_stability_margins_discrete_nyquist[_positive]) and closed forms; the printed transfer functions.
// python-control prints its references to 4-6 significant digits; each check uses the digits printed.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "wncs/core/error.hpp"
#include "wncs/core/state_space.hpp"
#include "wncs/discretize/plant.hpp"
#include "wncs/freq/format.hpp"
#include "wncs/freq/margins.hpp"

using namespace wncs;
using namespace wncs::freq;

namespace {
TransferFunction tf(std::vector<double> num_desc, std::vector<double> den_desc) {
  return {Poly::from_descending(num_desc), Poly::from_descending(den_desc)};
}
Poly mul(const Poly& a, const Poly& b) {
  std::vector<double> r(a.c.size() + b.c.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.c.size(); ++i)
    for (std::size_t j = 0; j < b.c.size(); ++j) r[i + j] += a.c[i] * b.c[j];
  return Poly(r);
}
discretize::DiscreteTf zoh(const TransferFunction& g, double T) {
  return discretize::discretize_plant(Plant{g, 0.0}, T, discretize::Method::zoh);
}
}  // namespace

TEST(Margins_PythonControl, tsys_no_crossings) {
  // (s + 2)/(s^2 + 2 s + 3), 1/(1 + s), 3 (10 + s)/(2 + s): (inf, inf, .., nan, nan).
  for (auto L : {tf({1, 2}, {1, 2, 3}), tf({1}, {1, 1}), tf({3, 30}, {1, 2})}) {
    auto m = continuous_margins(L);
    EXPECT_FALSE(m.gain);
    EXPECT_FALSE(m.phase);
    EXPECT_FALSE(m.delay);
  }
}

TEST(Margins_PythonControl, tsys_third_order_gain_margin_2) {
  // 1/(s^3 + 2 s^2 + 3 s + 4): gm 2 at wpc 1.7321 (closed form: w = sqrt(3), L = -1/2), no gain crossover.
  auto m = continuous_margins(tf({1}, {1, 2, 3, 4}));
  ASSERT_TRUE(m.gain);
  EXPECT_NEAR(m.gain->margin, 2.0, 1e-11);
  EXPECT_NEAR(m.gain->w, std::sqrt(3.0), 1e-11);
  EXPECT_FALSE(m.phase);
}

TEST(Margins_PythonControl, tsys_state_space_phase_margin) {
  // StateSpace([[1, 4], [3, 2]], [[1], [-4]], [[1, 0]], 0): pm 147.0743 at wgc 2.5483, gm inf.
  auto L = ss_to_tf({{{1., 4.}, {3., 2.}}, {1., -4.}, {1., 0.}, 0.0});
  auto m = continuous_margins(L);
  EXPECT_FALSE(m.gain);
  ASSERT_TRUE(m.phase);
  EXPECT_NEAR(m.phase->margin, 147.0743, 1e-4);
  EXPECT_NEAR(m.phase->w, 2.5483, 1e-4);
}

TEST(Margins_PythonControl, tsys_resonant_loop_allmargin) {
  // 8.75 (4 s^2 + 0.4 s + 1)/((100 s + 1)(s^2 + 0.22 s + 1))/(s^2/100 + 0.008 s + 1):
  // gm 2.2716 at 10.0053, pm 97.5941 at 0.0850; all pm [97.5941, -157.7844, 134.7359] at [0.0850, 0.9373, 1.0919].
  TransferFunction L;
  L.num = Poly::from_descending({8.75 * 4, 8.75 * 0.4, 8.75});
  L.den = mul(mul(Poly::from_descending({100, 1}), Poly::from_descending({1, 0.22, 1})),
              Poly::from_descending({0.01, 0.008, 1}));
  // python-control's references for this loop agree with an exact evaluation to about 3e-3 only (the test's
  // atol is 1.5e-2): we check them at that atol and our crossings by their residuals (|L| = 1, Im L = 0).
  auto m = continuous_margins(L);
  ASSERT_TRUE(m.gain);
  EXPECT_NEAR(m.gain->margin, 2.2716, 1e-4);
  EXPECT_NEAR(m.gain->w, 10.0053, 1e-4);
  ASSERT_TRUE(m.phase);
  EXPECT_NEAR(m.phase->margin, 97.5941, 1.5e-2);
  EXPECT_NEAR(m.phase->w, 0.0850, 1e-4);
  ASSERT_EQ(m.all_phase.size(), 3u);
  const double pm[] = {97.5941, -157.7844, 134.7359}, wg[] = {0.0850, 0.9373, 1.0919};
  for (int i = 0; i < 3; ++i) {
    const auto& c = m.all_phase[static_cast<std::size_t>(i)];
    EXPECT_NEAR(c.margin, pm[i], 1.5e-2) << i;
    EXPECT_NEAR(c.w, wg[i], 1e-4) << i;
    const cplx v = L(cplx(0, c.w));
    EXPECT_NEAR(std::abs(v), 1.0, 1e-12) << i;
    double ref = 180 + std::arg(v) * 180 / std::numbers::pi;
    if (ref > 180) ref -= 360;
    EXPECT_NEAR(c.margin, ref, 1e-12) << i;
  }
  EXPECT_NEAR(L(cplx(0, m.gain->w)).imag(), 0.0, 1e-12);
}

TEST(Margins_PythonControl, tsys_nonminimum_phase_no_phase_crossover) {
  // 0.01 (10 - s)/((2 + s)(1 + s)): gm 300 at 5.6569 (= sqrt(32)), no gain crossover.
  auto m = continuous_margins(tf({-0.01, 0.1}, {1, 3, 2}));
  ASSERT_TRUE(m.gain);
  EXPECT_NEAR(m.gain->margin, 300.0, 1e-9);
  EXPECT_NEAR(m.gain->w, std::sqrt(32.0), 1e-10);
  EXPECT_FALSE(m.phase);
}

TEST(Margins_PythonControl, test_zmore_margin) {
  struct Case {
    TransferFunction L;
    double gm, pm, wpc, wgc;  // NaN: none
    double atol;              // the test's own atol
  };
  const double inf = std::nan("");
  std::vector<Case> cases{
      {tf({2, 0}, {1, 1}), inf, -120.0007, inf, 0.5774, 1.5e-3},                       // typem1, K = 2
      {tf({0.8}, {1, 3, 3, 1}), 10.0014, inf, 1.7322, inf, 1.5e-3},                    // type0, K = 0.8
      {tf({2}, {1, 3, 3, 1}), 4.000, 67.6058, 1.7322, 0.7663, 1e-2},                   // type0, K = 2
      {tf({1, 0.1}, {1, 1, 0}), inf, 144.9032, inf, 0.3162, 1e-4},                     // type1
      {tf({1, 0.1}, {1, 1, 0, 0}), inf, 44.4594, inf, 0.7907, 1e-4},                   // type2
      {tf({1, 0.2, 0.01}, {1, 1, 0, 0, 0}), 0.0626, 37.1748, 0.1119, 0.7951, 1.5e-3},  // type3
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& c = cases[i];
    auto m = continuous_margins(c.L);
    if (std::isnan(c.gm)) {
      EXPECT_FALSE(m.gain) << i;
    } else {
      ASSERT_TRUE(m.gain) << i;
      EXPECT_NEAR(m.gain->margin, c.gm, c.atol) << i;
      EXPECT_NEAR(m.gain->w, c.wpc, c.atol) << i;
    }
    if (std::isnan(c.pm)) {
      EXPECT_FALSE(m.phase) << i;
    } else {
      ASSERT_TRUE(m.phase) << i;
      EXPECT_NEAR(m.phase->margin, c.pm, c.atol) << i;
      EXPECT_NEAR(m.phase->w, c.wgc, c.atol) << i;
    }
  }
  // type0, K = 2 in closed form: (1 + w^2)^(3/2) = 2, pm = 180 - 3 atan(w); w = 1.7322 = sqrt(3), gm = 8/2.
  auto m = continuous_margins(tf({2}, {1, 3, 3, 1}));
  const double w = std::sqrt(std::pow(2.0, 2.0 / 3.0) - 1);
  EXPECT_NEAR(m.phase->w, w, 1e-12);
  EXPECT_NEAR(m.phase->margin, 180 - 3 * std::atan(w) * 180 / std::numbers::pi, 1e-10);
  EXPECT_NEAR(m.gain->w, std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(m.gain->margin, 4.0, 1e-11);
}

TEST(Margins_PythonControl, test_stability_margins_discrete) {
  // TransferFunction(cnum, cden).sample(dt) (zoh): [gm, pm, sm, wpc, wgc, wms].
  struct Case {
    TransferFunction g;
    double dt, gm, pm, wpc, wgc, rtol;
  };
  const double pi = std::numbers::pi;
  std::vector<Case> cases{
      {tf({2}, {1, 3, 2, 0}), 1e-2, 2.955761, 32.398492, 1.403725, 0.749367, 1e-5},  // gh-465
      {tf({2}, {1, 3, 3, 1}), 0.1, 3.4927, 65.4212, 1.6283, 0.76625, 1e-4},
      {tf({1.1 * 4 * pi * pi}, {1, 2 * 0.2 * 2 * pi, 4 * pi * pi}), 0.05, 2.3842, 18.161, 11.712, 8.7478,
       1e-4},                                                                                           // gh-523 a
      {tf({5e4}, {1., 101., 10101., 10100., 10000.}), 1e-3, 18.8766, 26.3564, 9.76358, 2.32933, 1e-5},  // gh-523 b
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& c = cases[i];
    auto m = sampled_margins(zoh(c.g, c.dt));
    ASSERT_TRUE(m.gain && m.phase) << i;
    EXPECT_NEAR(m.gain->margin, c.gm, c.rtol * c.gm) << i;
    EXPECT_NEAR(m.phase->margin, c.pm, c.rtol * c.pm) << i;
    EXPECT_NEAR(m.gain->w, c.wpc, c.rtol * c.wpc) << i;
    EXPECT_NEAR(m.phase->w, c.wgc, c.rtol * c.wgc) << i;
  }
}

TEST(Margins_PythonControl, test_stability_margins_discrete_nyquist) {
  // L(z) = num/den, dt = 1: phase crossover exactly at Nyquist with gm = -1/L(-1); L = 0.4/(z + 2): none.
  struct Case {
    std::vector<double> num, den;  // descending in z
    double gm;
  };
  for (const auto& c : std::vector<Case>{{{1.}, {1., -1.}, 2.}, {{1.5}, {1., -0.5}, 1.}, {{0.4}, {1., 0.2}, 2.}}) {
    discretize::DiscreteTf L{discretize::Method::zoh, 1.0, {0.0, c.num[0]}, {c.den[0], c.den[1]}};
    auto m = sampled_margins(L);
    ASSERT_TRUE(m.gain);
    EXPECT_NEAR(m.gain->margin, c.gm, 1e-6 * c.gm);
    EXPECT_NEAR(m.gain->w, std::numbers::pi, 1e-6 * std::numbers::pi);
  }
  discretize::DiscreteTf pos{discretize::Method::zoh, 1.0, {0.0, 0.4}, {1.0, 2.0}};
  EXPECT_FALSE(sampled_margins(pos).gain);
}

TEST(Margins_Closed, DelayMarginWithAndWithoutDeadTime) {
  // L = 2/(s + 1): |L| = 1 at w = sqrt(3), arg = -60 deg: pm 120 deg, dm = (2 pi/3)/sqrt(3).
  // With a dead time 0.1 s the margin shrinks by exactly 0.1 s (same crossover frequency).
  const double w = std::sqrt(3.0), dm = 2 * std::numbers::pi / 3 / w;
  auto m = continuous_margins(tf({2}, {1, 1}));
  ASSERT_TRUE(m.phase && m.delay);
  EXPECT_NEAR(m.phase->margin, 120.0, 1e-10);
  EXPECT_NEAR(m.phase->w, w, 1e-12);
  EXPECT_NEAR(m.delay->margin, dm, 1e-12);
  auto d = continuous_margins(tf({2}, {1, 1}), 0.1);
  ASSERT_TRUE(d.delay);
  EXPECT_NEAR(d.delay->margin, dm - 0.1, 1e-12);
  EXPECT_NEAR(d.phase->margin, 120.0 - 0.1 * w * 180 / std::numbers::pi, 1e-9);
  // The dead time also creates phase crossovers: the first where 0.1 w + atan(w) = pi.
  ASSERT_TRUE(d.gain);
  const double wp = d.gain->w;
  EXPECT_NEAR(0.1 * wp + std::atan(wp), std::numbers::pi, 1e-10);
  EXPECT_NEAR(d.gain->margin, std::sqrt(1 + wp * wp) / 2, 1e-10);
}

TEST(Margins_Closed, SampledDelayMarginMatchesAWholeSampleDelayRoots) {
  // For the paper's sampled loop, d samples of delay (z^-d) are stable iff d T < delay margin (one gain
  // crossover): check the boundary through the closed-loop roots of (z - 1) A(z) z^d + (Kp (z - 1) + Ki) B(z).
  const double T = 0.02, kp = 1.69, ki = 0.1488;
  auto g = zoh(tf({4.159}, {1, 3.888}), T);
  auto L = sampled_pi_loop(g, kp, ki);
  auto m = sampled_margins(L);
  ASSERT_TRUE(m.delay);
  ASSERT_EQ(m.all_phase.size(), 1u);
  const int dmax = static_cast<int>(std::ceil(m.delay->margin / T)) - 1;  // largest stable d
  auto radius = [&](int d) {
    // z^d (den) + num in descending powers: L = num(q)/den(q); characteristic den(q) + q^d num(q) = 0.
    std::vector<double> p(std::max(L.den.size(), L.num.size() + static_cast<std::size_t>(d)), 0.0);
    for (std::size_t i = 0; i < L.den.size(); ++i) p[i] += L.den[i];
    for (std::size_t i = 0; i < L.num.size(); ++i) p[i + static_cast<std::size_t>(d)] += L.num[i];
    double r = 0;
    for (auto z : Poly::from_descending(p).roots()) r = std::max(r, std::abs(z));
    return r;
  };
  EXPECT_LT(radius(dmax), 1.0);
  EXPECT_GE(radius(dmax + 1), 1.0);
}

TEST(Margins_Errors, BadLoopsAreRefused) {
  EXPECT_THROW(continuous_margins(tf({1, 0, 0}, {1, 1})), InputError);
  EXPECT_THROW(continuous_margins(tf({1}, {1, 1}), -1.0), InputError);
  discretize::DiscreteTf bad{discretize::Method::zoh, 0.0, {0.0, 1.0}, {1.0, -0.5}};
  EXPECT_THROW(sampled_margins(bad), InputError);
}

TEST(Format, TransferFunctions) {
  EXPECT_EQ(continuous_tf_string(tf({4.159}, {1, 3.888})), "4.159/(s + 3.888)");
  EXPECT_EQ(continuous_tf_string(tf({4.159}, {1, 3.888}), 0.0), "4.159/(s + 3.888)");  // no e^(-0 s)
  EXPECT_EQ(continuous_tf_string(tf({4.159}, {1, 3.888}), 0.1), "4.159 e^(-0.1 s)/(s + 3.888)");
  EXPECT_EQ(continuous_tf_string(tf({1, 2}, {1, 0.3, 2})), "(s + 2)/(s^2 + 0.3 s + 2)");
  EXPECT_EQ(discrete_tf_string({0.0, 0.08318}, {1.0, -0.92224}, 0.02), "0.08318 / (z - 0.92224), T = 0.02 s");
  EXPECT_EQ(discrete_tf_string({0.0, 0.0, 0.5}, {1.0, -0.5}, 0.1), "0.5 / (z^2 - 0.5 z), T = 0.1 s");
  EXPECT_EQ(discrete_tf_string({1.0, -0.5}, {1.0, -0.2}, 1), "(z - 0.5) / (z - 0.2), T = 1 s");
}
