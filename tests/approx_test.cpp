// lib/approx: Table 2, exact ISE (checked against closed forms, Gauss-Legendre quadrature of a residue
// formula, and an independent realisation in s), stability, phase error, fitting, Table 3 comparison.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "wncs/approx/compare.hpp"
#include "wncs/approx/fit.hpp"
#include "wncs/approx/ise.hpp"
#include "wncs/approx/series.hpp"
#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"

using namespace wncs;
using namespace wncs::approx;

namespace {

// The unit-step response by partial fractions (independent of the state-space route):
// y(t) = 1 + sum_i num(r_i) / (r_i den'(r_i)) e^{r_i t / tau}, r_i the (distinct) roots of den(x).
struct Residues {
  std::vector<std::complex<double>> r, k;
  double dc;
  explicit Residues(const Approximant& a) : dc(a.num(0.0) / a.den(0.0)) {
    r = a.den.roots();
    const Poly d = a.den.derivative();
    for (const auto& ri : r) k.push_back(a.num(ri) / (ri * d(ri)));
  }
  double y(double t, double tau) const {
    std::complex<double> s = dc;
    for (std::size_t i = 0; i < r.size(); ++i) s += k[i] * std::exp(r[i] * (t / tau));
    return s.real();
  }
};

// Composite 8-point Gauss-Legendre quadrature of f over [a, b] with `panels` panels.
template <class F>
double gauss(F f, double a, double b, int panels) {
  static const double x[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                              0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
  static const double w[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                              0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  const double h = (b - a) / panels;
  double s = 0;
  for (int p = 0; p < panels; ++p) {
    const double c = a + (p + 0.5) * h;
    for (int i = 0; i < 8; ++i) s += w[i] * f(c + 0.5 * h * x[i]);
  }
  return s * 0.5 * h;
}

// ISE by quadrature up to `horizon` (or to where the tail is below 1e-18 for a stable series), with the
// step response from partial fractions, or (Laguerre's double pole) its closed form 1 - 16 t' e^{-4 t'}.
double quadrature_ise(const Approximant& a, double tau, std::optional<double> horizon = {}) {
  const Residues res(a);
  const bool laguerre = a.name == "laguerre";
  auto y = [&](double t) { return laguerre ? 1.0 - 16.0 * (t / tau) * std::exp(-4.0 * t / tau) : res.y(t, tau); };
  double end = 0;
  if (horizon) {
    end = *horizon;
  } else {
    double slowest = 1e300;
    for (const auto& r : res.r) slowest = std::min(slowest, -r.real());
    end = tau + tau * 25.0 / slowest;  // error^2 ~ e^{-2 slowest t / tau}: e^{-50} ~ 2e-22
  }
  auto e2 = [&](double t) {
    const double e = y(t) - (t >= tau ? 1.0 : 0.0);
    return e * e;
  };
  const double h0 = std::min(tau, end);
  double s = gauss(e2, 0.0, h0, 200);
  if (end > tau) s += gauss(e2, tau, end, std::max(400, static_cast<int>(40 * (end - tau) / tau)));
  return s;
}

std::vector<Approximant> stable_series() {
  std::vector<Approximant> v;
  for (const auto& a : table2())
    if (a.name != "marshall") v.push_back(a);
  v.push_back(pade(1, 1));
  v.push_back(pade(3, 3));
  v.push_back(pade(2, 3));
  v.push_back(pade(0, 4));
  v.push_back(pade(6, 6));
  return v;
}

}  // namespace

TEST(Approx_Table2, EverySeriesHasUnitDcGainAndIsProper) {
  std::vector<Approximant> all(table2().begin(), table2().end());
  for (int m = 0; m <= 5; ++m)
    for (int n = std::max(1, m); n <= 6; ++n) all.push_back(pade(m, n));
  all.push_back(series_by_name("ise2"));
  for (const auto& a : all) {
    EXPECT_NEAR(analyse(a).dc_gain, 1.0, 1e-15) << a.name;
    EXPECT_LE(a.num.degree(), a.den.degree()) << a.name;
  }
  EXPECT_EQ(table2().size(), 6u);
}

TEST(Approx_Table2, MarshallIsMarginalAndTheOthersStable) {
  for (const auto& a : table2()) {
    const Analysis an = analyse(a);
    EXPECT_EQ(an.stability, a.name == "marshall" ? Stability::marginal : Stability::stable) << a.name;
    EXPECT_EQ(an.all_pass, a.name != "marshall" && a.name != "paynter") << a.name;
    // poles are the roots of den: den(p) == 0
    for (const auto& p : an.poles) EXPECT_LT(std::abs(a.den(p)), 1e-12) << a.name;
  }
}

TEST(Approx_Pade, MatchesTheTaylorSeriesOfExpMinusX) {
  // num(x) - e^{-x} den(x) = O(x^{m+n+1}): the first m+n+1 Taylor coefficients vanish.
  for (auto [m, n] : std::vector<std::pair<int, int>>{{1, 1}, {2, 2}, {1, 3}, {3, 3}, {4, 2}}) {
    const Approximant a = pade(m, n);
    for (int k = 0; k <= m + n; ++k) {
      double ck = k < static_cast<int>(a.num.c.size()) ? a.num.c[static_cast<std::size_t>(k)] : 0.0;
      for (int j = 0; j <= k; ++j) {
        const double ek = ((k - j) % 2 ? -1.0 : 1.0) / std::tgamma(k - j + 1.0);
        const double dj = j < static_cast<int>(a.den.c.size()) ? a.den.c[static_cast<std::size_t>(j)] : 0.0;
        ck -= ek * dj;
      }
      EXPECT_NEAR(ck, 0.0, 1e-13) << a.name << " k=" << k;
    }
  }
}

TEST(Approx_Ise, FirstOrderPadeMatchesItsClosedForm) {
  // (1 - x/2)/(1 + x/2): y(t) = 1 - 2 e^{-2t/tau}. Head: int_0^tau y^2 = tau (1 - 2(1 - e^-2) + (1 - e^-4)/... )
  const Approximant a = pade(1, 1);
  for (double tau : {0.04, 0.3, 1.0, 7.0}) {
    const double head = tau * (1.0 - 2.0 * (1.0 - std::exp(-2.0)) + (1.0 - std::exp(-4.0)));
    const double tail = tau * std::exp(-4.0);  // int_tau^inf 4 e^{-4t/tau} dt
    const IseResult r = ise(a, tau);
    ASSERT_TRUE(r.value.has_value());
    EXPECT_NEAR(r.head, head, 1e-13 * tau);
    EXPECT_NEAR(*r.value, head + tail, 1e-13 * tau);
  }
}

TEST(Approx_Ise, MarshallFiniteHorizonMatchesItsClosedForm) {
  // (1 - x^2/16)/(1 + x^2/16): y(t) = 1 - 2 cos(w t), w = 4 / tau; the error never decays.
  const Approximant a = series_by_name("marshall");
  for (double tau : {0.04, 0.24, 1.0}) {
    for (double h : {0.5 * tau, 3.0, 20.0}) {
      const double w = 4.0 / tau, h0 = std::min(h, tau);
      double want = 3.0 * h0 - 4.0 * std::sin(w * h0) / w + std::sin(2 * w * h0) / w;
      if (h > tau) want += 2.0 * (h - tau) + (std::sin(2 * w * h) - std::sin(2 * w * tau)) / w;
      IseOptions o;
      o.horizon = h;
      const IseResult r = ise(a, tau, o);
      ASSERT_TRUE(r.value.has_value());
      EXPECT_NEAR(*r.value, want, 1e-9 * want) << "tau=" << tau << " h=" << h;
    }
    const IseResult inf = ise(a, tau);
    EXPECT_FALSE(inf.value.has_value());
    EXPECT_EQ(inf.stability, Stability::marginal);
    EXPECT_NE(inf.reason.find("imaginary axis"), std::string::npos) << inf.reason;
    ASSERT_TRUE(inf.finite_value.has_value());
    EXPECT_EQ(inf.finite_horizon, IseOptions{}.fallback_horizon);
  }
}

TEST(Approx_Ise, AgreesWithFineQuadrature) {
  for (const auto& a : stable_series())
    for (double tau : {0.04, 0.24, 1.0}) {
      const IseResult r = ise(a, tau);
      ASSERT_TRUE(r.value.has_value()) << a.name;
      const double q = quadrature_ise(a, tau);
      EXPECT_NEAR(*r.value, q, 1e-10 * q) << a.name << " tau=" << tau;
      EXPECT_LT(r.lyapunov_residual, 1e-10) << a.name;
    }
}

TEST(Approx_Ise, FiniteHorizonAgreesWithQuadratureAndConvergesToTheInfiniteOne) {
  for (const auto& a : stable_series()) {
    const double tau = 0.24;
    for (double h : {0.1, 0.5, 2.0}) {
      IseOptions o;
      o.horizon = h;
      const IseResult r = ise(a, tau, o);
      ASSERT_TRUE(r.value.has_value());
      const double q = quadrature_ise(a, tau, h);
      EXPECT_NEAR(*r.value, q, 1e-10 * q) << a.name << " h=" << h;
    }
    IseOptions far;
    far.horizon = 200.0;
    EXPECT_NEAR(*ise(a, tau, far).value, *ise(a, tau).value, 1e-11) << a.name;
  }
}

TEST(Approx_Ise, AnyHorizonIsExactOrRefused) {
  // --horizon 1e15 gave a negative ISE for pade (the doubling of e^{F l} over 2^55 pieces lost
  // every digit) and 1e308 an int overflow. The reference is the quadrature of the step error up to
  // where its tail is below 1e-18 (quadrature_ise above), independent of both Van Loan and Lyapunov.
  for (const auto& a : stable_series()) {
    const double q = quadrature_ise(a, 1.0);
    for (double h : {1e3, 1e15, 1e300, 1.7e308}) {
      IseOptions o;
      o.horizon = h;
      const IseResult r = ise(a, 1.0, o);
      ASSERT_TRUE(r.value.has_value()) << a.name << " h=" << h << ": " << r.reason;
      EXPECT_NEAR(*r.value, q, 1e-9 * q) << a.name << " h=" << h;
      EXPECT_EQ(r.horizon, h);
    }
  }
  // Marshall is marginal: its ISE grows with h; over a horizon too long to integrate exactly it is refused.
  IseOptions o;
  o.horizon = 1e15;
  const IseResult m = ise(series_by_name("marshall"), 1.0, o);
  EXPECT_FALSE(m.value.has_value());
  EXPECT_NE(m.reason.find("too long"), std::string::npos) << m.reason;
  o.horizon = 1e308;
  o.fallback_horizon = 1e308;
  const IseResult mf = ise(series_by_name("marshall"), 1.0, o);
  EXPECT_FALSE(mf.value.has_value());
  o.horizon.reset();
  const IseResult fb = ise(series_by_name("marshall"), 1.0, o);
  EXPECT_FALSE(fb.finite_value.has_value());  // no inexact fallback value either
}

TEST(Approx_Ise, ScalesLinearlyInTau) {
  // ISE(tau) = tau ISE(1) for every scale-free series (time scaling t -> t / tau). The left side is
  // computed from G(s) with its coefficients formed in s (num_s, den_s), not from the scaled realisation.
  for (const auto& a : stable_series()) {
    const double one = *ise(a, 1.0).value;
    for (double tau : {0.02, 0.04, 0.24, 3.0}) {
      const IseResult r = ise(TransferFunction{a.num_s(tau), a.den_s(tau)}, tau);
      ASSERT_TRUE(r.value.has_value()) << a.name;
      EXPECT_NEAR(*r.value, tau * one, 1e-8 * tau * one) << a.name << " tau=" << tau;
    }
  }
}

TEST(Approx_Ise, ZeroDelayIsExact) {
  for (const auto& a : table2()) {
    const IseResult r = ise(a, 0.0);
    ASSERT_TRUE(r.value.has_value());
    EXPECT_EQ(*r.value, 0.0);
  }
}

TEST(Approx_Ise, UnstableSeriesHasNoInfiniteHorizonValue) {
  const Approximant bad{"rhp", SeriesId::user, Poly{1.0}, Poly{1.0, -0.5, 0.1}};
  const IseResult r = ise(bad, 0.5);
  EXPECT_EQ(r.stability, Stability::unstable);
  EXPECT_FALSE(r.value.has_value());
  EXPECT_NE(r.reason.find("unstable"), std::string::npos);
  ASSERT_TRUE(r.finite_value.has_value());
  EXPECT_GT(*r.finite_value, 0.0);
  // Over a horizon where e^{t Re p} overflows: no value, a reason, no NaN.
  IseOptions o;
  o.horizon = 1e6;
  const IseResult big = ise(bad, 0.5, o);
  EXPECT_FALSE(big.value.has_value());
  EXPECT_NE(big.reason.find("overflows"), std::string::npos);
}

TEST(Approx_Ise, BadInputThrows) {
  const Approximant a = series_by_name("dfr");
  EXPECT_THROW(ise(a, -0.1), InputError);
  EXPECT_THROW(ise(a, std::nan("")), InputError);
  IseOptions o;
  o.horizon = 0.0;
  EXPECT_THROW(ise(a, 0.1, o), InputError);
  o.horizon = -1.0;
  EXPECT_THROW(ise(a, 0.1, o), InputError);
  IseOptions f;
  f.fallback_horizon = 0.0;
  EXPECT_THROW(ise(a, 0.1, f), InputError);
  EXPECT_THROW(realise(TransferFunction{Poly{1.0, 1.0, 1.0}, Poly{1.0, 1.0}}), InputError);
  EXPECT_THROW(realise(TransferFunction{Poly{1.0}, Poly{}}), InputError);
  try {
    ise(a, -0.1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tau must be"), std::string::npos) << e.what();
  }
}

TEST(Approx_StepResponse, AgreesWithPartialFractions) {
  for (const auto& a : stable_series()) {
    if (a.name == "laguerre") {  // a double pole: y(t) = 1 - 16 t' e^{-4 t'}, t' = t / tau
      const auto y = step_response(a, 0.5, {0.0, 0.2, 1.0});
      for (auto [i, t] : std::vector<std::pair<int, double>>{{0, 0.0}, {1, 0.2}, {2, 1.0}})
        EXPECT_NEAR(y[static_cast<std::size_t>(i)], 1.0 - 16.0 * (t / 0.5) * std::exp(-4.0 * t / 0.5), 1e-12);
      continue;
    }
    const Residues res(a);
    std::vector<double> t{0.0, 0.01, 0.1, 0.3, 0.7, 1.5, 4.0};
    const auto y = step_response(a, 0.5, t);
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] == 0.0 && a.num.degree() == a.den.degree()) {
        // y(0+) = num_m / den_n (the feedthrough); the residue sum gives the same at t = 0.
        EXPECT_NEAR(y[i], a.num.lead() / a.den.lead(), 1e-9) << a.name;
      }
      EXPECT_NEAR(y[i], res.y(t[i], 0.5), 1e-10) << a.name << " t=" << t[i];
    }
  }
}

