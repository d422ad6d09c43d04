// `wncs estimate` on logs longer than the runtime's 32-bit us clock (2^32 us = 4294.967296 s, 71.6 min):
// - a synthetic log crossing the wrap, constant round trip d: every tick after the first answer estimates
//   t_m = d exactly (section 3.1: one answer per period, d > T, the delayed rule), on both sides of the wrap;
// - random round trips with loss, duplicates and reordering: the log that starts 30 s before the wrap gives the
//   same estimates, tick by tick, as the same log moved to start at 100 s (only differences of stamps matter),
//   and its times run on continuously past the wrap;
// - a log whose time column restarts from 0 at the wrap (a logger writing the controller's wrapped clock) reads
//   as the unwrapped one;
// - a simulated run of 4400 s (lib/sim: the controller's us stamps wrap at 4294.97 s): its event log, written as
//   `simulate --events` writes it and replayed, gives the controller's own t_m at every recorded tick (to 1 us:
//   the log's times are printed to 12 digits).
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "wncs/core/error.hpp"
#include "wncs/sim/estimate.hpp"
#include "wncs/sim/loop.hpp"

namespace {

using namespace wncs;
using namespace wncs::sim;

constexpr double kWrapS = 4294.967296;  // 2^32 us

/// A log of sends every T from t0 for `n` periods, each answered after rtt(k) unless lost, a tick every T; in ms,
/// three decimals (1 us) as the runtime's clock counts. `wrapped`: times written modulo 2^32 us.
std::string make_log(double t0, int n, const std::vector<double>& rtt, bool wrapped) {
  struct Ev {
    double t;
    int order;
    std::string text;
  };
  std::vector<Ev> ev;
  const double T = 0.02;
  for (int k = 0; k < n; ++k) {
    const double ts = t0 + k * T;
    ev.push_back({ts, 0, fmt::format("tick,")});
    ev.push_back({ts, 1, fmt::format("send,{}", k % 65535)});
    if (rtt[static_cast<std::size_t>(k)] >= 0)
      ev.push_back({ts + rtt[static_cast<std::size_t>(k)], 2, fmt::format("recv,{}", k % 65535)});
    if (k % 7 == 3 && rtt[static_cast<std::size_t>(k)] >= 0)  // a duplicate, later
      ev.push_back({ts + rtt[static_cast<std::size_t>(k)] + 0.011, 2, fmt::format("recv,{}", k % 65535)});
  }
  std::stable_sort(ev.begin(), ev.end(), [](const Ev& a, const Ev& b) {
    const long ua = std::llround(a.t * 1e6), ub = std::llround(b.t * 1e6);
    return ua != ub ? ua < ub : a.order < b.order;
  });
  std::string text = "t_ms,event,seq\n";
  for (const Ev& e : ev) {
    long long us = std::llround(e.t * 1e6);
    if (wrapped) us %= 4294967296LL;
    text += fmt::format("{}.{:03},{}\n", us / 1000, us % 1000, e.text);
  }
  return text;
}

std::vector<TickEstimate> replay(const std::string& text) {
  return replay_estimator(parse_event_log(text, "log.csv").events, 0.02);
}

TEST(Sim_EstimateWrap, ConstantRoundTripIsEstimatedExactlyAcrossTheWrap) {
  const double t0 = kWrapS - 30.0, d = 0.5;
  const int n = 3000;  // 60 s: 30 s on each side
  const auto est = replay(make_log(t0, n, std::vector<double>(n, d), false));
  ASSERT_EQ(est.size(), static_cast<std::size_t>(n));
  int before = 0, after = 0;
  for (const TickEstimate& e : est) {
    if (e.t < t0 + 1.0) continue;  // the first answer arrives at t0 + d
    EXPECT_NEAR(e.tm, d, 1e-9) << "t = " << e.t;
    EXPECT_EQ(e.rule, "delayed") << "t = " << e.t;  // one answer a period, d > T
    (e.t < kWrapS ? before : after)++;
  }
  EXPECT_GT(before, 1000);
  EXPECT_GT(after, 1000);
}

TEST(Sim_EstimateWrap, RandomDelaysLossAndDuplicatesGiveTheEstimatesOfTheLogMovedAwayFromTheWrap) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.37, 0.636);
  const int n = 3000;
  std::vector<double> rtt(n);
  for (auto& r : rtt) r = (rng() % 10 == 0) ? -1.0 : std::round(u(rng) * 1e3) / 1e3;  // 10 % lost, whole ms
  const auto near = replay(make_log(kWrapS - 30.0, n, rtt, false));
  const auto far = replay(make_log(100.0, n, rtt, false));
  const auto restarted = replay(make_log(kWrapS - 30.0, n, rtt, true));
  ASSERT_EQ(near.size(), far.size());
  ASSERT_EQ(near.size(), restarted.size());
  int varied = 0;
  for (std::size_t i = 0; i < near.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(near[i].tm, far[i].tm);
    EXPECT_EQ(near[i].rule, far[i].rule);
    EXPECT_EQ(near[i].matched, far[i].matched);
    EXPECT_EQ(near[i].duplicates, far[i].duplicates);
    EXPECT_NEAR(near[i].t, kWrapS - 30.0 + 0.02 * static_cast<double>(i), 1e-6);  // continuous past the wrap
    EXPECT_EQ(restarted[i].tm, near[i].tm);
    EXPECT_NEAR(restarted[i].t, near[i].t, 1e-9);
    varied += i > 0 && near[i].tm != near[i - 1].tm;
  }
  EXPECT_GT(varied, 100);  // the estimate moves: the comparison is not of constants
}

TEST(Sim_EstimateWrap, AStepBackThatIsNoWrapIsStillOutOfOrder) {
  EXPECT_THROW(parse_event_log("t_ms,event,seq\n3000000,tick,\n2000000,tick,\n", "log.csv"), InputError);
  EXPECT_THROW(parse_event_log("t_ms,event,seq\n5000000,tick,\n100,tick,\n", "log.csv"), InputError);  // past 2^32 us
  EXPECT_NO_THROW(parse_event_log("t_ms,event,seq\n4294967,tick,\n20,tick,\n", "log.csv"));
}

TEST(Sim_EstimateWrap, ASimulatedRunPastTheWrapReplaysToTheControllersOwnEstimate) {
  SimOptions o = scenario("fig12");
  o.network.loss = 0.1;
  o.network.duplicate = 0.05;
  o.duration = 4400;
  o.record_events = true;
  o.setpoint = system_from_config(Config::builtin_default()).pi.setpoint;
  const SimResult r = simulate(make_design(system_from_config(Config::builtin_default()), o), run_options(o));
  std::string text = "t_ms,event,seq\n";  // as `simulate --events` writes it
  for (const LogEvent& e : r.events)
    text += fmt::format("{:.12g},{},{}\n", e.t_ms, e.event, e.seq < 0 ? std::string() : std::to_string(e.seq));
  const auto est = replay(text);
  ASSERT_EQ(est.size(), r.counters.ticks);  // no outage: a tick every period
  ASSERT_GT(r.trace.every, 1u);
  std::size_t checked = 0, past = 0;
  for (std::size_t row = 0; row < r.trace.t.size(); ++row) {
    const std::size_t k = row * r.trace.every;
    ASSERT_NEAR(est[k].t, r.trace.t[row], 1e-9);
    ASSERT_NEAR(est[k].tm, r.trace.tm[row], 1.5e-6) << "t = " << est[k].t;
    ++checked;
    past += est[k].t > kWrapS;
  }
  EXPECT_GT(past, 2000u);
  EXPECT_EQ(checked, r.trace.t.size());
}

}  // namespace
