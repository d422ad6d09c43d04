// wncs design pi through the executable (issue 14): the delay-margin design written with --write-config is
// confirmed by `wncs analyze tcrit` (its sampled-loop margin, from the characteristic polynomial) to beat
// the paper's gains; the JSON contract; exit 3 when no gain in the bounds is stable; usage errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

using wncs::test::run_json;
using wncs::test::run_wncs;

namespace {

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
  EXPECT_EQ(run_wncs({"design", "pi", "--kp-range", "3:1"}).exit_code, 1);
}

}  // namespace