TEST(Approx_Frequency, AllPassHasUnitGainAndPadePhaseMatchesItsClosedForm) {
  std::vector<double> x;
  for (int i = 0; i <= 300; ++i) x.push_back(0.01 * i);
  for (const auto& a : table2()) {
    const FrequencyError fe = frequency_error(a, x);
    ASSERT_EQ(fe.phase_err.size(), x.size());
    EXPECT_EQ(fe.phase_err[0], 0.0);
    if (analyse(a).all_pass) {
      for (double g : fe.gain) EXPECT_NEAR(g, 1.0, 1e-12) << a.name;
    }
  }
  // Pade(2,2): arg G(jx) = -2 atan((x/2) / (1 - x^2/12)), continuous below x = sqrt(12).
  const FrequencyError fe = frequency_error(pade(2, 2), x);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double want = -2.0 * std::atan2(x[i] / 2.0, 1.0 - x[i] * x[i] / 12.0) + x[i];
    EXPECT_NEAR(fe.phase_err[i], want, 1e-12) << x[i];
  }
  // Phase error of Pade(2,2) is x^5/720 + O(x^7) (series of -2 atan(..) + x).
  const FrequencyError small = frequency_error(pade(2, 2), {0.05});
  EXPECT_NEAR(small.phase_err[0], std::pow(0.05, 5) / 720.0, 1e-2 * std::pow(0.05, 5) / 720.0);
}

