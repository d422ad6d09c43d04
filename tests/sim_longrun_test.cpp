// Long runs of lib/sim: memory bounded (the metrics and the step information as running sums and extremes, the
// trace thinned to sim::kTraceRows rows) and the predictor's float state (the integral, the model recursion,
// the delay line) as steady after a day as after 20 s.
// - StepAccumulator equals step_metrics over the stored samples bit for bit (the definitions of step.hpp, the
//   reference, checked against lib/freq's step_info in sim_stepinfo_test.cpp), on sequences that exercise
//   each of its kept sets: random, monotone both ways, a negative step, decaying oscillations, plateaus;
// - the running metrics equal a direct computation over the full trace of a run short enough to keep it;
// - a day of fig12 with the digital predictor and 10 % loss: stable, not oscillating, and its steady-state error
//   equal to the 20 s run's within 4 standard deviations of a 20 s run's estimate (measured by batch means on an
//   hour of the same loop), and equal to the hour's within 4 standard deviations of the hour's estimate.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "wncs/core/error.hpp"
#include "wncs/sim/loop.hpp"
#include "wncs/sim/step.hpp"

namespace {

using namespace wncs;
using namespace wncs::sim;

void expect_same_bits(double a, double b, const char* what) {
  if (std::isnan(a) || std::isnan(b))
    EXPECT_TRUE(std::isnan(a) && std::isnan(b)) << what << ": " << a << " vs " << b;
  else
    EXPECT_EQ(a, b) << what;
}

void expect_streamed_equals_stored(const std::vector<double>& y, double T, double r, double band) {
  StepAccumulator acc(T, r, band);
  for (double v : y) acc.add(v);
  const StepMetrics a = acc.finish(), b = step_metrics(y, T, r, band);
  ASSERT_EQ(a.valid, b.valid);
  expect_same_bits(a.rise_time, b.rise_time, "rise_time");
  expect_same_bits(a.settling_time, b.settling_time, "settling_time");
  expect_same_bits(a.overshoot_percent, b.overshoot_percent, "overshoot");
  expect_same_bits(a.undershoot_percent, b.undershoot_percent, "undershoot");
  expect_same_bits(a.peak, b.peak, "peak");
  expect_same_bits(a.peak_time, b.peak_time, "peak_time");
  expect_same_bits(a.steady_state_error, b.steady_state_error, "steady_state_error");
  expect_same_bits(a.y_final, b.y_final, "y_final");
}

TEST(LongRun_StepAccumulator, EqualsTheStoredTraceBitForBit) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, 1);
  const double T = 0.02;
  for (int trial = 0; trial < 200; ++trial) {
    SCOPED_TRACE(trial);
    const int n = 2 + static_cast<int>(rng() % 3000);
    const double sign = trial % 3 == 0 ? -1.0 : 1.0, zeta = 0.05 + 0.9 * (trial % 7) / 7.0;
    const double level = trial % 5 == 0 ? 0.0 : 2.0 * (trial % 4);  // 0: pure noise around 0 + offset
    std::vector<double> y;
    for (int k = 0; k < n; ++k) {
      const double t = k * T, wd = 3 * std::sqrt(1 - zeta * zeta);
      double v = sign * (1 - std::exp(-3 * zeta * t) * std::cos(wd * t));  // a decaying oscillation to +-1
      if (trial % 4 == 1) v = sign * (1 - std::exp(-t));                   // monotone
      if (trial % 4 == 2) v = std::round(8 * v) / 8;                       // plateaus (ties everywhere)
      v += level + (trial % 2 ? 0.05 * noise(rng) : 0.0);
      y.push_back(v);
    }
    for (double band : {0.02, 0.05, 0.3}) expect_streamed_equals_stored(y, T, 1.0, band);
  }
  // Degenerate ones: too short, ending at 0, non-finite inside.
  expect_streamed_equals_stored({}, T, 1, 0.02);
  expect_streamed_equals_stored({1.0}, T, 1, 0.02);
  expect_streamed_equals_stored({0.5, 1.0, 0.0}, T, 1, 0.02);
  expect_streamed_equals_stored({0.5, NAN, 1.0}, T, 1, 0.02);
  expect_streamed_equals_stored({0.5, INFINITY, 1.0}, T, 1, 0.02);
}

TEST(LongRun_StepAccumulator, KeepsAHandfulOfSamplesOnceTheLoopSettlesWithNoise) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 0.01);
  StepAccumulator acc(0.02, 1.0, 0.02);
  for (int k = 0; k < 1000000; ++k) acc.add(1 - std::exp(-0.02 * k) + noise(rng));
  // Records of a stationary sequence are ~ ln n each way (ln 1e6 = 14), plus those of the rise.
  EXPECT_LT(acc.kept(), 400u);
}

System paper() { return system_from_config(Config::builtin_default()); }

SimOptions fig12_dsp_lossy(double duration) {
  SimOptions o = scenario("fig12");
  o.predictor = PredictorKind::dsp;
  o.network.loss = 0.1;
  o.duration = duration;
  o.setpoint = paper().pi.setpoint;
  return o;
}

SimResult run(const SimOptions& o) { return simulate(make_design(paper(), o), run_options(o)); }

