// lib/discretize: exact arithmetic, plant discretization, the symbolic Smith predictor of eqs. (9)-(12).
// Every derived number is checked against an independent computation: closed forms of the plant
// discretizations, the sampled continuous step response (ZOH), the frequency warping of Tustin, and a
// direct numeric evaluation of (1 - G_dm(z)) G_hat(z) at random z and tau.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "wncs/approx/series.hpp"
#include "wncs/core/error.hpp"
#include "wncs/discretize/exact.hpp"
#include "wncs/discretize/plant.hpp"
#include "wncs/discretize/predictor.hpp"

using namespace wncs;
using namespace wncs::discretize;
using cd = std::complex<double>;

namespace {

Plant paper_plant() { return Plant{TransferFunction{Poly{4.159}, Poly{3.888, 1.0}}, 0.0}; }

// Every series of Table 2 plus exact Pade orders.
std::vector<approx::Approximant> all_series() {
  auto v = approx::table2();
  v.push_back(approx::pade(2, 2));
  v.push_back(approx::pade(3, 3));
  v.push_back(approx::pade(1, 2));
  v.push_back(approx::pade(0, 2));
  return v;
}

// G_dm(z) numerically: the approximant at s = (2/T)(z-1)/(z+1) (Tustin), from lib/approx's doubles.
cd gdm_direct(const approx::Approximant& a, double tau, double T, cd z) {
  const cd s = (2.0 / T) * (z - 1.0) / (z + 1.0);
  return a.num_s(tau)(s) / a.den_s(tau)(s);
}

}  // namespace

TEST(Exact_Decimal, DecimalsAreTakenAsWritten) {
  EXPECT_EQ(exact_decimal(4.159), Rational(4159, 1000));
  EXPECT_EQ(exact_decimal(0.02), Rational(1, 50));
  EXPECT_EQ(exact_decimal(-3.888), Rational(-3888, 1000));
  EXPECT_EQ(parse_rational("1e-3"), Rational(1, 1000));
  EXPECT_EQ(parse_rational("-2.5E2"), Rational(-250));
  EXPECT_EQ(parse_rational("3/4"), Rational(3, 4));
  EXPECT_THROW(parse_rational("1.2.3"), InputError);
  EXPECT_THROW(parse_rational(""), InputError);
  EXPECT_THROW(exact_decimal(std::nan("")), InputError);
  EXPECT_EQ(to_string(Rational(815164, 100000)), "8.15164");
  EXPECT_EQ(to_string(Rational(1, 12)), "1/12");
  EXPECT_EQ(to_string(Rational(-1, 8)), "-0.125");
}

TEST(Exact_RPoly, ArithmeticIsExact) {
  RPoly a(std::vector<Rational>{1, Rational(1, 3)});  // 1 + x/3
  RPoly b(std::vector<Rational>{-1, Rational(1, 3)});
  RPoly p = a * b;  // x^2/9 - 1
  EXPECT_EQ(p, RPoly(std::vector<Rational>{-1, 0, Rational(1, 9)}));
  EXPECT_TRUE((a - a).is_zero());
  EXPECT_EQ(p(Rational(3)), Rational(0));
  EXPECT_EQ(to_string(p), "1/9 tau^2 - 1");
}

TEST(Plant_Euler, MatchesClosedFormOfFirstOrder) {
  // Forward Euler of b/(s + a): b T z^-1 / (1 - (1 - a T) z^-1).
  auto g = discretize_plant(paper_plant(), 0.02, Method::euler);
  ASSERT_EQ(g.num.size(), 2u);
  ASSERT_EQ(g.den.size(), 2u);
  EXPECT_EQ(g.num[0], 0.0);
  EXPECT_DOUBLE_EQ(g.num[1], 4.159 * 0.02);
  EXPECT_DOUBLE_EQ(g.den[1], -(1.0 - 3.888 * 0.02));
  // Exactly: 0.08318 and 0.92224 as rationals.
  auto e = exact_plant(paper_plant(), 0.02, Method::euler);
  EXPECT_EQ(e.num.at(1).at(0), Rational(8318, 100000));
  EXPECT_EQ(e.den.at(1).at(0), Rational(-92224, 100000));
}

TEST(Plant_Zoh, MatchesClosedFormOfFirstOrder) {
  const double a = 3.888, b = 4.159, T = 0.02, p = std::exp(-a * T);
  auto g = discretize_plant(paper_plant(), T, Method::zoh);
  ASSERT_EQ(g.num.size(), 2u);
  EXPECT_NEAR(g.num[0], 0.0, 1e-15);
  EXPECT_NEAR(g.num[1], b / a * (1 - p), 1e-14);
  EXPECT_NEAR(g.den[1], -p, 1e-14);
}

