// lib/loop: the sampled closed loop and its analyses (moved here with margin.* from lib/sim).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <random>
#include <string>

#include "wncs/approx/series.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/poly.hpp"
#include "wncs/discretize/plant.hpp"
#include "wncs/discretize/predictor.hpp"
#include "wncs/discretize/stepper.hpp"
#include "wncs/loop/closed_loop.hpp"
#include "wncs/loop/constant.hpp"
#include "wncs/loop/jump.hpp"
#include "wncs/loop/margin.hpp"
#include "wncs/sim/loop.hpp"

namespace {

using namespace wncs;
using namespace wncs::loop;
using wncs::sim::PredictorKind;
using wncs::sim::SimOptions;

// A run from settings by name (the library takes the Design and RunOptions).
wncs::sim::SimResult simulate_settings(const System& sys, const SimOptions& o) {
  return wncs::sim::simulate(wncs::sim::make_design(sys, o), wncs::sim::run_options(o));
}

System paper() { return system_from_config(Config::builtin_default()); }

SimOptions constant_delay(double rtt, PredictorKind p, double duration = 20.0) {
  SimOptions o;
  o.predictor = p;
  o.network = sim::parse_delay_spec("constant:" + std::to_string(rtt));
  o.duration = duration;
  o.setpoint = 100.0;
  return o;
}

TEST(SampledLoopMargin_Characteristic, RootsSatisfyTheLoopEquation) {
  // Independent check of the characteristic polynomial: at each root z, 1 + C(z) G(z) z^-d = 0 with
  // G(z) the ZOH of b/(s + a) in closed form and C(z) = Kp + Ki/(z - 1) (eq. (3)).
  System sys = paper();
  const double a = 3.888, k = 4.159, T = sys.T;
  const double p = std::exp(-a * T), g = k / a * (1 - p);
  for (int d : {0, 1, 5, 12}) {
    Poly cp(sampled_loop_characteristic(sys, d));
    for (auto z : cp.roots()) {
      std::complex<double> C = sys.pi.kp + sys.pi.ki / (z - 1.0), G = g / (z - p);
      std::complex<double> r = 1.0 + C * G * std::pow(z, -d);
      EXPECT_LT(std::abs(r), 1e-6) << "d = " << d << " z = " << z;
    }
  }
}

TEST(SampledLoopMargin_Paper, BoundaryIsWhereTheSpectralRadiusCrossesOne) {
  auto m = sampled_loop_margin(paper());
  ASSERT_GE(m.max_stable_delay_samples, 1);
  EXPECT_FALSE(m.limited);
  ASSERT_EQ(m.spectral_radius.size(), static_cast<std::size_t>(m.max_stable_delay_samples) + 2);
  EXPECT_LT(m.spectral_radius[static_cast<std::size_t>(m.max_stable_delay_samples)], 1.0);
  EXPECT_GE(m.spectral_radius.back(), 1.0);
  EXPECT_DOUBLE_EQ(m.tau_crit, m.max_stable_delay_samples * 0.02);
  // Far below the DDE (16) value: eq. (3) sums per sample, so the continuous integral gain is Ki/T.
  double dde_paper = continuous_delay_margin(paper().plant, 1.69, 0.1488);
  EXPECT_NEAR(dde_paper, 0.369, 0.01);  // section 5's t_crit, from the frequency-domain crossing
  double dde_ki_over_t = continuous_delay_margin(paper().plant, 1.69, 0.1488 / 0.02);
  EXPECT_LT(m.tau_crit, dde_paper);
  EXPECT_LT(std::abs(m.tau_crit - dde_ki_over_t), 0.03 + 0.02);  // within a ZOH half-sample + one sample
}

TEST(SampledLoopMargin_Limit, ApproachesTheContinuousMarginWithKiOverTAsTShrinks) {
  // Same continuous PI (kp, ki_c = 7.44/s) sampled ever faster: the sampled critical delay tends to the
  // continuous delay margin (a different algorithm: gain-crossover phase), the gap bounded by a multiple of T.
  System sys = paper();
  const double ki_c = 0.1488 / 0.02;
  double cont = continuous_delay_margin(sys.plant, sys.pi.kp, ki_c);
  for (double T : {0.02, 0.005, 0.0025}) {
    sys.T = T;
    sys.pi.ki = ki_c * T;
    auto m = sampled_loop_margin(sys, 5000);
    double gap = std::abs(m.tau_crit + T / 2 - cont);
    EXPECT_LT(gap, 1.5 * T) << "T = " << T;  // tau_crit is quantised to whole samples
  }
}

TEST(Simulator_ConstantDelay, AgreesWithTheSampledLoopAnalysis) {
  System sys = paper();
  auto m = sampled_loop_margin(sys);
  const int d = m.max_stable_delay_samples;
  // A constant RTT in ((d-1)T, dT] acts as d whole samples (the plant applies drives at its ticks).
  auto stable = simulate_settings(sys, constant_delay((d - 0.5) * sys.T, PredictorKind::none, 30.0));
  auto unstable = simulate_settings(sys, constant_delay((d + 0.5) * sys.T, PredictorKind::none, 30.0));
  EXPECT_TRUE(stable.metrics.stable) << "d = " << d << " p2p " << stable.metrics.tail_peak_to_peak;
  EXPECT_FALSE(unstable.metrics.stable) << "d + 1 = " << d + 1 << " p2p " << unstable.metrics.tail_peak_to_peak;
  EXPECT_TRUE(unstable.metrics.oscillating);
  // The estimator measures ceil(RTT / T) T: the hold at the plant is part of the round trip.
  EXPECT_NEAR(stable.trace.rtt.back(), d * sys.T, 1e-6);
}

TEST(Simulator_Predictor, AspSteadyStateErrorVanishesWithConstantDelayBeyondTheMargin) {
  // Beyond the no-predictor margin, the ASP must still settle on r: its output tends to zero in steady
  // state (otherwise e2 = r - y_d - y would leave an offset y).
  System sys = paper();
  auto m = sampled_loop_margin(sys);
  auto r = simulate_settings(sys, constant_delay((m.max_stable_delay_samples + 4.5) * sys.T, PredictorKind::asp, 30.0));
  EXPECT_TRUE(r.metrics.stable);
  EXPECT_LT(std::abs(r.metrics.steady_state_error), 1.0);
  auto none =
      simulate_settings(sys, constant_delay((m.max_stable_delay_samples + 4.5) * sys.T, PredictorKind::none, 30.0));
  EXPECT_FALSE(none.metrics.stable);
}

// ---- analyze loop: the state-space loop against the characteristic polynomial built from transfer functions.

std::vector<double> pmul(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> r(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) r[i + j] += a[i] * b[j];
  return r;
}
std::vector<double> padd(std::vector<double> a, const std::vector<double>& b) {
  if (b.size() > a.size()) a.resize(b.size(), 0.0);
  for (std::size_t i = 0; i < b.size(); ++i) a[i] += b[i];
  return a;
}
std::vector<double> shift(const std::vector<double>& a, int d) {
  std::vector<double> r(static_cast<std::size_t>(d), 0.0);
  r.insert(r.end(), a.begin(), a.end());
  return r;
}

/// Nonzero roots in z of the closed loop from polynomial algebra in q = z^-1, written independently of
/// lib/loop's state space: G = B/A (ZOH), C = (Kp + (Ki - Kp) q)/(1 - q) (eq. (3): u = Kp e + Ki sum_{i<n} e),
/// the predictor N/M as the runtime steps it (y_sp(k+1) = (b0 + b1) u(k) + b2 u(k-1) + ... - a1 y_sp(k) ...);
/// u = C (r - q^d G u - (N/M) u)  =>  (1 - q) A M + (Kp + (Ki - Kp) q) (q^d B M + N A) = 0.
std::vector<std::complex<double>> poly_roots(const System& sys, int d, const std::vector<double>& N,
                                             const std::vector<double>& M) {
  auto g = discretize::discretize_plant(sys.plant, sys.T, discretize::Method::zoh);
  const double kp = sys.pi.kp, ki = sys.pi.ki;
  auto ch =
      padd(pmul(pmul({1.0, -1.0}, g.den), M), pmul({kp, ki - kp}, padd(shift(pmul(g.num, M), d), pmul(N, g.den))));
  while (!ch.empty() && std::abs(ch.back()) < 1e-300) ch.pop_back();
  // q-polynomial c0 + c1 q + ... + cn q^n = 0 with q = 1/z  <=>  c0 z^n + ... + cn = 0 (ascending: reversed).
  std::vector<double> z_asc(ch.rbegin(), ch.rend());
  std::vector<std::complex<double>> out;
  for (auto r : Poly(z_asc).roots())
    if (std::abs(r) > 1e-6) out.push_back(r);
  return out;
}

void expect_roots_are_poles(const std::vector<std::complex<double>>& roots,
                            const std::vector<std::complex<double>>& eig, const std::string& what) {
  ASSERT_FALSE(roots.empty()) << what;
  double rho_poly = 0, rho_eig = 0;
  for (auto r : roots) {
    rho_poly = std::max(rho_poly, std::abs(r));
    double best = 1e9;
    for (auto e : eig) best = std::min(best, std::abs(e - r));
    EXPECT_LT(best, 1e-5 * std::max(1.0, std::abs(r))) << what << ": polynomial root " << r << " is not a pole";
  }
  for (auto e : eig) rho_eig = std::max(rho_eig, std::abs(e));
  EXPECT_NEAR(rho_eig, rho_poly, 1e-7) << what;
}

TEST(AnalyzeLoop_None, AgreesWithSampledLoopMarginAndItsPolynomial) {
  const System sys = paper();
  loop::LoopModel m(sys, {});
  const auto margin = sampled_loop_margin(sys);
  const auto first = first_instability(m, 0.0, 250);
  EXPECT_EQ(first.max_stable_delay_samples, margin.max_stable_delay_samples);
  EXPECT_DOUBLE_EQ(first.max_stable_delay, margin.tau_crit);
  ASSERT_EQ(first.spectral_radius.size(), margin.spectral_radius.size());
  for (std::size_t d = 0; d < margin.spectral_radius.size(); ++d)
    EXPECT_NEAR(first.spectral_radius[d], margin.spectral_radius[d], 1e-9) << "d = " << d;
  for (int d : {0, 3, 11})
    expect_roots_are_poles(poly_roots(sys, d, {0.0}, {1.0}), analyze_delay(m, d, 0).poles, "none");
}

TEST(AnalyzeLoop_Asp, StateSpaceEqualsTransferFunctionLoopForEverySeries) {
  const System sys = paper();
  for (std::string series : {"dfr", "pade", "laguerre"}) {
    LoopOptions o;
    o.predictor = Predictor::asp;
    o.series = series;
    loop::LoopModel m(sys, o);
    const auto f = discretize::predictor_filter(approx::series_by_name(series), sys.plant, sys.T);
    for (int d : {0, 7, 25}) {
      for (double tm : {d * sys.T, d * sys.T + 0.05}) {
        // The predictor's coefficients straight from lib/discretize, b0 folded one step late by hand.
        auto c = discretize::evaluate(f, tm);
        std::vector<double> N(std::max<std::size_t>(c.num.size(), 2), 0.0);
        for (std::size_t j = 0; j < c.num.size(); ++j) N[j == 0 ? 1 : j] += c.num[j];
        expect_roots_are_poles(poly_roots(sys, d, N, c.den), analyze_delay(m, d, tm).poles,
                               series + " d = " + std::to_string(d) + " tm = " + std::to_string(tm));
      }
    }
  }
}

TEST(AnalyzeLoop_Dsp, ExactModelKeepsTheDelayFreePolesForEveryDelayInTheLine) {
  // COMMON: dsp's G_sp = G_zoh (1 - z^-d). With t_m = d T the closed-loop poles are the delay-free loop's
  // and the plant's own (closed form: p = e^{-a T}), for every d up to the line's length.
  const System sys = paper();
  LoopOptions o;
  o.predictor = Predictor::dsp;
  loop::LoopModel m(sys, o);
  EXPECT_EQ(m.line_length(), 50);
  const double p = std::exp(-3.888 * sys.T);
  const double rho0 = analyze_delay(loop::LoopModel(sys, {}), 0, 0).spectral_radius;
  for (int d : {0, 1, 13, 50}) {
    auto pt = analyze_delay(m, d, d * sys.T);
    EXPECT_NEAR(pt.spectral_radius, std::max(p, rho0), 1e-9) << d;
    // Against the polynomial with N/M = G (1 - q^d) built here.
    auto g = discretize::discretize_plant(sys.plant, sys.T, discretize::Method::zoh);
    std::vector<double> one_minus(static_cast<std::size_t>(d) + 1, 0.0);
    one_minus[0] += 1.0;
    one_minus[static_cast<std::size_t>(d)] -= 1.0;
    expect_roots_are_poles(poly_roots(sys, d, pmul(g.num, one_minus), g.den), pt.poles, "dsp d = " + std::to_string(d));
  }
  // A model delay two samples off: the polynomial with q^(d-2) in the predictor.
  const int d = 20;
  auto pt = analyze_delay(m, d, (d - 2) * sys.T);
  auto g = discretize::discretize_plant(sys.plant, sys.T, discretize::Method::zoh);
  std::vector<double> one_minus(static_cast<std::size_t>(d - 2) + 1, 0.0);
  one_minus[0] += 1.0;
  one_minus.back() -= 1.0;
  expect_roots_are_poles(poly_roots(sys, d, pmul(g.num, one_minus), g.den), pt.poles, "dsp off by 2");
  // Beyond the line (d > L = 50) the model delay is clamped at L: the mismatch grows until instability.
  auto fi = first_instability(m, 0.0, 400);
  EXPECT_GE(fi.max_stable_delay_samples, 50);
  EXPECT_FALSE(fi.limited);
}

TEST(AnalyzeLoop_Csp, FixedModelDelayIsAspWithThatDelay) {
  const System sys = paper();
  LoopOptions c;
  c.predictor = Predictor::csp;
  c.tm_fixed = 0.06;
  LoopOptions a;
  a.predictor = Predictor::asp;
  loop::LoopModel mc(sys, c), ma(sys, a);
  for (int d : {0, 5, 14, 15})
    EXPECT_NEAR(analyze_delay(mc, d, model_delay(mc, d)).spectral_radius, analyze_delay(ma, d, 0.06).spectral_radius,
                1e-12);
}

TEST(AnalyzeLoop_Map, IntervalEdgesAreWhereTheSpectralRadiusCrossesOne) {
  const System sys = paper();
  LoopOptions a;
  a.predictor = Predictor::asp;
  loop::LoopModel m(sys, a);
  std::vector<double> tm;
  for (int j = 0; j <= 80; ++j) tm.push_back(j * 0.01);
  auto map = stability_map(m, {25}, tm);
  ASSERT_EQ(map.intervals.size(), 1u);
  const auto& iv = map.intervals[0];
  ASSERT_TRUE(iv.tm_min && iv.tm_max);
  EXPECT_LT(*iv.tm_min, 0.5);
  EXPECT_GT(*iv.tm_max, 0.5);
  EXPECT_FALSE(iv.at_grid_min);
  // Just inside each edge stable, just outside unstable (a residual check of the bisection).
  EXPECT_LT(analyze_delay(m, 25, *iv.tm_min + 1e-6, false).spectral_radius, 1.0);
  EXPECT_GE(analyze_delay(m, 25, *iv.tm_min - 1e-6, false).spectral_radius, 1.0);
  if (!iv.at_grid_max) {
    EXPECT_LT(analyze_delay(m, 25, *iv.tm_max - 1e-6, false).spectral_radius, 1.0);
    EXPECT_GE(analyze_delay(m, 25, *iv.tm_max + 1e-6, false).spectral_radius, 1.0);
  }
}

// ---- jump-linear loop under random delay.

TEST(Jump_Distribution, UniformIsTheNetworksSumOfTwoHalfRangeUniforms) {
  // Against lib/sim's own Network draws (another computation: sampling), 200000 round trips.
  const double T = 0.02;
  auto net = sim::parse_delay_spec("uniform:0.37:0.636");
  auto dist = round_trip_distribution(net, T);
  EXPECT_EQ(dist.d.front(), 19);
  EXPECT_EQ(dist.d.back(), 32);
  sim::Network nw(net, 7);
  std::map<int, int> h;
  const int n = 200000;
  for (int i = 0; i < n; ++i) ++h[static_cast<int>(std::ceil((nw.forward() + nw.backward()) / T - 1e-9))];
  for (std::size_t i = 0; i < dist.d.size(); ++i) {
    const double p = dist.p[i], se = std::sqrt(p * (1 - p) / n);
    EXPECT_NEAR(static_cast<double>(h[dist.d[i]]) / n, p, 4 * se + 1e-12) << "d = " << dist.d[i];
  }
}

TEST(Jump_Operator, MatrixFreeSpectralRadiusEqualsTheDenseKroneckerForm) {
  const System sys = paper();
  // Round trips of 3 or 4 samples: small enough for the dense form (asp/dsp: 4 modes of ~12 states).
  auto dist = round_trip_distribution(sim::parse_delay_spec("uniform:0.05:0.07"), sys.T);
  ASSERT_EQ(dist.d.size(), 2u);
  for (auto pred : {Predictor::none, Predictor::csp, Predictor::asp, Predictor::dsp}) {
    LoopOptions o;
    o.predictor = pred;
    o.tm_max = 0.12;
    loop::LoopModel m(sys, o);
    const Eigen::MatrixXd D = dense_second_moment_operator(m, dist);
    const double dense = D.eigenvalues().cwiseAbs().maxCoeff();
    auto r = analyze_jump(m, dist);
    EXPECT_NEAR(r.ms_spectral_radius, dense, 1e-8) << predictor_name(pred) << " (" << D.rows() << " unknowns)";
    // A single mode: the operator's spectral radius is the square of the loop's.
    RoundTripDistribution one{{4}, {1.0}, "one"};
    auto r1 = analyze_jump(m, one);
    const double rho = analyze_delay(m, 4, model_delay(m, 4)).spectral_radius;
    EXPECT_NEAR(r1.ms_spectral_radius, rho * rho, 1e-8) << predictor_name(pred);
  }
}

/// Monte Carlo of the jump-linear model itself (an independent computation of the expected cost: no
/// operator, no linear solve): x(k+1) = A(sigma_k) x + B r from rest, modes drawn as the model says. With
/// `startup`: the wait D0 drawn from dist.start (e = r), then the ramp (t_m = ramp[c] at step c) for R ~ d
/// steps, then t_m = the previous round trip, R's for the first.
struct McCost {
  double mean, se;
};
McCost jump_monte_carlo(const LoopModel& m, const RoundTripDistribution& dist, double r, int runs, int steps,
                        bool startup = false) {
  const int lb = dist.d.back();
  std::vector<std::vector<ClosedLoop>> cl(dist.d.size());  // [d index][tm index]
  const bool pair = m.options().predictor == Predictor::asp || m.options().predictor == Predictor::dsp;
  for (std::size_t a = 0; a < dist.d.size(); ++a)
    for (std::size_t b = 0; b < (pair ? dist.d.size() : 1); ++b)
      cl[a].push_back(m.closed_loop(dist.d[a], dist.d[b] * m.T(), lb));
  std::map<std::pair<std::size_t, std::size_t>, ClosedLoop> ramp;  // (d index, step c)
  // The holds after step 0: H ticks in which the plant keeps the first drive Kp r and nothing else but the
  // buffer of past outputs moves; H = floor(off) or floor(off) + 1 with mean off = lim ramp[c] / T - c.
  const ClosedLoop ref = m.closed_loop(lb, 0.0, lb);
  const long np = m.plant_states(), ns = ref.A.rows();
  Eigen::MatrixXd Ah = Eigen::MatrixXd::Identity(ns, ns);
  Eigen::VectorXd bh = Eigen::VectorXd::Zero(ns);
  for (long i = 0; i < np + lb; ++i) Ah.row(i).setZero();
  Ah.topLeftCorner(np, np) = ref.A.topLeftCorner(np, np);  // the plant's own dynamics (y_d is a buffer entry)
  bh.head(np) = ref.B.head(np);                            // B u0 with u0 = Kp r: B r for the plant rows
  Ah(np, 0) = 1.0;                                         // w_1 = y
  for (long i = 1; i < lb; ++i) Ah(np + i, np + i - 1) = 1.0;
  const double off =
      dist.ramp.size() >= 2 ? (dist.ramp.back() - static_cast<double>(dist.ramp.size() - 1) * m.T()) / m.T() : 0.0;
  std::bernoulli_distribution extra(off - std::floor(off));
  std::mt19937_64 rng(42);
  std::discrete_distribution<int> pick(dist.p.begin(), dist.p.end());
  std::discrete_distribution<int> wait(dist.start.begin(), dist.start.end());
  double sum = 0, sum2 = 0;
  for (int run = 0; run < runs; ++run) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(cl[0][0].A.rows());
    int prev = pick(rng);  // the stationary start, or the ramp's length R = d[prev] (then t_m = R T)
    double J = 0;
    int R = 0, holds = 0;
    if (startup) {
      J += wait(rng) * r * r * m.T();
      if (pair) R = dist.d[static_cast<std::size_t>(prev)];
      holds = static_cast<int>(std::floor(off)) + (extra(rng) ? 1 : 0);
    }
    for (int k = 0, tick = 0; tick < steps; ++tick) {
      if (k == 1 && holds > 0) {
        const double e = (ref.Ce * x)(0) + r;
        J += e * e * m.T();
        x = Ah * x + bh * r;
        --holds;
        continue;
      }
      const int a = pick(rng);
      const ClosedLoop* c = &cl[static_cast<std::size_t>(a)][pair ? static_cast<std::size_t>(prev) : 0];
      if (k < R) {
        const auto key = std::make_pair(static_cast<std::size_t>(a), static_cast<std::size_t>(k));
        auto it = ramp.find(key);
        if (it == ramp.end()) it = ramp.emplace(key, m.closed_loop(dist.d[key.first], dist.ramp[key.second], lb)).first;
        c = &it->second;
      }
      const double e = (c->Ce * x)(0) + r;
      J += e * e * m.T();
      x = c->A * x + c->B * r;
      if (k >= R) prev = a;
      ++k;
    }
    sum += J;
    sum2 += J * J;
  }
  const double mean = sum / runs, var = (sum2 - runs * mean * mean) / (runs - 1);
  return {mean, std::sqrt(var / runs)};
}