TEST(Approx_Frequency, PhaseBandwidthSolvesThePadeClosedForm) {
  // Pade(2,2): phase error x - 2 atan((x/2)/(1 - x^2/12)) is increasing; solve it = 5 deg by bisection here.
  const double tol = 5.0 * std::numbers::pi / 180.0;
  auto err = [](double x) { return x - 2.0 * std::atan2(x / 2.0, 1.0 - x * x / 12.0); };
  double lo = 0.1, hi = 3.0;
  for (int i = 0; i < 100; ++i) (err(0.5 * (lo + hi)) < tol ? lo : hi) = 0.5 * (lo + hi);
  const auto bw = phase_bandwidth(pade(2, 2), tol);
  ASSERT_TRUE(bw.has_value());
  EXPECT_NEAR(*bw, lo, 1e-9);
  // Marshall: arg G = 0 below w tau = 4, so the error is w tau itself.
  EXPECT_NEAR(*phase_bandwidth(series_by_name("marshall"), tol), tol, 1e-9);
  // Higher Pade orders track the delay to higher frequencies.
  EXPECT_GT(*phase_bandwidth(pade(4, 4), tol), *bw);
  EXPECT_THROW(phase_bandwidth(pade(2, 2), 0.0), InputError);
}

TEST(Approx_Fit, AllPassOptimumBeatsEveryTable2SeriesAndIsAStationaryPoint) {
  const FitResult r = fit();
  EXPECT_EQ(r.approximant.name, "ise2");
  EXPECT_LT(r.ise, r.start_ise);
  EXPECT_LT(r.gradient_norm, 1e-5);
  EXPECT_NEAR(*ise(r.approximant, 1.0).value, r.ise, 1e-14);
  for (const auto& a : table2()) {
    const IseResult t = ise(a, 1.0);
    if (t.value) {
      EXPECT_LT(r.ise, *t.value) << a.name;
    }
  }
  // Perturbing the optimum in any direction increases the ISE.
  for (std::size_t i = 0; i < r.params.size(); ++i)
    for (double d : {-1e-3, 1e-3}) {
      auto p = r.params;
      p[i] += d;
      const Approximant q{"q", SeriesId::fitted, Poly{1.0, -p[0], p[1]}, Poly{1.0, p[0], p[1]}};
      EXPECT_GT(*ise(q, 1.0).value, r.ise);
    }
  EXPECT_TRUE(analyse(r.approximant).all_pass);
}