TEST(LongRun_Metrics, RunningSumsEqualTheFullTrace) {
  const SimOptions o = fig12_dsp_lossy(20);
  const SimResult r = run(o);
  const std::vector<double>& y = r.trace.y;
  const std::size_t n = y.size();
  ASSERT_EQ(r.trace.every, 1u);
  ASSERT_EQ(n, 1001u);
  const double rr = o.setpoint;
  auto range = [&](std::size_t a, std::size_t b) {
    const auto [lo, hi] = std::minmax_element(y.begin() + static_cast<long>(a), y.begin() + static_cast<long>(b));
    return *hi - *lo;
  };
  EXPECT_EQ(r.metrics.tail_peak_to_peak, range(n - n / 4, n));
  EXPECT_EQ(r.metrics.prev_peak_to_peak, range(n - n / 2, n - n / 4));
  double sum = 0;
  for (std::size_t i = n - n / 5; i < n; ++i) sum += rr - y[i];
  EXPECT_DOUBLE_EQ(r.metrics.steady_state_error, sum / static_cast<double>(n / 5));
  const StepMetrics stored = step_metrics(y, paper().T, rr, o.settling_band);
  EXPECT_EQ(r.metrics.step.settling_time, stored.settling_time);
  EXPECT_EQ(r.metrics.step.rise_time, stored.rise_time);
}

/// Mean of r - y over consecutive batches of `len` samples in [a, b): the spread of a window's mean.
double batch_sd(const std::vector<double>& y, double r, std::size_t a, std::size_t b, std::size_t len) {
  std::vector<double> means;
  for (std::size_t s = a; s + len <= b; s += len) {
    double sum = 0;
    for (std::size_t i = s; i < s + len; ++i) sum += r - y[i];
    means.push_back(sum / static_cast<double>(len));
  }
  double mu = 0, var = 0;
  for (double m : means) mu += m;
  mu /= static_cast<double>(means.size());
  for (double m : means) var += (m - mu) * (m - mu);
  return std::sqrt(var / static_cast<double>(means.size() - 1));
}

TEST(LongRun_Day, Fig12DspWithLossStaysStableWithTheSteadyStateErrorOf20Seconds) {
  const SimResult s20 = run(fig12_dsp_lossy(20));
  const SimResult hour = run(fig12_dsp_lossy(3600));
  const SimResult day = run(fig12_dsp_lossy(86400));
  // The day: 4.32 million periods, the trace thinned to at most kTraceRows rows at their exact times.
  ASSERT_EQ(day.counters.ticks, 4320001u);
  ASSERT_EQ(day.trace.every, 22u);  // ceil(4320001 / 200000)
  ASSERT_EQ(day.trace.t.size(), 4320000u / 22 + 1);
  EXPECT_DOUBLE_EQ(day.trace.t.back(), 196363.0 * 22 * 0.02);
  EXPECT_NEAR(static_cast<double>(day.counters.feedback_lost) / static_cast<double>(day.counters.feedback_sent), 0.1,
              0.002);  // binomial sd 1.4e-4
  EXPECT_EQ(hour.trace.every, 1u);
  for (const SimResult* r : {&s20, &hour, &day}) {
    EXPECT_TRUE(r->metrics.stable);
    EXPECT_FALSE(r->metrics.oscillating);
    EXPECT_TRUE(r->metrics.settled);
  }
  // The 20 s run's steady-state error is the mean of r - y over its last 201 samples; its spread is that of
  // such a window's mean in the steady loop: batch means over the hour's last 80 %.
  const std::vector<double>& y = hour.trace.y;
  const double r = fig12_dsp_lossy(1).setpoint;
  const double sd = batch_sd(y, r, y.size() / 5, y.size(), 201);
  ASSERT_GT(sd, 0.0);
  const double e20 = s20.metrics.steady_state_error, eh = hour.metrics.steady_state_error,
               ed = day.metrics.steady_state_error;
  RecordProperty("sd_20s_window", std::to_string(sd));
  std::printf("steady-state error: 20 s %.6g, hour %.6g, day %.6g; sd of a 20 s window %.4g\n", e20, eh, ed, sd);
  EXPECT_LE(std::abs(e20 - ed), 4 * sd);
  // The hour's estimate averages 36000 samples, 179 windows: sd / sqrt(179) (the day's is 24 times finer).
  EXPECT_LE(std::abs(eh - ed), 4 * sd / std::sqrt(179.0));
  // The float state does not drift: the day's last quarter swings no more than the quarter before it.
  EXPECT_LE(day.metrics.tail_peak_to_peak, 1.25 * day.metrics.prev_peak_to_peak);
}

TEST(LongRun_Bounds, WorkAndEventLogAreBounded) {
  auto msg = [](const SimOptions& o) {
    try {
      run(o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SimOptions o = fig12_dsp_lossy(604801);
  EXPECT_NE(msg(o).find("duration must be in (0, 604800]"), std::string::npos) << msg(o);
  o.duration = 100001;  // 5.00005e6 periods at T = 20 ms
  EXPECT_NE(msg(o).find("at most 5e+06"), std::string::npos) << msg(o);
  o.duration = 10001;
  o.record_events = true;
  EXPECT_NE(msg(o).find("--events"), std::string::npos) << msg(o);
  EXPECT_EQ(trace_stride(1), 1u);
  EXPECT_EQ(trace_stride(200000), 1u);
  EXPECT_EQ(trace_stride(200001), 2u);
  EXPECT_EQ(trace_stride(4320001), 22u);
}

}  // namespace