TEST(Jump_Cost, ExpectedStepCostAgreesWithAMonteCarloOfTheJumpModel) {
  const System sys = paper();
  for (bool startup : {false, true})
    for (auto [pred, spec] : std::vector<std::pair<Predictor, std::string>>{{Predictor::none, "uniform:0.03:0.13"},
                                                                            {Predictor::asp, "uniform:0.37:0.636"}}) {
      LoopOptions o;
      o.predictor = pred;
      loop::LoopModel m(sys, o);
      auto dist = round_trip_distribution(sim::parse_delay_spec(spec), sys.T);
      JumpOptions jo;
      jo.setpoint = 10;
      jo.startup = startup;
      auto r = analyze_jump(m, dist, jo);
      ASSERT_TRUE(r.ms_stable) << spec;
      auto mc = jump_monte_carlo(m, dist, 10, 300, 1500, startup);  // 300 runs of 30 s
      EXPECT_NEAR(r.cost_error, mc.mean, 4 * mc.se) << spec << (startup ? " (start-up)" : "") << ": analytic "
                                                    << r.cost_error << " MC " << mc.mean << " +- " << mc.se;
    }
}

TEST(Jump_Variance, StationaryVarianceOfOneModeIsTheLyapunovSolution) {
  // One mode: X = A X A^T + s^2 B B^T, solved here by the doubling algorithm (another method).
  const System sys = paper();
  loop::LoopModel m(sys, {});
  RoundTripDistribution one{{6}, {1.0}, "one"};
  JumpOptions jo;
  jo.noise = 0.5;
  auto r = analyze_jump(m, one, jo);
  const ClosedLoop c = m.closed_loop(6, 0.0, 6);
  Eigen::MatrixXd Ak = c.A, X = 0.25 * c.B * c.B.transpose();
  for (int i = 0; i < 40; ++i) {
    X += Ak * X * Ak.transpose();
    Ak = Ak * Ak;
  }
  EXPECT_NEAR(r.variance_error, (c.Ce * X * c.Ce.transpose())(0, 0), 1e-9 * r.variance_error);
  EXPECT_NEAR(r.variance_drive, (c.Cu * X * c.Cu.transpose())(0, 0) + c.Du * c.Du * 0.25, 1e-9 * r.variance_drive);
}

