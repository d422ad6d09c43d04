// wncs simulate: JSON contract, determinism, Monte Carlo, files, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_support.hpp"

using wncs::test::run_wncs;

namespace {

nlohmann::json json_of(const wncs::test::RunResult& r) {
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

TEST(Cli_Simulate, JsonCarriesTheContractKeys) {
  auto j = json_of(run_wncs({"simulate", "--scenario", "fig10", "--duration", "5", "--format", "json"}));
  for (const char* k : {"stable", "oscillating", "iae", "ise", "overshoot_percent", "settling_time",
                        "steady_state_error", "duty_min_percent", "duty_max_percent", "saturation_percent"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["predictor"], "asp");
  EXPECT_EQ(j["delay"], "uniform:0.03:0.13");
  EXPECT_GE(j["duty_min_percent"].get<double>(), 0.0);
  EXPECT_LE(j["duty_max_percent"].get<double>(), 100.0);
  EXPECT_GE(j["duty_max_percent"].get<double>(), j["duty_min_percent"].get<double>());
}

// The digital Smith predictor from the command line and from [sim] predictor / [predictor] fractional.
TEST(Cli_Simulate, DspFromOptionsAndFromTheSystemFile) {
  auto j = json_of(
      run_wncs({"simulate", "--scenario", "fig12", "--predictor", "dsp", "--duration", "10", "--format", "json"}));
  EXPECT_EQ(j["predictor"], "dsp");
  EXPECT_TRUE(j["series"].is_null());
  EXPECT_EQ(j["line_samples"], 50);
  EXPECT_EQ(j["fractional"], false);
  EXPECT_EQ(j["stable"], true);
  auto f = json_of(run_wncs({"simulate", "--scenario", "fig12", "--predictor", "dsp", "--fractional", "--tm-max", "0.8",
                             "--duration", "10", "--format", "json"}));
  EXPECT_EQ(f["line_samples"], 40);
  EXPECT_EQ(f["fractional"], true);
  EXPECT_NE(f["iae"], j["iae"]);
  const std::string file = wncs::test::write_temp_file(
      "dsp.toml",
      "[sim]\npredictor = \"dsp\"\ntm_max = 0.8\ndelay = \"uniform:0.370:0.636\"\n[predictor]\nfractional = true\n");
  auto g = json_of(run_wncs({"simulate", "--config", file, "--duration", "10", "--format", "json"}));
  EXPECT_EQ(g["iae"], f["iae"]);
  EXPECT_EQ(g["predictor"], "dsp");
}

TEST(Cli_Simulate, SameSeedSameOutputAndMonteCarloSummary) {
  std::vector<std::string> a{"simulate", "--scenario", "fig12", "--duration", "5", "--seed", "3", "--format", "json"};
  auto r1 = run_wncs(a), r2 = run_wncs(a);
  EXPECT_EQ(r1.out, r2.out);
  auto mc =
      json_of(run_wncs({"simulate", "--scenario", "fig12", "--duration", "5", "--runs", "6", "--format", "json"}));
  EXPECT_EQ(mc["runs"], 6);
  EXPECT_GE(mc["stable_share"].get<double>(), 0.0);
  EXPECT_LE(mc["stable_share"].get<double>(), 1.0);
  for (const char* k : {"iae", "ise", "overshoot_percent", "settling_time", "steady_state_error", "duty_min_percent",
                        "duty_max_percent", "saturation_percent"}) {
    ASSERT_TRUE(mc.contains(k)) << k;
    EXPECT_LE(mc[k]["median"].get<double>(), mc[k]["p95"].get<double>()) << k;
  }
  auto one_thread = run_wncs(
      {"simulate", "--scenario", "fig12", "--duration", "5", "--runs", "6", "--threads", "1", "--format", "json"});
  EXPECT_EQ(one_thread.out,
            run_wncs({"simulate", "--scenario", "fig12", "--duration", "5", "--runs", "6", "--format", "json"}).out);
}

// Monte Carlo step information: JSON step_info per quantity, the CSV/table step_* rows; the numbers
// themselves are checked against lib/freq's step_info per run in tests/sim_stepinfo_test.cpp. Here: the band
// reaches the runs (a wider band settles no later), and with --runs 1 the summary is that one run's value
// (median = p95 = min = max).
TEST(Cli_Simulate, MonteCarloCarriesStepInfo) {
  auto mc =
      json_of(run_wncs({"simulate", "--scenario", "fig12", "--duration", "5", "--runs", "6", "--format", "json"}));
  ASSERT_TRUE(mc.contains("step_info"));
  const auto& si = mc["step_info"];
  EXPECT_EQ(si["settling_band"], 0.02);
  for (const char* k : {"rise_time", "settling_time", "overshoot_percent", "undershoot_percent", "peak", "peak_time",
                        "steady_state_error"}) {
    ASSERT_TRUE(si.contains(k)) << k;
    EXPECT_EQ(si[k]["runs"], 6) << k;
    EXPECT_LE(si[k]["min"].get<double>(), si[k]["median"].get<double>()) << k;
    EXPECT_LE(si[k]["median"].get<double>(), si[k]["p95"].get<double>()) << k;
    EXPECT_LE(si[k]["p95"].get<double>(), si[k]["max"].get<double>()) << k;
  }
  // The overshoot of stepinfo (relative to y_final) and the other one (relative to r) agree up to y_final - r
  // (about 0.1 % of r after 5 s, i.e. 0.25 points at 145 %).
  EXPECT_NEAR(si["overshoot_percent"]["median"].get<double>(), mc["overshoot_percent"]["median"].get<double>(), 1.0);
  auto wide = json_of(run_wncs({"simulate", "--scenario", "fig12", "--duration", "5", "--runs", "6", "--settling-band",
                                "0.1", "--format", "json"}));
  EXPECT_EQ(wide["step_info"]["settling_band"], 0.1);
  EXPECT_LE(wide["step_info"]["settling_time"]["max"].get<double>(), si["settling_time"]["max"].get<double>());
  auto one =
      json_of(run_wncs({"simulate", "--scenario", "fig12", "--duration", "5", "--runs", "1", "--format", "json"}));
  const auto& r1 = one["step_info"]["rise_time"];
  EXPECT_EQ(r1["median"], r1["min"]);
  EXPECT_EQ(r1["p95"], r1["max"]);
  auto csv = run_wncs({"simulate", "--scenario", "fig12", "--duration", "5", "--runs", "6", "--format", "csv"});
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  EXPECT_NE(csv.out.find("metric,median,p95,min,max,runs\n"), std::string::npos) << csv.out;
  EXPECT_NE(csv.out.find("\nstep_rise_time,"), std::string::npos) << csv.out;
  EXPECT_NE(csv.out.find("\nstep_peak_time,"), std::string::npos) << csv.out;
  auto bad = run_wncs({"simulate", "--runs", "2", "--settling-band", "1.5"});
  EXPECT_EQ(bad.exit_code, 2);  // outside the option table's (0, 1): a usage error
  EXPECT_NE(bad.err.find("--settling-band"), std::string::npos) << bad.err;
}

TEST(Cli_Simulate, WritesTheTimeSeriesAndAnEventLogThatEstimateReplays) {
  std::string dir = wncs::test::temp_dir();
  std::string csv = dir + "/run.csv", ev = dir + "/events.csv";
  auto r = run_wncs(
      {"simulate", "--scenario", "fig12", "--duration", "2", "--csv", csv, "--events", ev, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t,setpoint,speed,duty_percent,rtt,tm");
  int rows = 0;
  std::string line, last;
  while (std::getline(in, line)) {
    ++rows;
    last = line;
  }
  EXPECT_EQ(rows, 101);  // 2 s at T = 0.02, both ends
  // The estimator replayed from the log reproduces the simulated controller's own t_m at the last tick.
  auto est = run_wncs({"estimate", ev, "--format", "json"});
  ASSERT_EQ(est.exit_code, 0) << est.err;
  auto j = nlohmann::json::parse(est.out);
  ASSERT_FALSE(j["ticks"].empty());
  double tm_log = j["ticks"].back()["tm_s"].get<double>();  // seconds, read from the log's t_ms column
  double tm_sim = std::stod(last.substr(last.rfind(',') + 1));
  EXPECT_NEAR(tm_log, tm_sim, 1e-6);
  std::filesystem::remove_all(dir);
}

TEST(Cli_Simulate, BadInputGetsOneClearErrorAndExit1) {
  struct Case {
    std::vector<std::string> args;
    std::string needle;
  };
  std::vector<Case> cases{
      {{"simulate", "--config", wncs::test::write_temp_file("sim3.toml", "[sim]\nduplicate = 2\n")}, "sim.duplicate"},
      {{"simulate", "--predictor", "dsp", "--tm-max", "30"}, "WNCS_RT_DSP_LINE"},
      {{"simulate", "--config", wncs::test::write_temp_file("sim4.toml", "[predictor]\nfractional = 3\n")},
       "predictor.fractional"},
      {{"simulate", "--series", "nope"}, "nope"},
      {{"simulate", "--config", wncs::test::write_temp_file("sim.toml", "[sim]\ndelay = \"uniform:0.3:0.1\"\n")},
       "sim.delay: MIN must be <= MAX"},
      {{"simulate", "--config", wncs::test::write_temp_file("sim2.toml", "[sim]\nlos = 0.1\n")}, "unknown key 'los'"},
      {{"simulate", "--config", wncs::test::write_temp_file("sim5.toml", "[sim]\ntiming = \"each\"\n")}, "sim.timing"},
  };
  for (const auto& c : cases) {
    auto r = run_wncs(c.args);
    EXPECT_EQ(r.exit_code, 1) << c.args.back() << ": " << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
  }
  // An unknown choice, a value outside the option table's range (lib/sim options.hpp) or a delay spec the
  // parser refuses, on the command line, is a usage error (exit 2), like any bad option; the same value in the
  // system file is exit 1 (above).
  for (const Case& c :
       std::vector<Case>{{{"simulate", "--scenario", "fig13"}, "fig10, fig11, fig12"},
                         {{"simulate", "--predictor", "smith"}, "none, csp, asp, dsp"},
                         {{"simulate", "--timing", "sometimes"}, "periodic, per-arrival"},
                         {{"simulate", "--loss", "1.5"}, "--loss must be in [0, 1]"},
                         {{"simulate", "--loss", "-0.1"}, "--loss must be in [0, 1]"},
                         {{"simulate", "--duplicate", "1.01"}, "--duplicate must be in [0, 1]"},
                         {{"simulate", "--tm-max", "-1"}, "--tm-max"},
                         {{"simulate", "--duration", "0"}, "--duration"},
                         {{"simulate", "--runs", "0"}, "--runs"},
                         {{"simulate", "--tm-initial", "-1"}, "--tm-initial"},
                         {{"simulate", "--delay", "uniform:-0.1:0.2"}, ">= 0"},
                         {{"simulate", "--delay", "uniform:0.5:0.2"}, "MIN must be <= MAX"},
                         {{"simulate", "--delay", "trace:/nonexistent/trace.csv"}, "cannot read delay trace"}}) {
    auto r = run_wncs(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args.back() << ": " << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
  }
  std::string dir = wncs::test::temp_dir();
  auto r = run_wncs({"simulate", "--loss", "2", "--csv", dir + "/x.csv"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.csv"));  // never half a file, nor a file for bad input
  std::filesystem::remove_all(dir);
}

TEST(Cli_Simulate, ExampleFilesRun) {
  const std::string ex = std::string(WNCS_SOURCE_DIR) + "/examples/";
  auto t = run_wncs({"simulate", "--scenario", "fig12", "--duration", "3", "--delay", "trace:" + ex + "delay-trace.csv",
                     "--format", "json"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_EQ(nlohmann::json::parse(t.out)["delay"], "trace:" + ex + "delay-trace.csv");
  // The scenario files equal the built-in scenarios.
  for (std::string f : {"fig10", "fig11", "fig12"}) {
    auto a = nlohmann::json::parse(
        run_wncs({"simulate", "--config", ex + f + ".toml", "--duration", "3", "--format", "json"}).out);
    auto b = nlohmann::json::parse(run_wncs({"simulate", "--scenario", f, "--duration", "3", "--format", "json"}).out);
    EXPECT_EQ(a["iae"], b["iae"]) << f;
    EXPECT_EQ(a["predictor"], b["predictor"]) << f;
  }
}

TEST(Cli_Simulate, HelpTeaches) {
  auto r = run_wncs({"simulate", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* s : {"--scenario", "--predictor", "--delay", "--loss", "--runs", "Examples", "Algorithm 1"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
}

}  // namespace