TEST(Plant_Zoh, SecondOrderStepEqualsSampledContinuousStep) {
  // G(s) = 2/((s+1)(s+3)); y(t) = 2/3 - e^{-t} + e^{-3t}/3 for a unit step. ZOH is exact for a held step.
  Plant pl{TransferFunction{Poly{2.0}, Poly{3.0, 4.0, 1.0}}, 0.0};
  const double T = 0.1;
  auto g = discretize_plant(pl, T, Method::zoh);
  ASSERT_EQ(g.den.size(), 3u);
  std::vector<double> y(60, 0.0);
  for (std::size_t n = 0; n < y.size(); ++n) {
    double acc = 0;
    for (std::size_t k = 0; k < g.num.size() && k <= n; ++k) acc += g.num[k];  // x = 1 for n >= 0
    for (std::size_t k = 1; k < g.den.size() && k <= n; ++k) acc -= g.den[k] * y[n - k];
    y[n] = acc;
    const double t = static_cast<double>(n) * T;
    EXPECT_NEAR(y[n], 2.0 / 3 - std::exp(-t) + std::exp(-3 * t) / 3, 1e-12) << n;
  }
}

TEST(Plant_Zoh, DeadTimeMultipleOfTIsADelay) {
  Plant pl = paper_plant();
  pl.dead_time = 0.06;
  auto g = discretize_plant(pl, 0.02, Method::zoh);
  auto g0 = discretize_plant(paper_plant(), 0.02, Method::zoh);
  ASSERT_EQ(g.num.size(), g0.num.size() + 3);
  EXPECT_NEAR(g.num[4], g0.num[1], 1e-15);
  pl.dead_time = 0.05;  // fractional: zoh takes it (modified z-transform, tests/discretize_c2d_test.cpp), euler not
  EXPECT_NO_THROW(discretize_plant(pl, 0.02, Method::zoh));
  EXPECT_THROW(discretize_plant(pl, 0.02, Method::euler), InputError);
}

TEST(Plant_Tustin, IsTheFrequencyWarpedContinuousResponse) {
  // Tustin: H(e^{jwT}) = G(j (2/T) tan(wT/2)) for every w below Nyquist.
  Plant pl{TransferFunction{Poly{1.0, 0.5}, Poly{2.0, 0.3, 1.0}}, 0.0};
  const double T = 0.05;
  auto g = discretize_plant(pl, T, Method::tustin);
  for (double w : {0.1, 1.0, 5.0, 30.0, 60.0}) {
    const cd z = std::polar(1.0, w * T);
    const cd s(0.0, 2.0 / T * std::tan(w * T / 2));
    EXPECT_NEAR(std::abs(g(z) - pl.tf(s)), 0.0, 1e-12) << w;
  }
  EXPECT_NEAR(g.dc_gain(), pl.tf.dc_gain(), 1e-14);
}

TEST(Plant_BackwardDiff, MatchesClosedFormAndBadInputIsRejected) {
  // Backward Euler of b/(s + a): b T / ((1 + a T) - z^-1).
  auto g = discretize_plant(paper_plant(), 0.02, Method::backward_diff);
  EXPECT_NEAR(g.num[0], 4.159 * 0.02 / (1 + 3.888 * 0.02), 1e-15);
  EXPECT_NEAR(g.den[1], -1.0 / (1 + 3.888 * 0.02), 1e-15);
  EXPECT_THROW(discretize_plant(paper_plant(), 0.0, Method::euler), InputError);
  EXPECT_THROW(discretize_plant(paper_plant(), -1.0, Method::zoh), InputError);
  // A pole at s = 2/T makes Tustin non-causal: 1/(s - 100) at T = 0.02.
  Plant bad{TransferFunction{Poly{1.0}, Poly{-100.0, 1.0}}, 0.0};
  EXPECT_THROW(discretize_plant(bad, 0.02, Method::tustin), InputError);
  EXPECT_THROW(method_from_name("fooh"), InputError);
  EXPECT_EQ(method_from_name("bilinear"), Method::tustin);
}

TEST(Predictor_Gdm, IsPalindromicForAllPassSeries) {
  // Eq. (10): for the all-pass forms, num(x) = den(-x) (not Marshall), G_dm(z) = (c z^2 + d z + e)/(e z^2 + d z + c):
  // numerator reversed = denominator.
  for (const char* name : {"pade", "product", "laguerre", "dfr"}) {
    auto p = derive_predictor(approx::series_by_name(name), paper_plant(), 0.02);
    const int n = p.gdm.den.degree();
    ASSERT_EQ(p.gdm.num.degree(), n) << name;
    for (int k = 0; k <= n; ++k) EXPECT_EQ(p.gdm.num.at(k), p.gdm.den.at(n - k)) << name << " k=" << k;
  }
}

