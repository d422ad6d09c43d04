// wncs analyze loop through the executable: every first instability it reports is confirmed by
// `wncs simulate --delay constant:X` on both sides (the full nonlinear loop: lib/runtime's float
// controller, the estimator, the clamps), the JSON contract, and one clear line for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

using wncs::test::count_lines;
using wncs::test::run_json;
using wncs::test::run_wncs;

namespace {

/// simulate with a constant round trip of `rtt` seconds; returns the stable verdict. A small set-point
/// step (r = 10, drive 0..255) keeps the drive off its clamps on the stable side for the whole run, so
/// there the simulated loop is the linear one analysed; on the unstable side the oscillation grows until
/// it hits the drive clamp (the verdict is then "not stable": a limit cycle instead of decay).
bool simulate_stable(const std::vector<std::string>& predictor, double rtt) {
  std::vector<std::string> a = {"simulate",   "--delay", "constant:" + std::to_string(rtt), "--duration", "200",
                                "--setpoint", "10"};
  a.insert(a.end(), predictor.begin(), predictor.end());
  auto j = run_json(a);
  return j["stable"].get<bool>();
}

struct LoopCase {
  std::vector<std::string> analyze, simulate;
};

TEST(CliAnalyzeLoop_Boundary, EveryFirstInstabilityIsConfirmedBySimulateOnBothSides) {
  // A constant RTT in ((d-1)T, dT] acts as d samples: simulate at (D - 0.5) T (D samples, stable) and
  // (D + 0.5) T (D + 1 samples, unstable). dsp (line of 50 samples at the default tm_max = 1 s) first
  // fails at 60 samples, where the estimate sits at tm_max: beyond the estimator's 32 send slots the
  // vacant rule runs it up to the clamp, so the simulated t_m equals the analysed clamped one.
  const std::vector<LoopCase> cases = {
      {{"--predictor", "none"}, {"--predictor", "none"}},
      {{"--predictor", "csp", "--tm", "0.06"}, {"--predictor", "csp", "--tm", "0.06"}},
      {{"--predictor", "asp"}, {"--predictor", "asp"}},
      {{"--predictor", "asp", "--series", "pade"}, {"--predictor", "asp", "--series", "pade"}},
      {{"--predictor", "dsp"}, {"--predictor", "dsp"}},
  };
  for (const auto& c : cases) {
    std::vector<std::string> a = {"analyze", "loop", "--delays", "0"};
    a.insert(a.end(), c.analyze.begin(), c.analyze.end());
    auto j = run_json(a);
    const int D = j["max_stable_delay_samples"].get<int>();
    ASSERT_GE(D, 1) << c.analyze[1];
    ASSERT_FALSE(j["limited"].get<bool>());
    EXPECT_DOUBLE_EQ(j["max_stable_delay"].get<double>(), D * 0.02);
    EXPECT_TRUE(simulate_stable(c.simulate, (D - 0.5) * 0.02)) << c.analyze[1] << " D = " << D;
    EXPECT_FALSE(simulate_stable(c.simulate, (D + 0.5) * 0.02)) << c.analyze[1] << " D + 1 = " << D + 1;
  }
}

TEST(CliAnalyzeLoop_Json, KeysAndVerdictsAsDocumented) {
  auto j = run_json({"analyze", "loop", "--predictor", "asp", "--delays", "0:0.1s"});
  EXPECT_EQ(j["predictor"], "asp");
  EXPECT_EQ(j["series"], "dfr");
  ASSERT_EQ(j["delays"].size(), 6u);  // 0.1 s = 5 samples: d = 0..5
  for (const auto& d : j["delays"]) {
    EXPECT_NEAR(d["tau"].get<double>(), d["d"].get<int>() * 0.02, 1e-12);
    EXPECT_NEAR(d["tm"].get<double>(), d["tau"].get<double>(), 1e-12);  // asp at the true delay
    EXPECT_EQ(d["stable"].get<bool>(), d["spectral_radius"].get<double>() < 1.0);
    double rho = 0;
    for (const auto& p : d["poles"]) rho = std::max(rho, std::hypot(p[0].get<double>(), p[1].get<double>()));
    EXPECT_NEAR(rho, d["spectral_radius"].get<double>(), 1e-12);
  }
  EXPECT_TRUE(j.contains("max_stable_delay_samples"));
  EXPECT_TRUE(j.contains("max_stable_delay"));
  auto m = run_json(
      {"analyze", "loop", "--predictor", "asp", "--map", "--delays", "24:26samples", "--tm-range", "0:0.8:0.05"});
  ASSERT_EQ(m["map"]["d"].size(), 3u);
  ASSERT_EQ(m["map"]["tm"].size(), 17u);
  ASSERT_EQ(m["map"]["spectral_radius"].size(), 3u);
  ASSERT_EQ(m["map"]["spectral_radius"][0].size(), 17u);
  ASSERT_EQ(m["tm_interval"].size(), 3u);
  for (const auto& iv : m["tm_interval"]) {
    ASSERT_FALSE(iv["tm_min"].is_null());
    EXPECT_LT(iv["tm_min"].get<double>(), iv["d"].get<int>() * 0.02);
    EXPECT_GT(iv["tm_max"].get<double>(), iv["d"].get<int>() * 0.02);
  }
}

TEST(CliAnalyzeLoop_Json, BurstyChannelChain) {
  // round_trip.channel: lib/sim's default chain (good -> bad 0.02, bad -> good 0.2 per direction and message) as the
  // number of directions in a burst. Against the closed form of two independent two-state chains: P(0 -> 0) =
  // 0.98^2, P(2 -> 2) = 0.8^2, P(1 -> 1) = 0.98 x 0.8 + 0.02 x 0.2, the stationary law Bin(2, 0.02 / 0.22), and
  // p = pi^T q (the marginal the i.i.d. analysis used).
  auto j = run_json({"analyze", "loop", "--predictor", "none", "--delay", "bursty:0.03:0.13:0.5"});
  const auto& ch = j["round_trip"]["channel"];
  ASSERT_EQ(ch["transition"].size(), 3u);
  EXPECT_NEAR(ch["transition"][0][0].get<double>(), 0.98 * 0.98, 1e-12);
  EXPECT_NEAR(ch["transition"][1][1].get<double>(), 0.98 * 0.8 + 0.02 * 0.2, 1e-12);
  EXPECT_NEAR(ch["transition"][2][2].get<double>(), 0.8 * 0.8, 1e-12);
  const double pb = 0.02 / 0.22;
  EXPECT_NEAR(ch["stationary"][0].get<double>(), (1 - pb) * (1 - pb), 1e-12);
  EXPECT_NEAR(ch["stationary"][1].get<double>(), 2 * pb * (1 - pb), 1e-12);
  EXPECT_NEAR(ch["stationary"][2].get<double>(), pb * pb, 1e-12);
  for (const auto& row : ch["transition"]) {
    double sum = 0;
    for (const auto& v : row) sum += v.get<double>();
    EXPECT_NEAR(sum, 1.0, 1e-12);
  }
  EXPECT_EQ(j["round_trip"]["d"].front().get<int>(), 2);  // 0.03 s
  EXPECT_EQ(j["round_trip"]["d"].back().get<int>(), 25);  // 0.5 s, both directions in a burst
  EXPECT_TRUE(j["ms_stable"].get<bool>());
}

TEST(CliAnalyzeLoop_Map, TmIntervalAtD25IsConfirmedBySimulateWithCsp) {
  // Under a constant delay the csp with a fixed t_m is the asp with that t_m: simulate csp just inside
  // and just outside each edge of the stable interval at d = 25 (RTT 0.49 s).
  auto m = run_json(
      {"analyze", "loop", "--predictor", "asp", "--map", "--delays", "25:25samples", "--tm-range", "0:1.5:0.02"});
  const auto& iv = m["tm_interval"][0];
  const double lo = iv["tm_min"].get<double>(), hi = iv["tm_max"].get<double>();
  ASSERT_FALSE(iv["tm_max_at_grid_end"].get<bool>());
  auto sim = [&](double tm) { return simulate_stable({"--predictor", "csp", "--tm", std::to_string(tm)}, 0.49); };
  EXPECT_TRUE(sim(lo + 0.02));
  EXPECT_FALSE(sim(lo - 0.02));
  EXPECT_TRUE(sim(hi - 0.02));
  EXPECT_FALSE(sim(hi + 0.02));
}

// A step of 0 costs 0 (it used to fall back to the file's set-point); the variance does not depend on r.
TEST(CliAnalyzeLoop_Jump, ZeroStepCostsNothing) {
  auto j = run_json({"analyze", "loop", "--delay", "uniform:0.03:0.13", "--setpoint", "0", "--noise", "1"});
  EXPECT_EQ(j["cost"].get<double>(), 0.0);
  auto k = run_json({"analyze", "loop", "--delay", "uniform:0.03:0.13", "--noise", "1"});
  EXPECT_GT(k["cost"].get<double>(), 0.0);
  EXPECT_NEAR(j["variance"]["error"].get<double>(), k["variance"]["error"].get<double>(),
              1e-9 * k["variance"]["error"].get<double>());
}

TEST(CliAnalyzeLoop_Errors, OneClearLine) {
  struct Bad {
    std::vector<std::string> args;
    int code;
    std::string says;
  };
  for (const auto& b :
       std::vector<Bad>{{{"--predictor", "xyz"}, 2, "--predictor must be one of none, csp, asp, dsp"},
                        {{"--delays", "1.5samples"}, 2, "whole number"},
                        {{"--delays", "5:2samples"}, 2, "end must be"},
                        {{"--delays", "abc"}, 2, "--delays"},
                        {{"--map"}, 2, "--map needs"},
                        {{"--series", "dfr"}, 2, "--series applies"},
                        {{"--predictor", "asp", "--series", "nope"}, 1, "nope"},
                        {{"--predictor", "asp", "--tm-max", "-1"}, 2, "--tm-max must be in [0, 3600] s"},
                        {{"--predictor", "csp", "--tm", "-1"}, 2, "--tm must be >= 0 s"},
                        {{"--search-max", "6000"}, 2, "--search-max must be in [0, 5000]"},
                        {{"--delay", "uniform:0.03:0.13", "--noise", "-1"}, 2, "--noise must be >= 0"},
                        {{"--delay", "bursty:0.01:0.02:1e8"}, 2, "BURST_MAX must be <= 3600 s"},
                        {{"--delay", "uniform:0.03:0.13", "--setpoint", "1e200"}, 1, "at most 1e100"},
                        {{"--delay", "uniform:0.03:0.13", "--cost-weights", "1e308"}, 1, "at most 1e100"},
                        {{"--delay", "uniform:0.03:0.13", "--cost-weights", "-1"}, 2, "--cost-weights must be >= 0"},
                        {{"--predictor", "asp", "--delay", "uniform:0.03:0.13", "--tm-initial", "3601"},
                         2,
                         "--tm-initial must be in [0, 3600] s"},
                        {{"--predictor", "asp", "--map", "--plot", "x.txt"}, 1, ".svg, .png or .pdf"}}) {
    std::vector<std::string> a = {"analyze", "loop"};
    a.insert(a.end(), b.args.begin(), b.args.end());
    auto r = run_wncs(a);
    EXPECT_EQ(r.exit_code, b.code) << b.says << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(b.says), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty() || b.code == 0);
  }
}

}  // namespace