TEST(Approx_Fit, IsDeterministicAndCachedBehindSeriesByName) {
  const Approximant a = series_by_name("ise2"), b = series_by_name("ise2");
  EXPECT_EQ(a.num, b.num);
  EXPECT_EQ(a.den, b.den);
  const FitResult r = fit();
  EXPECT_EQ(a.num, r.approximant.num);
  EXPECT_EQ(a.id, SeriesId::fitted);
}

TEST(Approx_Fit, GeneralFormIsAtLeastAsGoodAsItsSubfamilies) {
  FitOptions g;
  g.all_pass = false;
  g.m = 2;
  g.n = 2;
  const FitResult general = fit(g);
  EXPECT_LE(general.ise, fit().ise * (1 + 1e-9));  // the all-pass form is a special case
  EXPECT_LE(general.ise, general.start_ise);
  EXPECT_EQ(analyse(general.approximant).stability, Stability::stable);
  EXPECT_NEAR(analyse(general.approximant).dc_gain, 1.0, 1e-15);
  EXPECT_EQ(series_by_name("ise(2,2)").name, "ise(2,2)");
  FitOptions bad;
  bad.n = 9;
  EXPECT_THROW(fit(bad), InputError);
  bad.n = 2;
  bad.all_pass = false;
  bad.m = 3;
  EXPECT_THROW(fit(bad), InputError);
}