// Near the mean-square boundary (I - L) is nearly singular: the answer is either a finite cost that grows as
// the boundary comes closer, or one error that says how close the loop is (never NaN, never a quiet zero).
// fig12 (asp-DFR) with the paper's gains scaled by f: the radius crosses 1 between f = 1.5541 (0.999992) and
// 1.5545 (1.00001); at f = 1.5538 (2.1e-5 below) restarted GMRES stalls on this machine's Release build.
TEST(Jump_Cost, NearTheBoundaryEitherAFiniteGrowingCostOrAnErrorSayingHowClose) {
  auto cost = [](double f) {
    System sys = paper();
    sys.pi.kp *= f;
    sys.pi.ki *= f;
    LoopOptions o;
    o.predictor = Predictor::asp;
    loop::LoopModel m(sys, o);
    return analyze_jump(m, round_trip_distribution(sim::parse_delay_spec("uniform:0.37:0.636"), sys.T), {});
  };
  const JumpResult far = cost(1.54);
  ASSERT_TRUE(far.ms_stable);
  ASSERT_TRUE(std::isfinite(far.cost));
  try {
    const JumpResult near = cost(1.5538);
    ASSERT_TRUE(near.ms_stable);
    EXPECT_GT(near.ms_spectral_radius, far.ms_spectral_radius);
    EXPECT_TRUE(std::isfinite(near.cost));
    EXPECT_GT(near.cost, far.cost);
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("GMRES did not converge"), std::string::npos) << what;
    EXPECT_NE(what.find("below the stability boundary"), std::string::npos) << what;
    EXPECT_NE(what.find("0.99997"), std::string::npos) << what;  // the radius, 0.999979
  }
}

