// wncs design pi through the executable: the delay-margin design written with --write-config is
// confirmed by `wncs analyze tcrit` (its sampled-loop margin, from the characteristic polynomial) to beat
// the paper's gains; the JSON contract; exit 3 when no gain in the bounds is stable; usage errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "test_support.hpp"

using wncs::test::run_json;
using wncs::test::run_wncs;

namespace {

std::string fmt_double(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

TEST(CliDesignPi_DelayMargin, WrittenGainsHaveALargerMarginInAnalyzeTcrit) {
  const auto dir = std::filesystem::temp_directory_path() / "wncs_design_pi_test";
  std::filesystem::create_directories(dir);
  const std::string cfg = (dir / "tuned.toml").string();
  std::filesystem::remove(cfg);
  auto j = run_json({"design", "pi", "--predictor", "none", "--objective", "delay-margin", "--starts", "2",
                     "--max-evals", "30", "--runs", "20", "--write-config", cfg});
  ASSERT_TRUE(std::filesystem::exists(cfg));
  for (const char* k :
       {"objective", "predictor", "reference", "designed", "evaluations", "algorithm", "termination", "runs", "seed"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"kp", "ki", "margin_samples", "margin", "nominal_cost", "check"})
    EXPECT_TRUE(j["designed"].contains(k)) << k;
  const auto paper = run_json({"analyze", "tcrit"});
  const auto tuned = run_json({"analyze", "tcrit", "--config", cfg});
  const int d_paper = paper["sampled_loop"]["max_stable_delay_samples"].get<int>();
  const int d_tuned = tuned["sampled_loop"]["max_stable_delay_samples"].get<int>();
  EXPECT_EQ(d_paper, j["reference"]["margin_samples"].get<int>());
  EXPECT_EQ(d_tuned, j["designed"]["margin_samples"].get<int>());
  EXPECT_GT(d_tuned, d_paper);
  // Deterministic: the same command gives the same gains.
  auto j2 = run_json({"design", "pi", "--predictor", "none", "--objective", "delay-margin", "--starts", "2",
                      "--max-evals", "30", "--runs", "20"});
  EXPECT_EQ(j2["designed"]["kp"], j["designed"]["kp"]);
  EXPECT_EQ(j2["designed"]["ki"], j["designed"]["ki"]);
}

TEST(CliDesignPi_Errors, ExitCodes) {
  // No stabilising gain in the bounds: exit 3 and one line.
  auto r = run_wncs({"design", "pi", "--predictor", "none", "--objective", "cost", "--delay", "uniform:0.9:1.0",
                     "--kp-range", "2:2.5", "--ki-range", "0.5:2", "--starts", "1", "--max-evals", "10"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("no gains"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  // cost without a delay, an unknown objective: usage errors.
  EXPECT_EQ(run_wncs({"design", "pi", "--objective", "cost"}).exit_code, 2);
  EXPECT_EQ(run_wncs({"design", "pi", "--objective", "speed"}).exit_code, 2);
  EXPECT_EQ(run_wncs({"design", "pi", "--kp-range", "2"}).exit_code, 2);
  // A flag value out of its range: a usage error too (exit 2), as in every command.
  EXPECT_EQ(run_wncs({"design", "pi", "--kp-range", "3:1"}).exit_code, 2);
  for (const auto& bad : std::vector<std::vector<std::string>>{{"--cost-slack", "101"},
                                                               {"--cost-weights", "-1"},
                                                               {"--starts", "0"},
                                                               {"--max-evals", "3"},
                                                               {"--max-overshoot", "0"},
                                                               {"--tm", "-1"}}) {
    std::vector<std::string> a = {"design", "pi"};
    a.insert(a.end(), bad.begin(), bad.end());
    const auto r = run_wncs(a);
    EXPECT_EQ(r.exit_code, 2) << bad[0] << ": " << r.err;
    EXPECT_NE(r.err.find(bad[0]), std::string::npos) << r.err;
  }
}

// The abscissa design re-evaluated by `analyze roots` (the DDE (15)-(16) of the written gains, the PI's Ki / T
// as its integral gain per second): the same rightmost root, and a local minimum (2 % steps in either gain
// give no lower abscissa).
TEST(CliDesignPi_Abscissa, RightmostRootReevaluatedByAnalyzeRootsIsALocalMinimum) {
  const auto dir = std::filesystem::temp_directory_path() / "wncs_design_pi_abscissa";
  std::filesystem::create_directories(dir);
  const std::string cfg = (dir / "tuned.toml").string();
  auto j = run_json({"design", "pi", "--objective", "abscissa", "--tau", "0.2", "--runs", "20", "--write-config", cfg});
  ASSERT_TRUE(j["designed"]["abscissa"].is_object()) << j.dump();
  const double alpha = j["designed"]["abscissa"]["value"].get<double>();
  EXPECT_LT(alpha, j["reference"]["abscissa"]["value"].get<double>());
  EXPECT_EQ(j["predictor"], "none");
  EXPECT_EQ(j["tau"].get<double>(), 0.2);
  const double kp = j["designed"]["kp"].get<double>(), ki = j["designed"]["ki"].get<double>();
  const double T = 0.02;  // the paper's sampling period (examples/paper.toml)
  auto abscissa = [&](double p, double i) {
    const std::string f = (dir / "eval.toml").string();
    std::ifstream in(cfg);
    std::stringstream text;
    text << in.rdbuf();
    // analyze roots takes [controller] ki as the coefficient of 1/s (eq. 15): give it Ki / T.
    std::string s = std::regex_replace(text.str(), std::regex("\nkp = [^\n]*"), "\nkp = " + fmt_double(p));
    s = std::regex_replace(s, std::regex("\nki = [^\n]*"), "\nki = " + fmt_double(i / T));
    std::ofstream(f) << s;
    const auto r = run_json({"analyze", "roots", "--config", f, "--tau", "0.2", "--count", "1"});
    return r["roots"][0]["re"].get<double>();
  };
  EXPECT_NEAR(abscissa(kp, ki), alpha, 1e-8 * (1 + std::abs(alpha)));
  const double ki_min = j["ki_min_integral"].get<double>();  // the integral clamp's bound on Ki (may be active)
  for (double fk : {0.98, 1.0, 1.02})
    for (double fi : {0.98, 1.0, 1.02}) {
      if ((fk == 1.0 && fi == 1.0) || ki * fi < ki_min) continue;  // the design itself; outside the feasible set
      EXPECT_GE(abscissa(kp * fk, ki * fi), alpha - 1e-6) << fk << " " << fi;
    }
  // Usage: the abscissa is the loop without predictor.
  EXPECT_EQ(run_wncs({"design", "pi", "--objective", "abscissa", "--predictor", "asp"}).exit_code, 2);
  EXPECT_EQ(run_wncs({"design", "pi", "--objective", "abscissa", "--tau", "-1"}).exit_code, 2);
  // No gain pair in the bounds makes the DDE stable at tau = 2 s: exit 3, one line.
  auto none = run_wncs({"design", "pi", "--objective", "abscissa", "--tau", "2", "--kp-range", "2:2.5", "--ki-range",
                        "1:2", "--runs", "5"});
  EXPECT_EQ(none.exit_code, 3) << none.err;
  EXPECT_NE(none.err.find("a stable DDE (15)-(16) at tau = 2 s"), std::string::npos) << none.err;
  EXPECT_TRUE(none.out.empty());
}

}  // namespace
