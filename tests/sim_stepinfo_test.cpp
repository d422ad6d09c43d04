// lib/sim step information (step.hpp) in every run and in the Monte Carlo summaries:
// - closed forms: a first-order response r(1 - e^{-t/tau}) has rise time tau ln 9 (10-90 %), settling time
//   tau ln(1/band), no overshoot; a second-order one (zeta, wn) overshoots 100 exp(-zeta pi / sqrt(1 - zeta^2)) %
//   at t_p = pi / (wn sqrt(1 - zeta^2));
// - an independent implementation on the same trajectory: lib/freq's step_info (tested against the MATLAB
//   stepinfo values of python-control's timeresp_test.py, tests/freq_stepinfo_test.cpp) on the recorded trace
//   of run i (seed mix_seed(seed, i)) equals the Monte Carlo's per-run StepMetrics, and the summaries are the
//   nearest-rank percentiles of those.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "wncs/core/error.hpp"
#include "wncs/freq/stepinfo.hpp"
#include "wncs/sim/loop.hpp"
#include "wncs/sim/step.hpp"

namespace {

using namespace wncs;
using namespace wncs::sim;

TEST(Sim_StepMetrics, FirstOrderClosedForms) {
  const double tau = 0.5, T = 1e-4, r = 100;
  std::vector<double> y;
  const int n = 60000;  // 12 tau: still strictly increasing in double precision
  for (int k = 0; k <= n; ++k) y.push_back(r * (1 - std::exp(-k * T / tau)));
  // Normalised by the last sample yf = r (1 - e^{-12}): z(t) = level at t = -tau ln(1 - level (1 - e^{-12})),
  // i.e. tau ln 9 for the rise and tau ln(1 / band) for the settling up to O(e^{-12}).
  const double q = 1 - std::exp(-12.0);
  auto at = [&](double level) { return -tau * std::log(1 - level * q); };
  for (double band : {0.02, 0.05}) {
    auto s = step_metrics(y, T, r, band);
    ASSERT_TRUE(s.valid);
    // Linear interpolation of an exponential: error O(T^2 / tau).
    EXPECT_NEAR(s.rise_time, at(0.9) - at(0.1), 1e-7);
    EXPECT_NEAR(s.rise_time, tau * std::log(9.0), 1e-4);
    EXPECT_NEAR(s.settling_time, at(1 - band), 1e-7);
    EXPECT_NEAR(s.settling_time, tau * std::log(1 / band), 1e-3);  // e^{-12} tau / band
    EXPECT_EQ(s.overshoot_percent, 0.0);
    EXPECT_EQ(s.undershoot_percent, 0.0);
    EXPECT_DOUBLE_EQ(s.peak, y.back());  // monotone: the last sample is the peak
    EXPECT_NEAR(s.peak_time, n * T, 1e-12);
    EXPECT_NEAR(s.steady_state_error, r * std::exp(-12.0), 1e-9);
  }
}

TEST(Sim_StepMetrics, SecondOrderOvershootAndPeakTime) {
  const double zeta = 0.3, wn = 4, T = 1e-4, wd = wn * std::sqrt(1 - zeta * zeta);
  std::vector<double> y;
  for (int k = 0; k * T <= 20; ++k) {
    const double t = k * T;
    y.push_back(1 -
                std::exp(-zeta * wn * t) * (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t)));
  }
  auto s = step_metrics(y, T, 1.0, 0.02);
  EXPECT_NEAR(s.overshoot_percent, 100 * std::exp(-zeta * M_PI / std::sqrt(1 - zeta * zeta)), 1e-4);
  EXPECT_NEAR(s.peak_time, M_PI / wd, T);
  EXPECT_NEAR(s.peak, 1 + std::exp(-zeta * M_PI / std::sqrt(1 - zeta * zeta)), 1e-6);
}