// A tau filter whose numerator vanishes in every mode (csp at t_m = 0; asp when every round trip is 0) starts at
// rest and stays there: the jump model's radius is the loop's without it (review of the at-rest states: the
// full operator's Arnoldi had found the recursion's double pole at -1, radius 1.00016, "not stable").
TEST(Jump_Operator, AFilterAtRestInEveryModeLeavesTheLoopWithoutPredictor) {
  const System sys = paper();
  auto radius = [&](Predictor p, double tm, const std::string& spec) {
    LoopOptions o;
    o.predictor = p;
    o.tm_fixed = tm;
    loop::LoopModel m(sys, o);
    return analyze_jump(m, round_trip_distribution(sim::parse_delay_spec(spec), sys.T), {});
  };
  for (const std::string spec : {"uniform:0.03:0.13", "uniform:0.37:0.636"}) {
    const JumpResult none = radius(Predictor::none, 0, spec), csp0 = radius(Predictor::csp, 0, spec);
    EXPECT_NEAR(csp0.ms_spectral_radius, none.ms_spectral_radius, 1e-9) << spec;
    EXPECT_EQ(csp0.ms_stable, none.ms_stable) << spec;
    if (none.ms_stable) {
      EXPECT_NEAR(csp0.cost, none.cost, 1e-6 * none.cost) << spec;
    }
  }
  // asp at a constant round trip of 0: the mean-square radius is the constant-delay radius squared (one mode).
  LoopOptions o;
  o.predictor = Predictor::asp;
  loop::LoopModel m(sys, o);
  const double rho0 = analyze_delay(m, 0, 0.0).spectral_radius;
  const JumpResult asp0 = radius(Predictor::asp, 0, "constant:0");
  EXPECT_NEAR(asp0.ms_spectral_radius, rho0 * rho0, 1e-9);
  EXPECT_TRUE(asp0.ms_stable);
}

// ---- the start-up transient.

namespace {

/// The tick from which the plant applies its first drive in `n` simulate runs (seeds mix_seed(seed, i)), as a
/// histogram: y(k + 1) is the first nonzero sample when the drive was applied from tick k.
std::map<int, int> first_drive_ticks(const design::Design& design, const SimOptions& o, std::uint64_t seed, int n) {
  std::map<int, int> h;
  for (int i = 0; i < n; ++i) {
    sim::RunOptions ro = sim::run_options(o);
    ro.seed = sim::mix_seed(seed, static_cast<std::uint64_t>(i));
    const auto res = sim::simulate(design, ro);
    int k = 0;
    while (k + 1 < static_cast<int>(res.trace.y.size()) && res.trace.y[static_cast<std::size_t>(k) + 1] == 0.0) ++k;
    ++h[k];
  }
  return h;
}

/// P(D0 = k) of the model against the histogram of n runs, each within 4 standard errors (+ 1e-3), and the
/// means within 0.05 ticks; returns the runs' mean.
double expect_start_wait(const RoundTripDistribution& dist, std::map<int, int> h, int n) {
  double mean_sim = 0, mean_model = 0;
  for (auto [k, c] : h) mean_sim += k * static_cast<double>(c) / n;
  for (std::size_t k = 0; k < dist.start.size(); ++k) {
    mean_model += static_cast<double>(k) * dist.start[k];
    const double p = dist.start[k], se = std::sqrt(std::max(p * (1 - p), 1e-12) / n);
    EXPECT_NEAR(static_cast<double>(h[static_cast<int>(k)]) / n, p, 4 * se + 1e-3) << "D0 = " << k;
  }
  EXPECT_NEAR(mean_sim, mean_model, 0.05);
  return mean_sim;
}

}  // namespace

TEST(Jump_Startup, StartWaitOfAConstantDelayIsItsRoundTrip) {
  // constant:0.1 at T = 0.02: sample 0 arrives at 0.05, the drive at 0.1 = 5 T exactly (applied at tick 5).
  auto dist = round_trip_distribution(sim::parse_delay_spec("constant:0.1"), 0.02);
  ASSERT_EQ(dist.start.size(), 6u);
  EXPECT_NEAR(dist.start[5], 1.0, 1e-12);
}

TEST(Jump_Startup, StartWaitEqualsTheFirstDriveTickOfSimulate) {
  // The tick from which the plant applies its first drive, over 4000 runs of lib/sim (the full event loop:
  // the first feedback arrival, the controller's answer, its forward delay), against the quadrature.
  const System sys = paper();
  auto o = sim::scenario("fig12");
  o.duration = 1.2;
  auto dist = round_trip_distribution(o.network, sys.T);
  const auto design = sim::make_design(sys, o);
  const int n = 4000;
  expect_start_wait(dist, first_drive_ticks(design, o, 11, n), n);
}

/// Mean and standard error of e(k) = r - y(k) over `runs` lib/sim runs (seeds mix_seed(seed, i)).
struct SimMean {
  std::vector<double> mean, se;
};
SimMean simulate_mean_error(const System& sys, const SimOptions& o, int runs, std::uint64_t seed) {
  const auto design = sim::make_design(sys, o);
  std::vector<double> s, s2;
  for (int i = 0; i < runs; ++i) {
    sim::RunOptions ro = sim::run_options(o);
    ro.seed = sim::mix_seed(seed, static_cast<std::uint64_t>(i));
    const auto res = sim::simulate(design, ro);
    s.resize(res.trace.y.size(), 0.0);
    s2.resize(res.trace.y.size(), 0.0);
    for (std::size_t k = 0; k < res.trace.y.size(); ++k) {
      const double e = o.setpoint - res.trace.y[k];
      s[k] += e;
      s2[k] += e * e;
    }
  }
  SimMean r;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double m = s[k] / runs, var = std::max(0.0, (s2[k] - runs * m * m) / (runs - 1));
    r.mean.push_back(m);
    r.se.push_back(std::sqrt(var / runs));
  }
  return r;
}

TEST(Jump_Startup, MeanStepResponseOfFig12FollowsTheMeanOfSimulateRuns) {
  // fig12 (asp-DFR, uniform:0.37:0.636, t_m from 0 as Table 1) with the clamps out of play (drive range
  // +-1e6, I_thres 1e9: lib/sim's loop is then linear in r), r = 1, 6 s (300 ticks). N = 400 simulate runs
  // (seeds mix_seed(5, i)); the Monte Carlo interval of their mean at tick k is mean +- 4 standard errors
  // (99.99 %; the largest standard error, at the overshoot, is about 0.018).
  // Measured (docs/analysis.md): the start-up model stays within 4 se + 0.06 r of the mean at every tick
  // (largest deviation 0.05 r, about 7 se, in the rise and in the slow tail): inside the bare 4-se interval
  // for most ticks but not all, the residual of the lumped model (one controller step per tick, t_m = the last
  // round trip in the stationary part). The stationary model (t_m = the last round trip from the first step,
  // no wait) misses the 150 % overshoot entirely: off by more than r.
  System sys = paper();
  sys.pi.drive_min = -1e6;
  sys.pi.drive_max = 1e6;
  sys.pi.i_thres = 1e9;
  SimOptions o = sim::scenario("fig12");
  o.setpoint = 1;
  o.duration = 6;
  const int N = 400;
  const SimMean mc = simulate_mean_error(sys, o, N, 5);
  LoopOptions lo;
  lo.predictor = Predictor::asp;
  const LoopModel m(sys, lo);
  const auto dist = round_trip_distribution(o.network, sys.T);
  JumpOptions jo;
  jo.setpoint = 1;
  const auto steps = static_cast<int>(mc.mean.size());
  const auto model = mean_step_error(m, dist, jo, steps);
  jo.startup = false;
  const auto stationary = mean_step_error(m, dist, jo, steps);
  double worst = 0, worst_se = 0, worst_stationary = 0, peak_sim = 0, peak_model = 0;
  int inside = 0;
  for (int k = 0; k < steps; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double dev = std::abs(model[i] - mc.mean[i]);
    EXPECT_LE(dev, 4 * mc.se[i] + 0.06) << "tick " << k << ": model " << model[i] << ", simulate " << mc.mean[i];
    inside += dev <= 4 * mc.se[i] + 1e-12;
    worst = std::max(worst, dev);
    worst_se = std::max(worst_se, dev / (mc.se[i] + 1e-12));
    worst_stationary = std::max(worst_stationary, std::abs(stationary[i] - mc.mean[i]));
    peak_sim = std::min(peak_sim, mc.mean[i]);
    peak_model = std::min(peak_model, model[i]);
  }
  EXPECT_GT(worst_stationary, 1.0);
  EXPECT_NEAR(peak_model, peak_sim, 0.05);  // the overshoot: E e at its most negative, about -1.5 r
  std::printf(
      "start-up model vs %d simulate runs: largest deviation %.4f r (%.1f se), %d of %d ticks inside mean +- 4 se; "
      "peak E e %.4f (simulate %.4f); stationary model: largest deviation %.3f r\n",
      N, worst, worst_se, inside, steps, peak_model, peak_sim, worst_stationary);
}
// ---- measurement noise: the stationary variances against lib/sim.

