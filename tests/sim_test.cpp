// lib/sim: network, closed-loop simulation, Monte Carlo (the sampled-loop margin: tests/loop_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <string>

#include "wncs/approx/series.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/poly.hpp"
#include "wncs/discretize/predictor.hpp"
#include "wncs/sim/loop.hpp"

namespace {

using namespace wncs;
using namespace wncs::sim;

System paper() { return system_from_config(Config::builtin_default()); }

// The tests' settings-by-name calls: the library's API takes a Design and RunOptions only.
SimResult simulate(const System& sys, const SimOptions& o) {
  return sim::simulate(make_design(sys, o), run_options(o));
}
MonteCarloResult monte_carlo(const System& sys, const SimOptions& o, int runs, unsigned threads) {
  return sim::monte_carlo(make_design(sys, o), run_options(o), runs, threads);
}
wncs_ctrl_config runtime_config(const System& sys, const SimOptions& o) {
  return runtime::make_controller_config(make_design(sys, o)).config;
}

TEST(Simulator_Seed, IsDeterministicPerSeedAndVariesAcrossSeeds) {
  System sys = paper();
  SimOptions o = scenario("fig12");
  o.duration = 10;
  o.network.loss = 0.1;
  auto a = simulate(sys, o), b = simulate(sys, o);
  ASSERT_EQ(a.trace.y.size(), b.trace.y.size());
  for (std::size_t i = 0; i < a.trace.y.size(); ++i) ASSERT_EQ(a.trace.y[i], b.trace.y[i]);
  EXPECT_EQ(a.metrics.iae, b.metrics.iae);
  o.seed = 2;
  auto c = simulate(sys, o);
  EXPECT_NE(a.metrics.iae, c.metrics.iae);
}

TEST(Simulator_Metrics, IaeAndIseAgreeWithTheTrace) {
  System sys = paper();
  SimOptions o = scenario("fig10");
  o.duration = 10;
  auto r = simulate(sys, o);
  double iae = 0, ise = 0, ymax = 0;
  for (std::size_t i = 0; i < r.trace.y.size(); ++i) {
    double e = r.trace.setpoint[i] - r.trace.y[i];
    iae += std::abs(e) * sys.T;
    ise += e * e * sys.T;
    ymax = std::max(ymax, r.trace.y[i]);
  }
  EXPECT_NEAR(r.metrics.iae, iae, 1e-9 * iae);
  EXPECT_NEAR(r.metrics.ise, ise, 1e-9 * ise);
  EXPECT_NEAR(r.metrics.overshoot_percent, std::max(0.0, ymax - 100.0), 1e-9);
  EXPECT_EQ(r.trace.t.size(), static_cast<std::size_t>(std::llround(10 / sys.T)) + 1);
  EXPECT_GE(r.metrics.duty_min_percent, 0.0);
  EXPECT_LE(r.metrics.duty_max_percent, 100.0);
  // Every drive sent is either lost or arrived; no loss configured.
  EXPECT_EQ(r.counters.drives_lost, 0u);
  EXPECT_EQ(r.counters.drives_sent, r.counters.controller_steps);
}

SimOptions constant_delay(double rtt, PredictorKind p, double duration) {
  SimOptions o;
  o.predictor = p;
  o.network = parse_delay_spec("constant:" + std::to_string(rtt));
  o.duration = duration;
  o.setpoint = 100.0;
  return o;
}

// The DSP's table is the plant's ZOH model: for G(s) = K/(s + p) the closed form is
// (K/p)(1 - e^{-pT}) z^-1 / (1 - e^{-pT} z^-1) (computed here, not by lib/discretize).
TEST(Simulator_Dsp, RuntimeConfigHoldsTheZohModelAndTheLineFits) {
  System sys = paper();
  SimOptions o;
  o.predictor = PredictorKind::dsp;
  o.fractional = true;
  auto c = runtime_config(sys, o);
  const double a = std::exp(-3.888 * 0.02), b = 4.159 / 3.888 * (1 - a);
  EXPECT_EQ(c.predictor, WNCS_PRED_DSP);
  EXPECT_EQ(c.fractional, 1u);
  ASSERT_EQ(c.table.n_pow, 1u);
  ASSERT_EQ(c.table.n_num, 2u);
  ASSERT_EQ(c.table.n_den, 2u);
  EXPECT_EQ(c.table.num[0][0], 0.0f);
  EXPECT_NEAR(c.table.num[1][0], b, 1e-7);
  EXPECT_NEAR(c.table.den[0][0], 1.0, 1e-12);
  EXPECT_NEAR(c.table.den[1][0], -a, 1e-7);
  EXPECT_EQ(wncs_dsp_line_size(&c), 50);
  o.tm_max = 20.0;  // 1000 samples: beyond the host's line
  try {
    runtime_config(sys, o);
    ADD_FAILURE() << "a line longer than WNCS_RT_DSP_LINE must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tm_max"), std::string::npos) << e.what();
  }
}

