// analyze loop --delay bounded:MIN:MAX through the executable: the JSON contract, the counterexample's trace
// replayed by simulate, bad input, the auto range.
#include <gtest/gtest.h>

#include <cmath>

#include "test_support.hpp"

namespace {

using wncs::test::run_json;
using wncs::test::run_wncs;

TEST(CliSwitched, Fig10WithoutPredictorIsCertifiedWithBothBounds) {
  for (const char* sw : {"newest-wins", "arbitrary"}) {
    const auto j = run_json({"analyze", "loop", "--delay", "bounded:0.03:0.13", "--switching", sw});
    EXPECT_EQ(j["verdict"], "certified") << j.dump();
    EXPECT_EQ(j["round_trip"]["min_samples"], 2);
    EXPECT_EQ(j["round_trip"]["max_samples"], 7);
    EXPECT_LE(j["jsr_lower"].get<double>(), j["jsr_upper"].get<double>());
    EXPECT_LT(j["jsr_upper"].get<double>(), 1.0);
    EXPECT_TRUE(j["trace_file"].is_null());
    EXPECT_FALSE(j["certificate"].is_null());
    EXPECT_FALSE(j["worst_pattern"].empty());
    EXPECT_NE(j["method"].get<std::string>().find("CSDP"), std::string::npos);
  }
}

TEST(CliSwitched, CounterexampleTraceGrowsInSimulateAndAStablePatternDoesNot) {
  const std::string dir = wncs::test::temp_dir();
  const std::string trace = dir + "/worst.csv";
  const auto j = run_json({"analyze", "loop", "--delay", "bounded:0.16:0.24", "--trace-out", trace});
  ASSERT_EQ(j["verdict"], "not_stable") << j.dump();
  EXPECT_GT(j["jsr_lower"].get<double>(), 1.0);
  EXPECT_EQ(j["trace_file"], trace);
  const std::string csv = wncs::test::read_file(trace);
  EXPECT_EQ(csv.rfind("forward,backward\n", 0), 0u);
  EXPECT_EQ(wncs::test::count_lines(csv), static_cast<int>(j["worst_pattern"].size()) + 1);
  // The growing pattern in the event loop: not stable, oscillating.
  const auto s = run_json({"simulate", "--predictor", "none", "--delay", "trace:" + trace, "--duration", "30"});
  EXPECT_FALSE(s["stable"].get<bool>()) << s.dump();
  // A certified range's constant round trip (7 samples) in the same way: stable.
  const std::string ok = wncs::test::write_temp_file("seven.csv", "forward,backward\n0.065,0.065\n");
  const auto c = run_json({"simulate", "--predictor", "none", "--delay", "trace:" + ok, "--duration", "30"});
  EXPECT_TRUE(c["stable"].get<bool>()) << c.dump();
}

TEST(CliSwitched, BadInputIsOneMessageAndExit2) {
  for (const std::vector<std::string>& a :
       {std::vector<std::string>{"analyze", "loop", "--delay", "bounded:0.1"},
        {"analyze", "loop", "--delay", "bounded:0.2:0.1"},
        {"analyze", "loop", "--delay", "bounded:-1:0.1"},
        {"analyze", "loop", "--delay", "bounded:x:0.1"},
        {"analyze", "loop", "--delay", "bounded:0:1e300"},
        {"analyze", "loop", "--delay", "bounded:0.03:0.13", "--switching", "sometimes"},
        {"analyze", "loop", "--delay", "bounded:0.03:0.13", "--noise", "1"},
        {"analyze", "loop", "--delay", "uniform:0.03:0.13", "--switching", "arbitrary"},
        {"analyze", "loop", "--switching", "arbitrary"}}) {
    const auto r = run_wncs(a);
    EXPECT_EQ(r.exit_code, 2) << a[3] << ": " << r.err;
    EXPECT_EQ(wncs::test::count_lines(r.err), 1) << r.err;
    EXPECT_TRUE(r.out.empty());
  }
  // Above the state bound: exit 1 naming the bound; no trace written for a certified range.
  const auto big = run_wncs({"analyze", "loop", "--delay", "bounded:0:6"});
  EXPECT_EQ(big.exit_code, 1);
  EXPECT_NE(big.err.find("the bound is 200 states"), std::string::npos) << big.err;
  const std::string dir = wncs::test::temp_dir();
  const auto none = run_wncs({"analyze", "loop", "--delay", "bounded:0.03:0.13", "--trace-out", dir + "/t.csv"});
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.err.find("no counterexample"), std::string::npos) << none.err;
}

TEST(CliSwitched, AutoRangeBracketsTheBoundary) {
  const auto j = run_json({"analyze", "loop", "--delay", "bounded:0.16:auto"});  // from 8 samples
  ASSERT_FALSE(j["certified_max_samples"].is_null()) << j.dump();
  ASSERT_FALSE(j["unstable_min_samples"].is_null()) << j.dump();
  const int cmax = j["certified_max_samples"], umin = j["unstable_min_samples"];
  EXPECT_LT(cmax, umin);
  EXPECT_GE(cmax, 8);
  // No predictor: every constant round trip up to 10 samples is stable, 11 is not.
  EXPECT_LE(umin, 11);
  for (const auto& st : j["steps"]) {
    const int m = st["max_samples"];
    if (m <= cmax) {
      EXPECT_EQ(st["verdict"], "certified");
    }
    if (m == umin) {
      EXPECT_EQ(st["verdict"], "not_stable");
    }
  }
}

}  // namespace