TEST(Predictor_Filter, EqualsDirectNumericEvaluationAtRandomZAndTau) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double T = 0.02;
  const Plant pl = paper_plant();
  for (const auto& a : all_series()) {
    for (auto m : {Method::euler, Method::zoh, Method::tustin}) {
      auto p = derive_predictor(a, pl, T, {Method::tustin, m});
      auto f = to_filter(p);
      auto gh = discretize_plant(pl, T, m);
      for (int trial = 0; trial < 20; ++trial) {
        const double tau = 1.5 * U(rng);
        const cd z = std::polar(0.3 + 2.0 * U(rng), 2 * M_PI * U(rng));
        const cd direct = (1.0 - gdm_direct(a, tau, T, z)) * gh(z);
        auto c = evaluate(f, tau);
        cd n = 0, d = 0, q = 1.0 / z, qk = 1.0;
        for (std::size_t k = 0; k < std::max(c.num.size(), c.den.size()); ++k, qk *= q) {
          if (k < c.num.size()) n += c.num[k] * qk;
          if (k < c.den.size()) d += c.den[k] * qk;
        }
        EXPECT_NEAR(std::abs(n / d - direct), 0.0, 1e-9 * (1 + std::abs(direct)))
            << a.name << " " << method_name(m) << " tau=" << tau << " z=" << z;
        // The exact rational function evaluated directly as well.
        EXPECT_NEAR(std::abs(p.sp.eval(z, tau) - direct), 0.0, 1e-9 * (1 + std::abs(direct)));
      }
    }
  }
}

TEST(Predictor_Filter, NumeratorVanishesAtZEqualsOne) {
  // (1 - G_dm(1)) = 0 for a unit-DC-gain series, so the predictor's steady-state output is zero.
  for (const auto& a : all_series()) {
    auto p = derive_predictor(a, paper_plant(), 0.02);
    EXPECT_TRUE(p.num_at_dc.is_zero()) << a.name << ": " << to_string(p.num_at_dc);
    auto c = evaluate(to_filter(p), 0.24);
    double s = 0, mag = 0;
    for (double v : c.num) s += v, mag += std::abs(v);
    EXPECT_NEAR(s, 0.0, 1e-14 * (1 + mag)) << a.name;
  }
}

TEST(Predictor_Filter, DifferenceEquationSettlesToZeroForAStep) {
  // Eq. (12) driven by a constant input: y -> G_sp(1) x = 0, and y[0] = num[0] x = 0 (strictly proper plant).
  auto f = predictor_filter(approx::series_by_name("dfr"), paper_plant(), 0.02);
  auto c = evaluate(f, 0.3);
  std::vector<double> y(3000, 0.0);
  for (std::size_t n = 0; n < y.size(); ++n) {
    double acc = 0;
    for (std::size_t k = 0; k < c.num.size() && k <= n; ++k) acc += c.num[k];
    for (std::size_t k = 1; k < c.den.size() && k <= n; ++k) acc -= c.den[k] * y[n - k];
    y[n] = acc;
  }
  EXPECT_EQ(y[0], 0.0);
  EXPECT_GT(std::abs(y[20]), 1e-3);  // it does respond during the transient
  EXPECT_NEAR(y.back(), 0.0, 1e-9);
}

TEST(Predictor_Filter, CommonDenominatorIsPositiveForTable2) {
  for (const auto& a : all_series()) {
    auto f = predictor_filter(a, paper_plant(), 0.02);
    ASSERT_FALSE(f.den.empty());
    EXPECT_DOUBLE_EQ(f.den[0](0.0), 1.0) << a.name;  // lowest tau-coefficient normalised to 1
    for (double tau = 0; tau <= 5.0; tau += 0.01) EXPECT_GT(f.den[0](tau), 0.0) << a.name << " " << tau;
  }
}

TEST(Predictor_Exact, PadeOrdersAreExactRationals) {
  auto p = derive_predictor(approx::pade(2, 2), paper_plant(), 0.02);
  EXPECT_EQ(p.series_den, RPoly(std::vector<Rational>{1, Rational(1, 2), Rational(1, 12)}));
  EXPECT_EQ(p.series_num, RPoly(std::vector<Rational>{1, Rational(-1, 2), Rational(1, 12)}));
  // Table 2's Pade keeps the printed 0.0833.
  auto q = derive_predictor(approx::series_by_name("pade"), paper_plant(), 0.02);
  EXPECT_EQ(q.series_den.at(2), Rational(833, 10000));
}