// The pole property in the simulator: with the exact model and the delay line pinned at the true round
// trip (tm_min = tm_max = d T; a constant RTT in ((d-1)T, dT] acts as d samples), the loop is the same
// loop for every d, delayed: y_d(k + d) = y_1(k + 1). Without a predictor the loop is unstable at d = 25.
TEST(Simulator_Dsp, ExactLineMakesEveryConstantDelayTheSameLoopDelayed) {
  System sys = paper();
  auto pinned = [&](int d) {
    SimOptions o = constant_delay((d - 0.5) * sys.T, PredictorKind::dsp, 20.0);
    o.tm_min = o.tm_max = d * sys.T;
    return simulate(sys, o);
  };
  const auto one = pinned(1);
  const std::size_t n = one.trace.y.size();
  EXPECT_NEAR(one.trace.y.back(), 100.0, 0.1);
  for (int d : {5, 18, 25, 50}) {
    const auto r = pinned(d);
    ASSERT_EQ(r.trace.y.size(), n);
    for (std::size_t k = 0; k + static_cast<std::size_t>(d) < n; ++k)
      ASSERT_NEAR(r.trace.y[k + static_cast<std::size_t>(d)], one.trace.y[k + 1], 2e-3) << "d " << d << " k " << k;
  }
  EXPECT_FALSE(simulate(sys, constant_delay(24.5 * sys.T, PredictorKind::none, 20.0)).metrics.stable);
}

// With the estimator supplying t_m (the default clamp [0, 1] s) the DSP settles at every constant delay
// up to its line, and beyond the line (t_m clamped at tm_max, d = L too short) it loses the loop.
TEST(Simulator_Dsp, EstimatedDelayKeepsTheLoopStableUpToTheLine) {
  System sys = paper();
  for (double d : {3.5, 18.5, 30.5, 49.5}) {
    auto r = simulate(sys, constant_delay(d * sys.T, PredictorKind::dsp, 30.0));
    EXPECT_TRUE(r.metrics.stable) << "RTT " << d << " T";
    EXPECT_LT(std::abs(r.metrics.steady_state_error), 0.5) << "RTT " << d << " T";
  }
  SimOptions o = constant_delay(0.5 * 1.5 * 1.9, PredictorKind::dsp, 30.0);  // RTT 1.425 s, line 0.5 s
  o.tm_max = 0.5;
  EXPECT_FALSE(simulate(sys, o).metrics.stable);
}

TEST(Predictor_Table, FloatTableMatchesTheDiscretizedFilterAndHasZeroDcGain) {
  System sys = paper();
  for (std::string name : {"dfr", "pade"}) {
    auto f = discretize::predictor_filter(approx::series_by_name(name), sys.plant, sys.T);
    wncs_tau_table t = tau_table(f);
    for (double tau : {0.0, 0.06, 0.3, 0.6}) {
      auto c = discretize::evaluate(f, tau);
      float b[WNCS_RT_MAX_COEFFS], a[WNCS_RT_MAX_COEFFS];
      ASSERT_EQ(wncs_tau_table_eval(&t, static_cast<float>(tau), b, a), 0);
      double sb = 0, sa = 0;
      for (std::size_t k = 0; k < c.num.size(); ++k) {
        EXPECT_NEAR(b[k], c.num[k], 1e-5 * (1 + std::abs(c.num[k]))) << name << " tau " << tau;
        sb += b[k];
      }
      for (std::size_t k = 0; k < c.den.size(); ++k) {
        EXPECT_NEAR(a[k], c.den[k], 1e-5 * (1 + std::abs(c.den[k]))) << name << " tau " << tau;
        sa += a[k];
      }
      if (tau > 0) {
        EXPECT_LT(std::abs(sb / sa), 1e-3) << name << ": G_sp(1) must vanish, tau " << tau;
      }
    }
  }
}