namespace {

// The jump-linear verdict of `analyze loop --delay` agrees with `simulate --runs N` (the
// full nonlinear loop: float controller, estimator, clamps; N = 50 runs of 20 s, seed 1, set-point step 10)
// away from the boundary: mean-square spectral radii 0.813, 1.051, 0.965, 1.013, and 0.906 for the bursty model
// (the channel's Markov chain; near its boundary: tests/loop_test.cpp Jump_Bursty) (at least 0.01 from 1), and the
// simulation's verdict is unanimous (stable share 1 or 0). The stationary variance cannot be compared yet:
// simulate has no measurement noise (lib/sim), so that half of the check is not done.
TEST(CliAnalyzeLoop_JumpVsSimulate, VerdictsAgreeAwayFromTheBoundary) {
  struct LoopCase {
    std::vector<std::string> pred;
    std::string delay;
  };
  for (const LoopCase& c : std::vector<LoopCase>{{{"none"}, "uniform:0.03:0.13"},
                                                 {{"none"}, "uniform:0.37:0.636"},
                                                 {{"asp"}, "uniform:0.37:0.636"},
                                                 {{"csp", "--tm", "0.06"}, "uniform:0.293:0.389"},
                                                 {{"none"}, "bursty:0.03:0.13:0.5"}}) {
    std::vector<std::string> a = {"analyze", "loop", "--predictor"};
    a.insert(a.end(), c.pred.begin(), c.pred.end());
    a.insert(a.end(), {"--delay", c.delay});
    const auto j = run_json(a);
    const double rho = j["ms_spectral_radius"].get<double>();
    ASSERT_GT(std::abs(rho - 1.0), 0.01) << c.delay << ": too near the boundary for this test";
    std::vector<std::string> s = {"simulate", "--predictor"};
    s.insert(s.end(), c.pred.begin(), c.pred.end());
    s.insert(s.end(), {"--delay", c.delay, "--runs", "50", "--setpoint", "10", "--seed", "1"});
    const auto m = run_json(s);
    const double share = m["stable_share"].get<double>();
    EXPECT_EQ(j["ms_stable"].get<bool>(), share == 1.0)
        << c.pred[0] << " " << c.delay << ": rho " << rho << ", stable share " << share;
    EXPECT_TRUE(share == 0.0 || share == 1.0) << c.pred[0] << " " << c.delay << ": stable share " << share;
  }
}

}  // namespace