TEST(Jump_Noise, StationaryVarianceEqualsSimulateUnderAConstantDelay) {
  // simulate --noise 1 (white Gaussian noise on the speed the controller sees), clamps out of play (drive
  // +-1e6, I_thres 1e9), r = 10: N = 100 runs of 40 s (seeds mix_seed(9, i)), per run the mean of e^2 and of
  // (u - u_ss)^2 over t >= 10 s (the applied drive, u_ss = r G(0)^-1); the analysis' stationary variances
  // must lie in the Monte Carlo interval of their mean, mean +- 4 standard errors (99.99 %; about +- 3 %).
  // Constant round trips off the sample grid, where the one-step-per-tick model is the event loop exactly.
  // (Under a random delay the two differ: docs/analysis.md.)
  System sys = paper();
  sys.pi.drive_min = -1e6;
  sys.pi.drive_max = 1e6;
  sys.pi.i_thres = 1e9;
  const double uss = 10 * sys.plant.tf.den(0.0) / sys.plant.tf.num(0.0);
  for (auto [pred, spec] : std::vector<std::pair<Predictor, std::string>>{{Predictor::none, "constant:0.11"},
                                                                          {Predictor::asp, "constant:0.51"}}) {
    SimOptions o = sim::scenario("fig12");
    o.predictor = pred;
    o.network = sim::parse_delay_spec(spec);
    o.setpoint = 10;
    o.duration = 40;
    o.noise = 1.0;
    const auto design = sim::make_design(sys, o);
    const int N = 100;
    double se = 0, se2 = 0, su = 0, su2 = 0;
    for (int i = 0; i < N; ++i) {
      auto ro = sim::run_options(o);
      ro.seed = sim::mix_seed(9, static_cast<std::uint64_t>(i));
      const auto res = sim::simulate(design, ro);
      double ae = 0, au = 0;
      int n = 0;
      for (std::size_t k = 0; k < res.trace.y.size(); ++k) {
        if (res.trace.t[k] < 10) continue;
        const double e = 10 - res.trace.y[k];
        const double u = sys.pi.drive_min + res.trace.drive_percent[k] / 100 * (sys.pi.drive_max - sys.pi.drive_min);
        ae += e * e;
        au += (u - uss) * (u - uss);
        ++n;
      }
      ae /= n;
      au /= n;
      se += ae;
      se2 += ae * ae;
      su += au;
      su2 += au * au;
    }
    const double me = se / N, mu = su / N;
    const double see = std::sqrt((se2 / N - me * me) / (N - 1)), seu = std::sqrt((su2 / N - mu * mu) / (N - 1));
    LoopOptions lo;
    lo.predictor = pred;
    const LoopModel m(sys, lo);
    JumpOptions jo;
    jo.setpoint = 10;
    jo.noise = 1.0;
    const auto r = analyze_jump(m, round_trip_distribution(o.network, sys.T), jo);
    EXPECT_NEAR(r.variance_error, me, 4 * see) << spec << ": simulate " << me << " +- " << see;
    EXPECT_NEAR(r.variance_drive, mu, 4 * seu) << spec << ": simulate " << mu << " +- " << seu;
    std::printf("%s %s: variance of e %.5f (simulate %.5f +- %.5f), of u %.5f (simulate %.5f +- %.5f)\n", spec.c_str(),
                std::string(predictor_name(pred)).c_str(), r.variance_error, me, see, r.variance_drive, mu, seu);
  }
}

TEST(Jump_Noise, SimulateNoiseIsSeededAndLeavesTheDelaysAlone) {
  SimOptions o = sim::scenario("fig12");
  o.duration = 2;
  const System sys = paper();
  const auto d = sim::make_design(sys, o);
  auto ro = sim::run_options(o);
  const auto quiet = sim::simulate(d, ro);
  ro.noise = 0.5;
  const auto a = sim::simulate(d, ro), b = sim::simulate(d, ro);
  EXPECT_EQ(a.trace.y, b.trace.y);          // seeded
  EXPECT_EQ(a.trace.rtt, quiet.trace.rtt);  // the delays do not change with the noise
  EXPECT_NE(a.trace.y, quiet.trace.y);      // but the loop sees it
  ro.noise = -1;
  EXPECT_THROW(sim::simulate(d, ro), InputError);
}

}  // namespace

// ---- the bursty model as a Markov chain.
namespace {

sim::NetworkOptions bursty(const std::string& spec, double p_gb, double p_bg) {
  auto net = sim::parse_delay_spec(spec);
  net.p_good_to_bad = p_gb;
  net.p_bad_to_good = p_bg;
  return net;
}

/// The model before the Markov chain: the stationary mixture as i.i.d. round trips, its start-up wait
/// P(D0 > k) = prod_{i<=k} P(d > i) (the ramp's clock is the mixture's already).
RoundTripDistribution iid(RoundTripDistribution d) {
  d.channel = {};
  if (d.start.empty()) return d;
  d.start.clear();
  double none = 1;
  for (int k = 0; none > 1e-15; ++k) {
    double longer = 0;
    for (std::size_t i = 0; i < d.d.size(); ++i)
      if (d.d[i] > k) longer += d.p[i];
    d.start.push_back(none - none * longer);
    none *= longer;
  }
  return d;
}

}  // namespace

TEST(Jump_Bursty, ChannelChainIsTheNetworksRoundTripProcess) {
  // Against lib/sim's Network draws (another computation: sampling 200000 steps of one forward and one backward
  // message each): the marginal P(d) and the lag-1 and lag-3 joint laws of the round trip's "long" class (d beyond
  // the good state's largest), which the i.i.d. mixture gets wrong (bursts last), within 5 standard errors.
  const double T = 0.02;
  const auto net = bursty("bursty:0.03:0.13:0.4", 0.05, 0.25);
  const auto dist = round_trip_distribution(net, T);
  ASSERT_TRUE(dist.markov());
  const int good_top = 7;  // ceil(0.13 / 0.02)
  sim::Network nw(net, 3);
  const int n = 200000;
  std::vector<int> d;
  for (int i = 0; i < n + 100; ++i) {
    const int v = static_cast<int>(std::ceil((nw.backward() + nw.forward()) / T - 1e-9));
    if (i >= 100) d.push_back(v);  // past the channels' start in the good state
  }
  std::map<int, int> h;
  for (int v : d) ++h[v];
  for (std::size_t i = 0; i < dist.d.size(); ++i) {
    const double p = dist.p[i], se = std::sqrt(p * (1 - p) / n);
    EXPECT_NEAR(static_cast<double>(h[dist.d[i]]) / n, p, 5 * se + 1e-12) << "d = " << dist.d[i];
  }
  const auto& ch = dist.channel;
  Eigen::VectorXd longv = Eigen::VectorXd::Zero(static_cast<long>(dist.d.size()));
  for (std::size_t i = 0; i < dist.d.size(); ++i) longv(static_cast<long>(i)) = dist.d[i] > good_top ? 1.0 : 0.0;
  const Eigen::VectorXd ql = ch.q * longv;  // P(long | s)
  for (int lag : {1, 3}) {
    Eigen::MatrixXd Pl = Eigen::MatrixXd::Identity(3, 3);
    for (int i = 0; i < lag; ++i) Pl = Pl * ch.P;
    double model = 0;  // P(long at k and at k + lag)
    for (int s = 0; s < 3; ++s)
      for (int s2 = 0; s2 < 3; ++s2) model += ch.pi(s) * ql(s) * Pl(s, s2) * ql(s2);
    int both = 0;
    for (std::size_t k = 0; k + static_cast<std::size_t>(lag) < d.size(); ++k)
      both += d[k] > good_top && d[k + static_cast<std::size_t>(lag)] > good_top;
    const double share = static_cast<double>(both) / n, se = std::sqrt(model * (1 - model) / n);
    const double pl = ch.pi.dot(ql);
    EXPECT_NEAR(share, model, 5 * se) << "lag " << lag;
    EXPECT_GT(share, (lag == 1 ? 2.0 : 1.3) * pl * pl) << "lag " << lag << ": the bursts make long round trips cluster";
  }
}