TEST(Runtime_Adaptor, ConfigIsTheDesignAndTheTableEvaluatesToTheExactFilter) {
  // The adaptor's configuration against the design it came from, and its float table against the
  // exact double evaluation of the same filter (discretize::evaluate), the independent computation.
  System sys = paper();
  SimOptions o = scenario("fig12");
  o.tm_max = 0.8;
  const design::Design d = make_design(sys, o);
  const runtime::ControllerSetup s = runtime::make_controller_config(d);
  EXPECT_EQ(s.config.kp, static_cast<float>(sys.pi.kp));
  EXPECT_EQ(s.config.setpoint, static_cast<float>(d.setpoint));
  EXPECT_EQ(s.config.predictor, WNCS_PRED_ASP);
  EXPECT_EQ(s.config.est.T_us, 20000u);
  EXPECT_EQ(s.config.est.tm_cap_us, 10000000u);  // max(tm_max, 10 s)
  ASSERT_TRUE(s.filter.has_value());
  for (double tau : {0.0, 0.3, 0.8}) {
    float b[WNCS_RT_MAX_COEFFS], a[WNCS_RT_MAX_COEFFS];
    ASSERT_EQ(wncs_tau_table_eval(&s.config.table, static_cast<float>(tau), b, a), 0);
    auto exact = discretize::evaluate(*s.filter, tau);
    for (std::size_t k = 0; k < exact.num.size(); ++k) EXPECT_NEAR(b[k], exact.num[k], 1e-5) << tau;
    for (std::size_t k = 0; k < exact.den.size(); ++k) EXPECT_NEAR(a[k], exact.den[k], 1e-5) << tau;
  }
  const runtime::TableCheck ch = runtime::check_float_table(s, d.predictor);
  EXPECT_EQ(ch.points, 201);
  EXPECT_DOUBLE_EQ(ch.tm_hi, 0.8);
  EXPECT_LT(ch.max_abs_error, 1e-5);
  o.predictor = PredictorKind::none;
  EXPECT_FALSE(runtime::make_controller_config(make_design(sys, o)).filter.has_value());
}

TEST(MonteCarlo_Threads, ResultDoesNotDependOnTheThreadCount) {
  System sys = paper();
  SimOptions o = scenario("fig12");
  o.duration = 5;
  auto one = monte_carlo(sys, o, 8, 1), two = monte_carlo(sys, o, 8, 2);
  ASSERT_EQ(one.per_run.size(), 8u);
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(one.per_run[i].iae, two.per_run[i].iae);
  EXPECT_EQ(one.iae.median, two.iae.median);
  EXPECT_LE(one.iae.min, one.iae.median);
  EXPECT_LE(one.iae.median, one.iae.p95);
  EXPECT_LE(one.iae.p95, one.iae.max);
  EXPECT_NE(one.per_run[0].iae, one.per_run[1].iae);  // runs draw different delays
}

TEST(Simulator_Robustness, HeavyLossKeepsEverythingFiniteAndInRange) {
  System sys = paper();
  SimOptions o = scenario("fig12");
  o.duration = 10;
  o.network.loss = 0.3;
  auto r = simulate(sys, o);
  EXPECT_GT(r.counters.drives_lost + r.counters.feedback_lost, 0u);
  for (double v : r.trace.y) ASSERT_TRUE(std::isfinite(v));
  for (double v : r.trace.drive_percent) {
    ASSERT_GE(v, 0.0);
    ASSERT_LE(v, 100.0);
  }
  for (double v : r.trace.tm) {
    ASSERT_GE(v, o.tm_min);
    ASSERT_LE(v, o.tm_max + 1e-6);
  }
}