TEST(Approx_SeriesByName, UserSeriesAndErrors) {
  const Config ok = Config::from_string("[approx.series.mine]\nnum = [1.0, -0.5]\nden = [1.0, 0.5]\n", "t.toml");
  const Approximant a = series_by_name("mine", &ok);
  EXPECT_NEAR(*ise(a, 1.0).value, *ise(pade(1, 1), 1.0).value, 1e-14);
  EXPECT_THROW(series_by_name("nope"), InputError);
  const Config zero = Config::from_string("[approx.series.z]\nnum = [1.0]\nden = [0.0]\n", "t.toml");
  EXPECT_THROW(series_by_name("z", &zero), InputError);
  const Config malformed = Config::from_string("[approx.series.m]\nnum = [1.0]\n", "t.toml");
  EXPECT_THROW(series_by_name("m", &malformed), InputError);
  const Config dc = Config::from_string("[approx.series.d]\nnum = [2.0]\nden = [1.0, 1.0]\n", "t.toml");
  EXPECT_THROW(series_by_name("d", &dc), InputError);
  try {
    series_by_name("nope");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dfr"), std::string::npos);
  }
}

TEST(Approx_Compare, Table3WithPaperValuesRatiosAveragesAndRanking) {
  const CompareResult c = compare(CompareOptions{});
  ASSERT_EQ(c.rows.size(), 6u);
  for (const auto& row : c.rows) {
    ASSERT_EQ(row.cells.size(), 3u);
    double sum = 0;
    for (const auto& cell : row.cells) {
      ASSERT_TRUE(cell.paper.has_value()) << row.approximant.name;
      ASSERT_TRUE(cell.ratio.has_value());
      const double v = cell.ise.value ? *cell.ise.value : *cell.ise.finite_value;
      EXPECT_NEAR(*cell.ratio, v / *cell.paper, 1e-15);
      sum += v;
    }
    const auto avg = row.average ? row.average : row.average_finite;
    ASSERT_TRUE(avg.has_value());
    EXPECT_NEAR(*avg, sum / 3.0, 1e-15);
    EXPECT_EQ(row.average.has_value(), row.approximant.name != "marshall");
    ASSERT_TRUE(row.paper_rank.has_value());
  }
  // Ranks are a permutation, ordered by the average; Marshall (no infinite-horizon ISE) last.
  std::vector<int> seen(7, 0);
  for (const auto& row : c.rows) ++seen[static_cast<std::size_t>(row.rank)];
  for (int k = 1; k <= 6; ++k) EXPECT_EQ(seen[static_cast<std::size_t>(k)], 1);
  for (const auto& a : c.rows)
    for (const auto& b : c.rows)
      if (a.average && b.average && *a.average < *b.average) {
        EXPECT_LT(a.rank, b.rank);
      }
  for (const auto& row : c.rows)
    if (row.approximant.name == "marshall") {
      EXPECT_EQ(row.rank, 6);
    }
  // The published ranking is DFR first; the exact one is checked against the computed averages above.
  bool same = true;
  for (const auto& row : c.rows) same = same && row.rank == *row.paper_rank;
  EXPECT_EQ(c.ranking_differs, !same);
}

TEST(Approx_Compare, BadInput) {
  CompareOptions o;
  o.taus = {-0.1};
  EXPECT_THROW(compare(o), InputError);
  o.taus = {};
  EXPECT_THROW(compare(o), InputError);
  o.taus = {0.1};
  o.series = {"dfr", "bogus"};
  EXPECT_THROW(compare(o), InputError);
}