TEST(Jump_Bursty, EqualRowsOfTheChannelGiveTheIidResult) {
  // p_gb + p_bg = 1: each direction is bad with probability p_gb whatever its state, so the chain's rows are equal
  // and the round trips i.i.d. with the mixture: the Markov operator (3 x the blocks) must give the i.i.d. figures.
  const System sys = paper();
  const auto dist = round_trip_distribution(bursty("bursty:0.03:0.13:0.25", 0.3, 0.7), sys.T);
  ASSERT_TRUE(dist.markov());
  EXPECT_NEAR((dist.channel.P.rowwise() - dist.channel.P.row(0)).cwiseAbs().maxCoeff(), 0.0, 1e-15);
  for (auto pred : {Predictor::none, Predictor::asp}) {
    LoopOptions o;
    o.predictor = pred;
    const LoopModel m(sys, o);
    JumpOptions jo;
    jo.setpoint = 10;
    jo.noise = 1;
    jo.tol = 1e-13;
    const auto a = analyze_jump(m, dist, jo), b = analyze_jump(m, iid(dist), jo);
    ASSERT_TRUE(b.ms_stable) << predictor_name(pred);
    auto rel = [](double x, double y) { return std::abs(x - y) / std::abs(y); };
    EXPECT_LE(rel(a.ms_spectral_radius, b.ms_spectral_radius), 1e-10) << predictor_name(pred);
    EXPECT_LE(rel(a.cost, b.cost), 1e-10) << predictor_name(pred);
    EXPECT_LE(rel(a.variance_error, b.variance_error), 1e-10) << predictor_name(pred);
    EXPECT_LE(rel(a.variance_drive, b.variance_drive), 1e-10) << predictor_name(pred);
    const auto ea = mean_step_error(m, dist, jo, 200), eb = mean_step_error(m, iid(dist), jo, 200);
    for (std::size_t k = 0; k < ea.size(); ++k) EXPECT_NEAR(ea[k], eb[k], 1e-10 * 10) << "tick " << k;
    std::printf("%s: rho %.15f (i.i.d. %.15f), J %.12g (%.12g), var e %.12g (%.12g)\n",
                std::string(predictor_name(pred)).c_str(), a.ms_spectral_radius, b.ms_spectral_radius, a.cost, b.cost,
                a.variance_error, b.variance_error);
  }
}

TEST(Jump_Bursty, MatrixFreeSpectralRadiusEqualsTheDenseMarkovForm) {
  // The full Costa-Fragoso operator over the modes (s, d_k[, d_{k-1}]) with the channel's transition matrix,
  // formed densely for a small case (round trips of 2 or 3 samples), against the reduced matrix-free operator.
  const System sys = paper();
  const auto dist = round_trip_distribution(bursty("bursty:0.03:0.05:0.06", 0.2, 0.3), sys.T);
  ASSERT_TRUE(dist.markov());
  ASSERT_EQ(dist.d.size(), 2u);
  for (auto pred : {Predictor::none, Predictor::csp, Predictor::asp}) {
    LoopOptions o;
    o.predictor = pred;
    o.tm_max = 0.12;
    const LoopModel m(sys, o);
    const Eigen::MatrixXd D = dense_second_moment_operator(m, dist);
    const double dense = D.eigenvalues().cwiseAbs().maxCoeff();
    const auto r = analyze_jump(m, dist);
    EXPECT_NEAR(r.ms_spectral_radius, dense, 1e-8) << predictor_name(pred) << " (" << D.rows() << " unknowns)";
    const double i = analyze_jump(m, iid(dist)).ms_spectral_radius;
    std::printf("%s: Markov %.10f (dense %.10f, %ld unknowns), i.i.d. mixture %.10f\n",
                std::string(predictor_name(pred)).c_str(), r.ms_spectral_radius, dense, static_cast<long>(D.rows()), i);
  }
}
TEST(Jump_Bursty, VerdictsAgreeWithSimulateOnBothSidesOfTheBoundary) {
  // bursty:0.03:0.13:0.5 (lib/sim's default chain: good -> bad 0.02, bad -> good 0.2 per message), no predictor,
  // the paper's gains scaled by f. The Markov model puts the mean-square boundary at f = 1.989, the i.i.d. mixture
  // at 2.260 (bisection, measured). Mean-square stability implies almost-sure stability, so where the model says
  // stable every simulated run must settle; lib/sim's Monte Carlo (the full nonlinear event loop, as simulate
  // --runs: N = 50 runs of 30 s, set-point step 10, seed 1) at f = 1.8 (Markov 0.982): stable share 1; at f = 2.2
  // (Markov 1.019 unstable, the i.i.d. mixture 0.996 "stable"): 32 % of the runs settle, which the
  // i.i.d. verdict excludes and the Markov one allows; at f = 2.6 both models say unstable and 18 % of the runs settle.
  const auto net = sim::parse_delay_spec("bursty:0.03:0.13:0.5");
  struct Case {
    double f;
    bool markov_stable, iid_stable;
    double share_lo, share_hi;
  };
  for (const Case& c :
       std::vector<Case>{{1.8, true, true, 1.0, 1.0}, {2.2, false, true, 0.0, 0.8}, {2.6, false, false, 0.0, 0.3}}) {
    System sys = paper();
    sys.pi.kp *= c.f;
    sys.pi.ki *= c.f;
    const LoopModel m(sys, {});
    const auto dist = round_trip_distribution(net, sys.T);
    const auto a = analyze_jump(m, dist), b = analyze_jump(m, iid(dist));
    EXPECT_EQ(a.ms_stable, c.markov_stable) << "f " << c.f << ": Markov rho " << a.ms_spectral_radius;
    EXPECT_EQ(b.ms_stable, c.iid_stable) << "f " << c.f << ": i.i.d. rho " << b.ms_spectral_radius;
    EXPECT_GT(std::abs(a.ms_spectral_radius - 1), 0.015) << "f " << c.f << ": too near the boundary";
    SimOptions o;
    o.predictor = PredictorKind::none;
    o.network = net;
    o.setpoint = 10;
    o.duration = 30;
    o.seed = 1;
    const auto mc = sim::monte_carlo(sim::make_design(sys, o), sim::run_options(o), 50, 1, {});
    EXPECT_GE(mc.stable_share, c.share_lo) << "f " << c.f;
    EXPECT_LE(mc.stable_share, c.share_hi) << "f " << c.f;
    std::printf("f %.2f: Markov rho %.4f, i.i.d. mixture %.4f, simulate stable share %.2f (50 runs)\n", c.f,
                a.ms_spectral_radius, b.ms_spectral_radius, mc.stable_share);
  }
}

TEST(Jump_Bursty, StepCostAndMeanStepResponseAgainstSimulate) {
  // No predictor, clamps out of play (drive +-1e6, I_thres 1e9: lib/sim's loop is linear in r), r = 1, 8 s (400
  // ticks), N = 400 simulate runs (seeds mix_seed(5, i)). The cost: the mean ISE of the runs (sum e^2 T over the
  // 8 s) against J's error part, in standard errors of that mean; the mean step response against mean_step_error,
  // the largest deviation over the ticks in standard errors (+ 1e-3). The i.i.d. case (uniform:0.03:0.13) is the
  // yardstick: J 0.27 se, E e(k) 6.4 se (the lumped model's residual). "mixture": the model before the chain (the
  // stationary mixture as i.i.d. round trips, its wait). Measured (docs/analysis.md):
  //   bursty:0.03:0.13:0.2, lib/sim's chain (0.02, 0.2): J 0.81 se (mixture 2.2 se), E e 6.1 se (mixture 4.4 se):
  //     as close as the i.i.d. case (+ 1 se), which is asserted;
  //   bursty:0.03:0.13:0.5, same chain: E e 7.3 se (mixture 7.6 se), asserted as above; J 9.3 se (mixture 3.7 se):
  //     NOT inside the interval, and farther than the mixture;
  //   bursty:0.03:0.13:0.2 with long, frequent bursts (0.05, 0.05: half the time in a burst): J 9.0 se (mixture
  //     23.6 se), E e 18.8 se (mixture 24.9 se): NOT inside; asserted: closer than the mixture.
  // The rest is the event loop's reordering inside bursts (Jump_EventLoop).
  System sys = paper();
  sys.pi.drive_min = -1e6;
  sys.pi.drive_max = 1e6;
  sys.pi.i_thres = 1e9;
  const LoopModel m(sys, {});
  double iid_cost_se = 0, iid_step_se = 0;
  for (const std::string spec :
       {"uniform:0.03:0.13", "bursty:0.03:0.13:0.2", "bursty:0.03:0.13:0.5", "bursty:0.03:0.13:0.2x"}) {
    SimOptions o;
    o.predictor = PredictorKind::none;
    o.network = sim::parse_delay_spec(spec.back() == 'x' ? spec.substr(0, spec.size() - 1) : spec);
    if (spec.back() == 'x') {
      o.network.p_good_to_bad = 0.05;
      o.network.p_bad_to_good = 0.05;
    }
    o.setpoint = 1;
    o.duration = 8;
    const int N = 400;
    const SimMean mc = simulate_mean_error(sys, o, N, 5);
    double s = 0, s2 = 0;
    {
      const auto design = sim::make_design(sys, o);
      for (int i = 0; i < N; ++i) {
        sim::RunOptions ro = sim::run_options(o);
        ro.seed = sim::mix_seed(5, static_cast<std::uint64_t>(i));
        const double ise = sim::simulate(design, ro).metrics.ise;
        s += ise;
        s2 += ise * ise;
      }
    }
    const double ise = s / N, ise_se = std::sqrt((s2 / N - ise * ise) / (N - 1));
    const auto dist = round_trip_distribution(o.network, sys.T);
    JumpOptions jo;
    jo.setpoint = 1;
    const auto r = analyze_jump(m, dist, jo), ri = analyze_jump(m, iid(dist), jo);
    const auto steps = static_cast<int>(mc.mean.size());
    const auto e = mean_step_error(m, dist, jo, steps), ei = mean_step_error(m, iid(dist), jo, steps);
    double worst = 0, worst_iid = 0;
    for (std::size_t k = 0; k < e.size(); ++k) {
      worst = std::max(worst, std::abs(e[k] - mc.mean[k]) / (mc.se[k] + 1e-3));
      worst_iid = std::max(worst_iid, std::abs(ei[k] - mc.mean[k]) / (mc.se[k] + 1e-3));
    }
    const double cost_se = std::abs(r.cost_error - ise) / ise_se;
    std::printf(
        "%s: J %.5f (i.i.d. mixture %.5f), simulate ISE %.5f +- %.5f: %.2f se; E e(k): largest deviation %.2f se "
        "(i.i.d. mixture %.2f se)\n",
        spec.c_str(), r.cost_error, ri.cost_error, ise, ise_se, cost_se, worst, worst_iid);
    const double cost_se_iid = std::abs(ri.cost_error - ise) / ise_se;
    if (!dist.markov()) {
      iid_cost_se = cost_se;
      iid_step_se = worst;
      EXPECT_LE(cost_se, 4.0) << spec;
    } else if (spec == "bursty:0.03:0.13:0.2") {
      EXPECT_LE(cost_se, std::max(4.0, iid_cost_se + 1)) << spec;
      EXPECT_LE(worst, iid_step_se + 1) << spec;
    } else if (spec == "bursty:0.03:0.13:0.5") {
      EXPECT_LE(worst, iid_step_se + 1) << spec;
      EXPECT_LT(worst, worst_iid) << spec;
    } else {
      EXPECT_LT(worst, worst_iid) << spec;
      EXPECT_LT(cost_se, cost_se_iid) << spec;
    }
  }
}