TEST(Network_Input, BadSpecsGetOneClearError) {
  auto msg = [](auto f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg([] { parse_delay_spec("uniform:-0.1:0.2"); }).find(">= 0"), std::string::npos);
  EXPECT_NE(msg([] { parse_delay_spec("uniform:0.3:0.2"); }).find("MIN must be <= MAX"), std::string::npos);
  EXPECT_NE(msg([] { parse_delay_spec("gauss:1:2"); }).find("uniform:MIN:MAX"), std::string::npos);
  EXPECT_NE(msg([] { parse_delay_spec("uniform:a:2"); }).find("not a finite number"), std::string::npos);
  EXPECT_NE(msg([] { parse_delay_spec("trace:/nonexistent.csv"); }).find("cannot read"), std::string::npos);
  EXPECT_NE(msg([] { scenario("fig13"); }).find("fig10, fig11, fig12"), std::string::npos);
  EXPECT_NE(msg([] { predictor_from_name("smith"); }).find("none, csp, asp"), std::string::npos);
  NetworkOptions n;
  n.loss = 1.5;
  EXPECT_NE(msg([&] { validate(n); }).find("loss must be in [0, 1]"), std::string::npos);
  n.loss = 0;
  n.duplicate = -0.1;
  EXPECT_NE(msg([&] { validate(n); }).find("duplicate must be in [0, 1]"), std::string::npos);
  SimOptions o;
  o.duration = -1;
  EXPECT_NE(msg([&] { simulate(paper(), o); }).find("duration"), std::string::npos);
}

TEST(Network_Duplicate, CopiesAtTheRateNeverEarlierAndTheOriginalsUnchanged) {
  NetworkOptions n = parse_delay_spec("uniform:0.2:0.4");
  n.loss = 0.1;
  NetworkOptions d = n;
  d.duplicate = 0.3;
  Network plain(n, 11), dup(d, 11);
  int copies = 0, delivered = 0;
  const int N = 20000;
  for (int i = 0; i < N; ++i) {
    double a = plain.backward(), b = dup.backward();
    ASSERT_EQ(a, b) << i;  // the copies come from streams of their own
    double c = dup.backward_copy(b);
    if (b < 0) {
      EXPECT_LT(c, 0.0);  // a lost message has no copy
      continue;
    }
    ++delivered;
    if (c < 0) continue;
    ++copies;
    EXPECT_GE(c, b);    // never before the original
    EXPECT_LE(c, 0.2);  // and within the model's range
  }
  EXPECT_NEAR(static_cast<double>(copies) / delivered, 0.3, 4 * std::sqrt(0.3 * 0.7 / delivered));
  EXPECT_LT(Network(n, 11).forward_copy(0.1), 0.0);  // duplicate = 0: never
}

TEST(Simulator_Duplicate, CopiesAreCountedAndTheLoopStillRegulates) {
  System sys = paper();
  SimOptions o = scenario("fig10");
  o.duration = 20;
  auto base = simulate(sys, o);
  o.network.duplicate = 0.3;
  auto r = simulate(sys, o);
  // Every plant sample is sent once; about 30 % of them arrive twice, and each arrival is a controller step.
  EXPECT_EQ(r.counters.feedback_sent, base.counters.feedback_sent);
  double f = static_cast<double>(r.counters.feedback_duplicated) / static_cast<double>(r.counters.feedback_sent);
  EXPECT_NEAR(f, 0.3, 4 * std::sqrt(0.3 * 0.7 / static_cast<double>(r.counters.feedback_sent)));
  EXPECT_GT(r.counters.drives_duplicated, 0u);
  // Arrivals = sent - lost + copies, less those still in flight when the run ends (sent in the last
  // rtt_max / 2, an original and a copy each).
  const auto arrivals = r.counters.feedback_sent - r.counters.feedback_lost + r.counters.feedback_duplicated;
  const auto in_flight = static_cast<std::uint64_t>(2 * std::ceil(0.5 * o.network.rtt_max / sys.T) + 2);
  EXPECT_LE(r.counters.controller_steps, arrivals);
  EXPECT_GE(r.counters.controller_steps + in_flight, arrivals);
  EXPECT_TRUE(r.metrics.stable);
  EXPECT_LT(std::fabs(r.metrics.steady_state_error), 0.01 * o.setpoint);
  // The estimator ignores a repeated answer, so every RTT it reports lies in the network's range + T.
  for (double v : r.trace.rtt)
    if (v > 0) {
      EXPECT_GE(v, o.network.rtt_min - 1e-6);
      EXPECT_LE(v, o.network.rtt_max + sys.T + 1e-6);
    }
}