TEST(Predictor_BadInput, OneClearError) {
  const auto dfr = approx::series_by_name("dfr");
  auto f = predictor_filter(dfr, paper_plant(), 0.02);
  EXPECT_THROW(evaluate(f, -0.1), InputError);
  EXPECT_THROW(evaluate(f, std::nan("")), InputError);
  EXPECT_THROW(predictor_filter(dfr, paper_plant(), 0.0), InputError);
  EXPECT_THROW(predictor_filter(dfr, paper_plant(), -0.02), InputError);
  EXPECT_THROW(derive_predictor(dfr, paper_plant(), 0.02, {Method::zoh, Method::euler}), InputError);
  approx::Approximant zero{"z", approx::SeriesId::user, Poly{1.0}, Poly{}};
  EXPECT_THROW(predictor_filter(zero, paper_plant(), 0.02), InputError);
  approx::Approximant noconst{"nc", approx::SeriesId::user, Poly{0.0, 1.0}, Poly{0.0, 1.0}};
  EXPECT_THROW(predictor_filter(noconst, paper_plant(), 0.02), InputError);
  // An unstable user series whose common denominator vanishes at a positive tau: den(x) = 1 - x.
  approx::Approximant unst{"u", approx::SeriesId::user, Poly{1.0}, Poly{1.0, -1.0}};
  auto fu = predictor_filter(unst, paper_plant(), 0.02);
  // Tustin: den[0](tau) = 1 - (2/T) tau vanishes at tau = T/2.
  EXPECT_THROW(evaluate(fu, 0.01), InputError);
  EXPECT_NO_THROW(evaluate(fu, 0.02));
  try {
    evaluate(f, -0.1);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tau must be >= 0"), std::string::npos);
  }
}

// The paper's printed eq. (11) (published numbers as a parametrised check of the paper, not of the code: the
// code is checked above against direct evaluation). With G_hat = 0.0831/(z - 0.92) as printed, the derivation
// reproduces f, h, i, j to the printed digits, and finds g = -f where the paper prints g = f (docs/paper-errata.md).
struct PrintedEq11 {
  const char* series;
  double scale;                       // the paper's common factor (3 for Pade: denominator 2500 t^2 + 150 t + 3)
  std::vector<double> D, f, h, i, j;  // ascending in t_m
};

class Predictor_Paper : public ::testing::TestWithParam<PrintedEq11> {};

TEST_P(Predictor_Paper, PrintedCoefficientsOfEq11ExceptTheSignOfG) {
  const auto& P = GetParam();
  const QRational ghat = exact_discrete_tf({0.0831}, {1.0, -0.92});
  auto p = derive_predictor(approx::series_by_name(P.series), ghat, 0.02);
  auto check = [&](const RPoly& got, const std::vector<double>& printed, const char* what) {
    for (std::size_t k = 0; k < printed.size(); ++k)
      EXPECT_NEAR(P.scale * to_double(got.at(static_cast<int>(k))), printed[k], 5e-3 * (1 + std::abs(printed[k])))
          << P.series << " " << what << " t^" << k;
  };
  check(p.sp.den.at(0), P.D, "D");
  check(p.sp.num.at(1), P.f, "f");
  check(p.sp.den.at(1), P.h, "h");
  check(p.sp.den.at(2), P.i, "i");
  check(p.sp.den.at(3), P.j, "j");
  EXPECT_TRUE(p.sp.num.at(2).is_zero());
  EXPECT_EQ(p.sp.num.at(3), RPoly::constant(-1) * p.sp.num.at(1));  // g = -f, not the printed g = f
}

INSTANTIATE_TEST_SUITE_P(Eq11, Predictor_Paper,
                         ::testing::Values(PrintedEq11{"dfr",
                                                       1.0,
                                                       {1.0, 49.0, 954.0},
                                                       {0.0, 8.1438},
                                                       {1.08, -45.080, -2785.68},
                                                       {-0.84, -49.0, 2709.36},
                                                       {-0.92, 45.080, -877.68}},
                                           PrintedEq11{"pade(2,2)",
                                                       3.0,
                                                       {3.0, 150.0, 2500.0},
                                                       {0.0, 24.93},
                                                       {3.24, -138.0, -7300.0},
                                                       {-2.52, -150.0, 7100.0},
                                                       {-2.76, 138.0, -2300.0}}),
                         [](const auto& info) { return std::string(info.param.series) == "dfr" ? "dfr" : "pade22"; });