// ---- why the stationary variance under a random delay differs from simulate.
namespace {

/// One semantic of the loop per variant, all with the paper's PI (u = Kp e2 + Ki I, I += e2), no predictor, the
/// clamps out of play, r = 0, white noise (std 1) on the measured speed, each direction's delay uniform on
/// [lo, hi] per message. At every plant tick k the plant applies u_k = Kp e2(P_k) + Ki Int_k (0 before any drive):
///  real:      the event loop of lib/sim: samples processed in arrival order, each once, drives sent at once, the
///             plant holding the LAST ARRIVED drive; P_k = the sample behind the held drive, Int_k = the e2 of
///             the samples processed before it; the noise is the sample's;
///  newest:    as real, but the plant holds the arrived drive of the newest sample (no older overwrites newer);
///  held:      P_k of real; a drive the plant already held is kept (u_k = u_{k-1}), a new one computed with the
///             integral of the applied samples only (a sample whose drive is never applied is not counted);
///  real_age:  P_k of real, but the integral of the model (Int_{k+1} = Int_k + e2(P_k): a held drive's sample
///             counted again, a skipped one not); the noise the sample's;
///  real_age_fresh: real_age with a fresh noise draw per tick (the model's white noise per step);
///  iid_age:   P_k = k - a_k with a_k i.i.d. from the real held drive's age distribution (measured here), the
///             model's integral and noise;
///  model:     the jump model: P_k = k - d_k, d_k = ceil((t1 + t2) / T) i.i.d., model integral, fresh noise.
enum class Variant { real, newest, held, real_age, real_age_fresh, iid_age, model };

struct Replay {
  double mean = 0, se = 0;    // of the per-run mean of e^2 over t >= 10 s
  std::map<int, double> age;  // the held drive's age k - P_k (real timing), its distribution over t >= 10 s
  double hold_share = 0;      // ticks whose drive is the previous tick's (real timing)
  double skip_share = 0;      // samples whose drive the plant never holds
};

Replay replay(const System& sys, Variant v, double lo, double hi, int runs, double seconds,
              const std::map<int, double>& age_law = {}) {
  const double T = sys.T, kp = sys.pi.kp, ki = sys.pi.ki;
  const discretize::PlantStepper rest(sys.plant, T);
  const long ticks = static_cast<long>(seconds / T) + 1, from = static_cast<long>(10.0 / T);
  Replay out;
  std::vector<double> age_p;
  std::vector<int> age_v;
  for (auto [a, p] : age_law) {
    age_v.push_back(a);
    age_p.push_back(p);
  }
  std::mt19937_64 rng(78);
  std::uniform_real_distribution<double> dl(lo, hi);
  std::normal_distribution<double> gauss(0.0, 1.0);
  double s = 0, s2 = 0, age_n = 0;
  for (int run = 0; run < runs; ++run) {
    // Timing first (it does not depend on the values): sample j sent at j T, arrives at t_j; processed in
    // arrival order (rank); its drive arrives at t_j + f (f drawn in processing order, as lib/sim does).
    std::vector<double> arrive(static_cast<std::size_t>(ticks)), noise(static_cast<std::size_t>(ticks));
    for (long j = 0; j < ticks; ++j) {
      arrive[static_cast<std::size_t>(j)] = j * T + dl(rng);
      noise[static_cast<std::size_t>(j)] = gauss(rng);
    }
    std::vector<long> order(static_cast<std::size_t>(ticks));
    for (long j = 0; j < ticks; ++j) order[static_cast<std::size_t>(j)] = j;
    std::stable_sort(order.begin(), order.end(), [&](long a, long b) {
      return arrive[static_cast<std::size_t>(a)] < arrive[static_cast<std::size_t>(b)];
    });
    std::vector<long> rank(static_cast<std::size_t>(ticks));
    std::vector<std::pair<double, long>> drives;  // (arrival at the plant, sample), in sending order
    for (long r = 0; r < ticks; ++r) {
      const long j = order[static_cast<std::size_t>(r)];
      rank[static_cast<std::size_t>(j)] = r;
      drives.push_back({arrive[static_cast<std::size_t>(j)] + dl(rng), j});
    }
    std::vector<std::pair<double, long>> by_arrival = drives;
    std::stable_sort(by_arrival.begin(), by_arrival.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    // held[k]: the sample behind the drive the plant holds at tick k (-1: none yet).
    std::vector<long> held(static_cast<std::size_t>(ticks), -1);
    {
      std::size_t q = 0;
      long cur = -1;
      for (long k = 0; k < ticks; ++k) {
        while (q < by_arrival.size() && by_arrival[q].first <= k * T + 1e-12) {
          const long j = by_arrival[q].second;
          if (v != Variant::newest || j > cur) cur = j;
          ++q;
        }
        held[static_cast<std::size_t>(k)] = cur;
      }
    }
    {
      std::vector<char> used(static_cast<std::size_t>(ticks), 0);
      long holds = 0, skips = 0, seen = 0;
      for (long k = from; k < ticks; ++k) {
        holds += held[static_cast<std::size_t>(k)] == held[static_cast<std::size_t>(k) - 1];
        if (held[static_cast<std::size_t>(k)] >= 0)
          used[static_cast<std::size_t>(held[static_cast<std::size_t>(k)])] = 1;
      }
      for (long j = from; j < ticks - 20; ++j, ++seen) skips += !used[static_cast<std::size_t>(j)];
      out.hold_share += static_cast<double>(holds) / static_cast<double>(ticks - from) / runs;
      out.skip_share += static_cast<double>(skips) / static_cast<double>(seen) / runs;
    }
    discretize::PlantStepper plant = rest;
    std::vector<double> y(static_cast<std::size_t>(ticks), 0.0), pref(static_cast<std::size_t>(ticks) + 1, 0.0);
    long pref_n = 0;  // pref[r] = sum of e2 over ranks < r, known up to pref_n
    double integral = 0, acc = 0, last_u = 0;
    long n = 0;
    for (long k = 0; k < ticks; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      y[kk] = plant.output();
      if (k >= from) {
        acc += y[kk] * y[kk];
        ++n;
      }
      long p = held[kk];
      if (v == Variant::iid_age || v == Variant::model) {
        int a = 0;
        if (v == Variant::model) {
          a = static_cast<int>(std::ceil((dl(rng) + dl(rng)) / T - 1e-9));
        } else {
          std::discrete_distribution<int> pick(age_p.begin(), age_p.end());
          a = age_v[static_cast<std::size_t>(pick(rng))];
        }
        p = k - a;
      }
      if (k >= from && p >= 0 && v != Variant::iid_age && v != Variant::model) {
        out.age[static_cast<int>(k - p)] += 1;
        age_n += 1;
      }
      double u = 0;
      if (p >= 0 || v == Variant::model || v == Variant::iid_age) {
        const bool fresh = v == Variant::real_age_fresh || v == Variant::iid_age || v == Variant::model;
        auto e2_of = [&](long i) {
          return -(i >= 0 ? y[static_cast<std::size_t>(i)] : 0.0) - noise[static_cast<std::size_t>(std::max(0L, i))];
        };
        const double e2 = fresh ? -(p >= 0 ? y[static_cast<std::size_t>(p)] : 0.0) - gauss(rng) : e2_of(p);
        if (v == Variant::held) {
          if (k > 0 && p == held[kk - 1]) {
            u = last_u;
          } else {
            u = kp * e2 + ki * integral;
            integral += e2;
          }
        } else if (v == Variant::real || v == Variant::newest) {
          const long r = rank[static_cast<std::size_t>(p)];
          for (; pref_n < r; ++pref_n) {
            const long i = order[static_cast<std::size_t>(pref_n)];  // processed before p: its sample is past
            pref[static_cast<std::size_t>(pref_n) + 1] = pref[static_cast<std::size_t>(pref_n)] + e2_of(i);
          }
          u = kp * e2 + ki * pref[static_cast<std::size_t>(r)];
        } else {
          u = kp * e2 + ki * integral;
          integral += e2;
        }
      }
      plant.step(u);
      last_u = u;
    }
    const double m = acc / static_cast<double>(n);
    s += m;
    s2 += m * m;
  }
  out.mean = s / runs;
  out.se = std::sqrt((s2 / runs - out.mean * out.mean) / (runs - 1));
  for (auto& [a, c] : out.age) c /= std::max(1.0, age_n);
  return out;
}

}  // namespace

TEST(Jump_EventLoop, WhatMakesTheRandomDelayVarianceDiffer) {
  // none under fig10's uniform:0.03:0.13 (each direction uniform on [0.015, 0.065] s), noise 1: the stationary
  // variance of e. N = 100 runs of 40 s per variant, the mean of e^2 over t >= 10 s; interval mean +- 4 se.
  // Checks: the replay of the event loop equals lib/sim's simulate --noise (same semantics, other random numbers),
  // the model replay equals analyze_jump's variance (same model, sampled); the variants between them attribute the
  // difference (printed; docs/analysis.md).
  System sys = paper();
  sys.pi.drive_min = -1e6;
  sys.pi.drive_max = 1e6;
  sys.pi.i_thres = 1e9;
  const double lo = 0.015, hi = 0.065;
  const int N = 100;
  const double secs = 40;
  const Replay real = replay(sys, Variant::real, lo, hi, N, secs);
  const Replay newest = replay(sys, Variant::newest, lo, hi, N, secs);
  const Replay held = replay(sys, Variant::held, lo, hi, N, secs);
  const Replay real_age = replay(sys, Variant::real_age, lo, hi, N, secs);
  const Replay fresh = replay(sys, Variant::real_age_fresh, lo, hi, N, secs);
  const Replay iid_age = replay(sys, Variant::iid_age, lo, hi, N, secs, real.age);
  const Replay model = replay(sys, Variant::model, lo, hi, N, secs);
  // lib/sim, the same loop (r = 10: its set-point, the variance about it), N runs of 40 s, t >= 10 s.
  SimOptions o;
  o.predictor = PredictorKind::none;
  o.network = sim::parse_delay_spec("uniform:0.03:0.13");
  o.setpoint = 10;
  o.duration = secs;
  o.noise = 1;
  const auto design = sim::make_design(sys, o);
  double s = 0, s2 = 0;
  for (int i = 0; i < N; ++i) {
    auto ro = sim::run_options(o);
    ro.seed = sim::mix_seed(9, static_cast<std::uint64_t>(i));
    const auto res = sim::simulate(design, ro);
    double a = 0;
    int n = 0;
    for (std::size_t k = 0; k < res.trace.y.size(); ++k)
      if (res.trace.t[k] >= 10) {
        a += (10 - res.trace.y[k]) * (10 - res.trace.y[k]);
        ++n;
      }
    a /= n;
    s += a;
    s2 += a * a;
  }
  const double sm = s / N, sse = std::sqrt((s2 / N - sm * sm) / (N - 1));
  LoopOptions lo_opt;
  const LoopModel m(sys, lo_opt);
  JumpOptions jo;
  jo.noise = 1;
  const double jv = analyze_jump(m, round_trip_distribution(o.network, sys.T), jo).variance_error;
  EXPECT_NEAR(real.mean, sm, 4 * std::hypot(real.se, sse)) << "the replay of the event loop against lib/sim";
  EXPECT_NEAR(model.mean, jv, 4 * model.se) << "the model replay against analyze_jump";
  // The attribution (measured, seed 78 of the replay; docs/analysis.md): the held drive's age law (iid_age) and its
  // correlation over the ticks with fresh noise (real_age_fresh) each move the model by less than 15 % of the gap
  // to the event loop; holding a drive's value, its sample's noise with it, for the ticks no newer drive arrives
  // (held) about half the gap; the integral of every processed sample, also those whose drive is never applied
  // (real), the other 40 %. Tying the noise to the sample with the model's integral instead (real_age) overshoots.
  const double gap = real.mean - model.mean;
  EXPECT_GT(gap, 20 * std::hypot(real.se, model.se));
  EXPECT_LT(std::abs(iid_age.mean - model.mean), 0.15 * gap);
  EXPECT_LT(std::abs(fresh.mean - model.mean), 0.15 * gap);
  EXPECT_GT(real_age.mean - model.mean, gap);
  EXPECT_GT(real_age.mean - real.mean, 0.25 * gap);
  EXPECT_GT(held.mean - fresh.mean, 0.3 * gap);
  EXPECT_GT(real.mean - held.mean, 0.3 * gap);
  double mean_age = 0, mean_d = 0;
  for (auto [a, p] : real.age) mean_age += a * p;
  const auto dist = round_trip_distribution(o.network, sys.T);
  for (std::size_t i = 0; i < dist.d.size(); ++i) mean_d += dist.d[i] * dist.p[i];
  std::printf("simulate %.6f +- %.6f; analyze_jump %.6f; replay %.6f\n", sm, sse, jv, real.mean);
  std::printf(
      "variant held %.4f +- %.4f; real timing: %.4f of the ticks hold the previous drive, %.4f of the samples' drives "
      "never held\n",
      held.mean, held.se, real.hold_share, real.skip_share);
  std::printf(
      "real %.4f +- %.4f | newest %.4f +- %.4f | real_age %.4f +- %.4f | real_age_fresh %.4f +- %.4f | "
      "iid_age %.4f +- %.4f | model %.4f +- %.4f\n",
      real.mean, real.se, newest.mean, newest.se, real_age.mean, real_age.se, fresh.mean, fresh.se, iid_age.mean,
      iid_age.se, model.mean, model.se);
  std::printf("held drive's age: mean %.3f samples (round trip d: %.3f); law:", mean_age, mean_d);
  for (auto [a, p] : real.age) std::printf(" %d:%.4f", a, p);
  std::printf("\n");
}

TEST(Jump_Bursty, StartWaitEqualsTheFirstDriveTickOfSimulate) {
  // As Jump_Startup's check, under bursts: the tick from which the plant applies its first drive over 4000 runs of
  // lib/sim against P(D0) from the channels' good start (the hidden chain's forward recursion); with frequent, long
  // bursts (good -> bad 0.1, bad -> good 0.1 per message: half the time in a burst once mixed) the start differs
  // from the stationary mixture's (printed beside: 6.55 against simulate's 5.08).
  const System sys = paper();
  SimOptions o;
  o.predictor = PredictorKind::none;
  o.network = bursty("bursty:0.03:0.13:0.5", 0.1, 0.1);
  o.duration = 1.2;
  o.setpoint = 10;
  const auto dist = round_trip_distribution(o.network, sys.T);
  const auto mixture = iid(dist);
  double mean_mix = 0;
  for (std::size_t k = 0; k < mixture.start.size(); ++k) mean_mix += static_cast<double>(k) * mixture.start[k];
  const auto design = sim::make_design(sys, o);
  const int n = 4000;
  const double mean_sim = expect_start_wait(dist, first_drive_ticks(design, o, 12, n), n);
  double mean_model = 0;
  for (std::size_t k = 0; k < dist.start.size(); ++k) mean_model += static_cast<double>(k) * dist.start[k];
  EXPECT_GT(std::abs(mean_mix - mean_sim), 1.0);
  std::printf("mean D0: simulate %.4f, model from the good start %.4f, stationary mixture %.4f\n", mean_sim, mean_model,
              mean_mix);
}