TEST(Network_Uniform, DelaysStayInTheirRangeAndLossRateMatches) {
  NetworkOptions n = parse_delay_spec("uniform:0.2:0.4");
  n.loss = 0.25;
  Network net(n, 7);
  int lost = 0;
  const int N = 20000;
  for (int i = 0; i < N; ++i) {
    double f = net.forward();
    if (f < 0) {
      ++lost;
      continue;
    }
    EXPECT_GE(f, 0.1);
    EXPECT_LE(f, 0.2);
  }
  // Binomial: 4 standard deviations.
  EXPECT_NEAR(static_cast<double>(lost) / N, 0.25, 4 * std::sqrt(0.25 * 0.75 / N));
}

}  // namespace

namespace {

TEST(Network_Bursty, BadStateStretchesDelaysWithinItsBound) {
  wncs::sim::NetworkOptions n = wncs::sim::parse_delay_spec("bursty:0.1:0.2:0.8");
  wncs::sim::Network net(n, 11);
  int beyond = 0;
  for (int i = 0; i < 20000; ++i) {
    double b = net.backward();
    ASSERT_GE(b, 0.05);
    ASSERT_LE(b, 0.4);
    beyond += b > 0.1;
  }
  // Stationary share of the bad state: p_gb / (p_gb + p_bg) = 0.02 / 0.22 = 9 %.
  EXPECT_NEAR(beyond / 20000.0, 0.02 / 0.22, 0.03);
  EXPECT_THROW(wncs::sim::parse_delay_spec("bursty:0.1:0.2:0.15"), wncs::InputError);
}

TEST(Network_Trace, CyclesTheRecordedDelays) {
  auto n = wncs::sim::parse_delay_spec("trace:" + std::string(WNCS_SOURCE_DIR) + "/examples/delay-trace.csv");
  ASSERT_EQ(n.trace_forward.size(), 6u);
  wncs::sim::Network net(n, 1);
  for (int round = 0; round < 2; ++round)
    for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(net.forward(), n.trace_forward[i]);
}

}  // namespace

namespace {
// The sampling instant k T nearest t (the trace holds one row per plant tick from t = 0).
std::size_t tick_at(double t, double T) { return static_cast<std::size_t>(std::lround(t / T)); }
}  // namespace

// A link outage [5.005, 7.005) s under a constant RTT of 0.11 s (0.055 s each way), so every instant is known in
// closed form, at least 5 ms from any tick: the last feedback sent before the outage (the sample of 5.00 s) reaches
// the controller at 5.055 s; the last drive (sent at the arrival of the sample of 4.94 s, 4.995 s) the plant at
// 5.05 s. With the default link_timeout tm_max + 3 T = 1.06 s the plant applies safe_drive from its first tick at or
// after 6.11 s (6.12 s); the controller skips its ticks from 6.12 s (>= 5.055 + 1.06) until the first feedback after
// the outage (the sample of 7.02 s, at 7.075 s): 6.12 .. 7.06 s, 48 ticks; the drive that feedback triggers reaches
// the plant at 7.13 s, applied from the tick of 7.14 s. Lost to the outage: the samples 5.02 .. 7.00 s (100) and the
// drives sent at 5.015, 5.035 and 5.055 s (3).
TEST(Simulator_Outage, PlantFailsSafeAfterTheTimeoutAndTheControllerFreezesUntilFeedback) {
  System sys = paper();
  SimOptions o;
  o.network = parse_delay_spec("constant:0.11", o.network, "--delay");
  o.duration = 10;
  o.outage_start = 5.005;
  o.outage_duration = 2;
  const double T = sys.T;
  for (const double safe : {0.0, 40.0}) {
    o.safe_drive = safe;
    const auto r = simulate(sys, o);
    const auto& d = r.trace.drive_percent;
    const double safe_duty = safe / 255.0 * 100.0;
    EXPECT_EQ(r.counters.failsafe_entries, 1u);
    EXPECT_EQ(r.counters.frozen_ticks, 48u);
    EXPECT_EQ(r.counters.outage_lost, 100u + 3u);
    // Until the timeout the plant holds the last drive (not the safe one), from 6.12 s to 7.12 s the safe drive.
    EXPECT_NE(d[tick_at(6.10, T)], safe_duty);
    EXPECT_EQ(d[tick_at(6.10, T)], d[tick_at(5.06, T)]);
    for (double t = 6.12; t < 7.125; t += T) ASSERT_EQ(d[tick_at(t, T)], safe_duty) << "t = " << t;
    EXPECT_NE(d[tick_at(7.14, T)], safe_duty);
    // t_m is frozen while the controller hears nothing: the same at every tick from 6.12 s to 7.06 s.
    for (double t = 6.12; t < 7.065; t += T) ASSERT_EQ(r.trace.tm[tick_at(t, T)], r.trace.tm[tick_at(6.12, T)]);
    // ... and the loop recovers: back within 5 % of r by the end.
    EXPECT_NEAR(r.trace.y.back(), 100.0, 5.0);
  }
  // Without the outage nothing of this happens (the plant's boot fail-safe ends with the first drive).
  o.outage_duration = 0;
  o.safe_drive = 0;
  const auto r = simulate(sys, o);
  EXPECT_EQ(r.counters.failsafe_entries + r.counters.frozen_ticks + r.counters.outage_lost, 0u);
}