TEST(Sim_StepMetrics, NoStepAndNotRisen) {
  auto none = step_metrics({0, 0, 0}, 0.1, 1, 0.02);
  EXPECT_FALSE(none.valid);
  EXPECT_TRUE(std::isnan(none.rise_time));
  // y rises to its final value at once: rise time from the first sample, settled at 0.
  auto jump = step_metrics({1, 1, 1}, 0.1, 1, 0.02);
  EXPECT_TRUE(jump.valid);
  EXPECT_EQ(jump.rise_time, 0.0);
  EXPECT_EQ(jump.settling_time, 0.0);
}

void expect_same(const StepMetrics& m, const freq::StepInfo& f) {
  ASSERT_TRUE(m.valid);
  ASSERT_TRUE(f.rise_time.has_value());
  ASSERT_TRUE(f.settling_time.has_value());
  EXPECT_NEAR(m.rise_time, *f.rise_time, 1e-9);
  EXPECT_NEAR(m.settling_time, *f.settling_time, 1e-9);
  EXPECT_NEAR(m.overshoot_percent, f.overshoot, 1e-9);
  EXPECT_NEAR(m.undershoot_percent, f.undershoot, 1e-9);
  EXPECT_NEAR(m.peak, f.peak, 1e-9);
  EXPECT_NEAR(m.peak_time, f.peak_time, 1e-9);
  EXPECT_NEAR(m.steady_state_error, *f.steady_state_error, 1e-9);
}

TEST(Sim_StepMetrics, MonteCarloRunsAgreeWithFreqStepInfoOnTheirTrajectories) {
  const System sys = system_from_config(Config::builtin_default());
  SimOptions o = scenario("fig12");
  o.duration = 8;
  o.settling_band = 0.05;
  const design::Design d = make_design(sys, o);
  const RunOptions run = run_options(o);
  const int runs = 7;
  const MonteCarloResult mc = monte_carlo(d, run, runs, 2);
  freq::StepInfoOptions fo;
  fo.settling_band = 0.05;
  fo.target = o.setpoint;
  std::vector<double> rise, settle, peak;
  for (int i = 0; i < runs; ++i) {
    RunOptions one = run;
    one.seed = mix_seed(run.seed, static_cast<std::uint64_t>(i));
    const SimResult r = simulate(d, one);
    const freq::StepInfo f = freq::step_info(r.trace.t, r.trace.y, fo);
    SCOPED_TRACE(i);
    expect_same(mc.per_run[static_cast<std::size_t>(i)].step, f);
    expect_same(r.metrics.step, f);
    rise.push_back(*f.rise_time);
    settle.push_back(*f.settling_time);
    peak.push_back(f.peak);
  }
  // Nearest-rank percentiles of 7 values: the median is the 4th smallest, p95 the 7th.
  auto nth = [](std::vector<double> v, std::size_t k) {
    std::sort(v.begin(), v.end());
    return v[k];
  };
  EXPECT_NEAR(mc.step.rise_time.median, nth(rise, 3), 1e-9);
  EXPECT_NEAR(mc.step.rise_time.p95, nth(rise, 6), 1e-9);
  EXPECT_NEAR(mc.step.settling_time.median, nth(settle, 3), 1e-9);
  EXPECT_NEAR(mc.step.peak.min, nth(peak, 0), 1e-9);
  EXPECT_NEAR(mc.step.peak.max, nth(peak, 6), 1e-9);
  EXPECT_EQ(mc.step.rise_time.count, runs);
  EXPECT_EQ(mc.step.settling_band, 0.05);
  EXPECT_NE(mc.per_run[0].step.rise_time, mc.per_run[1].step.rise_time);  // the runs differ
}

TEST(Sim_StepMetrics, BadSettlingBandIsRefused) {
  const System sys = system_from_config(Config::builtin_default());
  SimOptions o = scenario("fig10");
  o.duration = 1;
  for (double b : {0.0, 1.0, -0.1}) {
    o.settling_band = b;
    EXPECT_THROW(simulate(make_design(sys, o), run_options(o)), InputError) << b;
    EXPECT_THROW(monte_carlo(make_design(sys, o), run_options(o), 2, 1), InputError) << b;
  }
}

}  // namespace
