// wncs estimate: Table 1 from its event log, JSON contract, units (seconds like every other
// command; ms logs read through a t_ms header or --time-unit ms), bad logs.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

using wncs::test::run_wncs;

namespace {

// Table 1 of the paper, column t_m, in seconds (the paper prints ms: 0 20 40 60 74 70 63 50 50).
const std::vector<double> kTable1Tm = {0, 0.020, 0.040, 0.060, 0.074, 0.070, 0.063, 0.050, 0.050};

void expect_table1(const nlohmann::json& j) {
  ASSERT_EQ(j["ticks"].size(), kTable1Tm.size());
  for (std::size_t k = 0; k < kTable1Tm.size(); ++k) {
    // 20 ms ticks: t = 0.02 k s (the runtime counts whole microseconds, so these are exact to 1e-12)
    EXPECT_NEAR(j["ticks"][k]["t_s"].get<double>(), 0.020 * static_cast<double>(k), 1e-12);
    EXPECT_NEAR(j["ticks"][k]["tm_s"].get<double>(), kTable1Tm[k], 1e-12) << "tick " << k;
    EXPECT_TRUE(j["ticks"][k].contains("rule"));
  }
  EXPECT_EQ(j["ticks"][0]["rule"], "initial");
  EXPECT_EQ(j["ticks"][1]["rule"], "vacant");
  EXPECT_EQ(j["ticks"][4]["rule"], "delayed");
}

TEST(Cli_Estimate, ReproducesTable1FromTheExampleLog) {
  auto r = run_wncs({"estimate", std::string(WNCS_SOURCE_DIR) + "/examples/table1-trace.csv", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["T_s"].get<double>(), 0.02);
  expect_table1(j);
}

// The same trace with its time column in seconds, in ms under a bare 't' with --time-unit ms, and with --T
// given with every unit suffix: the same estimates (one convention, seconds).
TEST(Cli_Estimate, SecondsMsHeaderAndTimeUnitGiveTheSameEstimates) {
  const std::string ms_body = "0,send,0\n5,send,1\n12,recv,1\n14,recv,0\n20,tick,\n40,tick,\n";
  const std::string s_body = "0,send,0\n0.005,send,1\n0.012,recv,1\n0.014,recv,0\n0.020,tick,\n0.040,tick,\n";
  auto in_s = wncs::test::write_temp_file("sec.csv", "t,event,seq\n" + s_body);
  auto in_s2 = wncs::test::write_temp_file("sec2.csv", "t_s,event,seq\n" + s_body);
  auto in_ms = wncs::test::write_temp_file("ms.csv", "t_ms,event,seq\n" + ms_body);
  auto bare_ms = wncs::test::write_temp_file("bare.csv", "t,event,seq\n" + ms_body);
  std::vector<std::vector<std::string>> runs{{in_s},
                                             {in_s2},
                                             {in_ms},
                                             {bare_ms, "--time-unit", "ms"},
                                             {in_s, "--T", "20ms"},
                                             {in_s, "--T", "0.02s"},
                                             {in_s, "--T", "20000us"},
                                             {in_s, "--T", "0.02"}};
  for (auto a : runs) {
    a.insert(a.begin(), "estimate");
    a.insert(a.end(), {"--format", "json"});
    auto r = run_wncs(a);
    ASSERT_EQ(r.exit_code, 0) << a[1] << " " << r.err;
    auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["ticks"].size(), 2u);
    // Two answers to seq 0 and 1 before the first tick: message rejection, t_m = the most recent
    // arrival's round trip, 14 ms - 0 ms (eq. (4)); then a vacant tick adds T.
    EXPECT_EQ(j["ticks"][0]["rule"], "rejection");
    EXPECT_NEAR(j["ticks"][0]["tm_s"].get<double>(), 0.014, 1e-12);
    EXPECT_NEAR(j["ticks"][1]["tm_s"].get<double>(), 0.034, 1e-12);
  }
  // --tm-initial in seconds with a unit: the first (initial) tick reports it.
  auto tm0 = run_wncs({"estimate", in_s, "--tm-initial", "30ms", "--format", "json"});
  ASSERT_EQ(tm0.exit_code, 0) << tm0.err;
  auto one = wncs::test::write_temp_file("one.csv", "t,event,seq\n0,tick,\n");
  auto init = run_wncs({"estimate", one, "--tm-initial", "30ms", "--format", "json"});
  ASSERT_EQ(init.exit_code, 0) << init.err;
  EXPECT_NEAR(nlohmann::json::parse(init.out)["ticks"][0]["tm_s"].get<double>(), 0.030, 1e-12);
}

TEST(Cli_Estimate, CsvAndTableNameTheirUnits) {
  const std::string log = std::string(WNCS_SOURCE_DIR) + "/examples/table1-trace.csv";
  auto csv = run_wncs({"estimate", log, "--format", "csv"});
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  EXPECT_EQ(csv.out.substr(0, csv.out.find('\n')), "t_s,tm_s,rule,matched,unmatched,duplicates");
  EXPECT_NE(csv.out.find("\n0.08,0.074,delayed,"), std::string::npos) << csv.out;
  auto tab = run_wncs({"estimate", log});
  ASSERT_EQ(tab.exit_code, 0) << tab.err;
  EXPECT_NE(tab.out.find("t [s]"), std::string::npos) << tab.out;
  EXPECT_NE(tab.out.find("tm [s]"), std::string::npos) << tab.out;
}

// The usual mistake: a log in ms read as seconds (bare 't' header), or --T typed in ms. Ticks 100 times
// off T are an error naming the fix; --allow-implausible proceeds with a warning.
TEST(Cli_Estimate, MsLogReadAsSecondsOrTInMsIsAnError) {
  auto bare_ms =
      wncs::test::write_temp_file("bare.csv", "t,event,seq\n0,send,0\n14,recv,0\n20,tick,\n40,tick,\n60,tick,\n");
  auto r = run_wncs({"estimate", bare_ms});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.err.find("ticks are 20 s apart"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--time-unit ms"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  auto forced = run_wncs({"estimate", bare_ms, "--allow-implausible"});
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_NE(forced.err.find("warning:"), std::string::npos) << forced.err;

  auto in_ms = wncs::test::write_temp_file("ms.csv", "t_ms,event,seq\n0,send,0\n14,recv,0\n20,tick,\n40,tick,\n");
  auto t_ms = run_wncs({"estimate", in_ms, "--T", "20"});
  EXPECT_EQ(t_ms.exit_code, 1) << t_ms.out;
  EXPECT_NE(t_ms.err.find("--T 20ms"), std::string::npos) << t_ms.err;
  // A header that names its unit and a --time-unit that disagrees.
  auto clash = run_wncs({"estimate", in_ms, "--time-unit", "s"});
  EXPECT_EQ(clash.exit_code, 1);
  EXPECT_NE(clash.err.find("names the time unit ms"), std::string::npos) << clash.err;
  auto bad_unit = run_wncs({"estimate", in_ms, "--time-unit", "min"});
  EXPECT_EQ(bad_unit.exit_code, 2) << bad_unit.err;
  auto bad_T = run_wncs({"estimate", in_ms, "--T", "20 parsecs"});
  EXPECT_EQ(bad_T.exit_code, 2) << bad_T.err;
  EXPECT_NE(bad_T.err.find("--T must be a duration"), std::string::npos) << bad_T.err;
}

TEST(Cli_Estimate, DuplicatesAndReorderingAreHandled) {
  auto path = wncs::test::write_temp_file(
      "dup.csv", "t_ms,event,seq\n0,send,0\n5,send,1\n12,recv,1\n14,recv,0\n15,recv,0\n20,tick,\n");
  auto r = run_wncs({"estimate", path, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto t = nlohmann::json::parse(r.out)["ticks"][0];
  EXPECT_EQ(t["rule"], "rejection");
  EXPECT_NEAR(t["tm_s"].get<double>(), 0.014, 1e-12);  // the most recent arrival (seq 0, sent at 0)
  EXPECT_EQ(t["duplicates"], 1);
}

TEST(Cli_Estimate, ALogPastTheControllersUsClockWrapIsReadWhole) {
  // 2^32 us = 4294967.296 ms: the sends and their answers 400 ms later on both sides of it, the ticks every 20 ms.
  std::string text = "t_ms,event,seq\n";
  for (int k = 0; k < 200; ++k) {
    const double t = 4294867.296 + 20.0 * k;
    text += fmt::format("{:.3f},tick,\n{:.3f},send,{}\n", t, t, k);
    if (k >= 20) text += fmt::format("{:.3f},recv,{}\n", t + 0.001, k - 20);
  }
  auto r = run_wncs({"estimate", wncs::test::write_temp_file("wrap.csv", text), "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ticks = nlohmann::json::parse(r.out)["ticks"];
  ASSERT_EQ(ticks.size(), 200u);
  for (std::size_t k = 30; k < ticks.size(); ++k) {
    EXPECT_NEAR(ticks[k]["t_s"].get<double>(), 4294.867296 + 0.02 * static_cast<double>(k), 1e-9);
    EXPECT_NEAR(ticks[k]["tm_s"].get<double>(), 0.400001, 1e-9) << k;  // answered 400.001 ms after its send
  }
}

TEST(Cli_Estimate, BadLogsGetAClearErrorWithTheLine) {
  struct Case {
    std::string text, needle;
  };
  std::vector<Case> cases{{"time,ev\n", "header must be 't,event,seq'"},
                          {"t,event,seq\n0,jump,1\n", ":2: event must be send, recv or tick"},
                          {"t,event,seq\n5,tick,\n1,tick,\n", ":3: events must be in time order"},
                          {"t,event,seq\n0,send,\n", "a send needs its seq"},
                          {"t,event,seq\n0,send,70000\n", "seq must be an integer in [0, 65534]"},
                          {"t,event,seq\n-1,tick,\n", "t must be >= 0"},
                          {"t,event,seq\n2e9,tick,\n", "t must be <= 1e+09 s"},
                          {"t_ms,event,seq\n2e12,tick,\n", "t must be <= 1e+12 ms"},
                          {"t_ms,event,seq\n5000000,tick,\n100,tick,\n", ":3: events must be in time order"},
                          {"", "empty event log"}};
  for (const auto& c : cases) {
    auto path = wncs::test::write_temp_file("bad.csv", c.text);
    auto r = run_wncs({"estimate", path});
    EXPECT_EQ(r.exit_code, 1) << c.text;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
  }
  auto missing = run_wncs({"estimate"});
  EXPECT_EQ(missing.exit_code, 2);
}

}  // namespace