TEST(Simulator_Outage, BadSettingsGetOneClearError) {
  System sys = paper();
  SimOptions o;
  o.duration = 2;
  o.safe_drive = 300;  // beyond drive_max 255
  EXPECT_THROW(simulate(sys, o), InputError);
  o.safe_drive = 0;
  o.link_timeout = 100;
  EXPECT_THROW(simulate(sys, o), InputError);
  o.link_timeout = 0;
  o.outage_start = -1;
  o.outage_duration = 1;
  EXPECT_THROW(simulate(sys, o), InputError);
}

// The periodic controller keeps the plant's clock: under fig12's delays the DSP stays stable with 30 %
// loss in every run, its IAE median within 1.3 times the lossless one, and 30 % duplicates change the
// IAE median by under 5 % (docs/simulation.md's table, there over 100 runs). The per-arrival controller
// (Algorithm 1 as printed) loses stability in most runs at 30 % loss (its model's clock drifts).
TEST(Simulator_Periodic, DspUnderLossAndDuplicatesKeepsThePlantsClock) {
  const System sys = paper();
  SimOptions o = scenario("fig12");
  o.predictor = PredictorKind::dsp;
  o.timing = design::Timing::periodic;
  o.record = false;
  const int runs = 24;
  const auto lossless = monte_carlo(sys, o, runs, 2);
  EXPECT_EQ(lossless.stable_share, 1.0);
  o.network.loss = 0.3;
  const auto lossy = monte_carlo(sys, o, runs, 2);
  EXPECT_EQ(lossy.stable_share, 1.0);
  EXPECT_LE(lossy.iae.median, 1.3 * lossless.iae.median);
  o.network.loss = 0.0;
  o.network.duplicate = 0.3;
  const auto dup = monte_carlo(sys, o, runs, 2);
  EXPECT_EQ(dup.stable_share, 1.0);
  EXPECT_NEAR(dup.iae.median, lossless.iae.median, 0.05 * lossless.iae.median);
  o.network.duplicate = 0.0;
  o.network.loss = 0.3;
  o.timing = design::Timing::per_arrival;
  const auto paper_mode = monte_carlo(sys, o, runs, 2);
  EXPECT_LT(paper_mode.stable_share, 0.8);
}

// In the periodic mode the controller steps once per tick from the first arrival on, whatever the link
// loses or repeats, and the plant applies only the newest drive (a run with duplicates has as many steps).
TEST(Simulator_Periodic, OneStepPerTickFromTheFirstArrival) {
  const System sys = paper();
  SimOptions o = scenario("fig10");
  o.timing = design::Timing::periodic;
  o.duration = 4.0;
  o.network.loss = 0.2;
  const auto a = simulate(sys, o);
  o.network.duplicate = 0.5;
  const auto b = simulate(sys, o);
  EXPECT_GT(a.counters.controller_steps, 190u);
  EXPECT_LE(a.counters.controller_steps, a.counters.ticks);
  EXPECT_EQ(a.counters.controller_steps, b.counters.controller_steps);
  EXPECT_GT(b.counters.feedback_duplicated, 0u);
}
