// Bad input reaches the program as one clear message and a non-zero exit, in the build that runs these tests
// (the Release stage of scripts/test.sh runs them on the Release GCC binary, where an exception inside an
// aggregate initialisation aborted with "double free" while the sanitizer build printed the parse error).
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "test_support.hpp"

using wncs::test::run_wncs;
using wncs::test::write_temp_file;

namespace {
/// Every command that takes --config, with the operands it needs to reach the file.
std::vector<std::vector<std::string>> config_commands() {
  const std::string data = WNCS_SOURCE_DIR "/examples/motor-step.csv";
  return {{"analyze", "roots"}, {"analyze", "tcrit"},           {"analyze", "margins"},
          {"analyze", "loop"},  {"approx", "compare"},          {"approx", "fit"},
          {"design", "pi"},     {"discretize", "plant"},        {"discretize", "predictor"},
          {"simulate"},         {"codegen", "--target", "uno"}, {"sysid", "fit", data}};
}

void expect_one_bad_input_line(const std::vector<std::string>& args, int code, const std::string& needle) {
  const auto r = run_wncs(args);
  std::string cmd;
  for (const auto& a : args) cmd += a + " ";
  EXPECT_EQ(r.exit_code, code) << cmd << "\n" << r.err.substr(0, 400);
  EXPECT_NE(r.err.find(needle), std::string::npos) << cmd << "\n" << r.err.substr(0, 400);
  EXPECT_EQ(wncs::test::count_lines(r.err), 1) << cmd << "\n" << r.err.substr(0, 400);
  EXPECT_EQ(r.err.find("double free"), std::string::npos) << cmd;
}
}  // namespace

TEST(Cli_BadInput, MalformedTomlIsOneMessageInEveryCommand) {
  const std::string bad = write_temp_file("malformed.toml", "[plant\nnum = [1.0]\n");
  for (auto args : config_commands()) {
    args.insert(args.end(), {"--config", bad});
    expect_one_bad_input_line(args, 1, "malformed.toml:1:");
  }
}

TEST(Cli_BadInput, DeepHeadersAndNestingAreRefusedBeforeParsing) {
  // 100,000 dotted parts in one header overflowed the stack (SIGSEGV) in every command.
  std::string header = "[a";
  for (int i = 0; i < 100000; ++i) header += ".a";
  const std::string deep = write_temp_file("deep.toml", "[plant]\nnum = [1.0]\n" + header + "]\n");
  std::string nested = "x = ";
  for (int i = 0; i < 100000; ++i) nested += "[";
  const std::string arrays = write_temp_file("arrays.toml", "\n" + nested + "\n");
  std::string key = "a";
  for (int i = 0; i < 50000; ++i) key += ".a";
  const std::string keys = write_temp_file("keys.toml", "[plant]\nnum = [1.0]\nden = [1.0, 2.0]\n" + key + " = 1\n");
  for (auto args : config_commands()) {
    auto a = args;
    a.insert(a.end(), {"--config", deep});
    expect_one_bad_input_line(a, 1, "deep.toml:3: a key or table header has more than 16 dotted parts");
    a = args;
    a.insert(a.end(), {"--config", arrays});
    expect_one_bad_input_line(a, 1, "arrays.toml:2: more than 16 nested brackets");
  }
  expect_one_bad_input_line({"analyze", "tcrit", "--config", keys}, 1, "keys.toml:4: a key or table header");
  // A header and inline tables of 16 parts, and floats and dates in arrays, are fine: the limits bound keys only.
  const std::string ok = write_temp_file("ok.toml",
                                         "[approx.series.mine]  # a.b.c.d in a comment\n"
                                         "num = [1.0, -0.5]\nden = [1.0, 0.5]\n"
                                         "[sim]\ndelay = \"uniform:0.03:0.13\"  # x.y.z\n"
                                         "[codegen]\n");
  const auto r = run_wncs({"approx", "compare", "--config", ok, "--series", "mine", "--tau", "0.1"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(Cli_BadInput, AnOverflowingSeriesIsAnErrorNotARank) {
  // num = [1, -0.5, -1e308] gave ISE nan with exit 0 and ranked first.
  const std::string f =
      write_temp_file("huge.toml", "[approx.series.mine]\nnum = [1.0, -0.5, -1e308]\nden = [1.0, 0.5, 1.0]\n");
  expect_one_bad_input_line({"approx", "compare", "--config", f, "--series", "mine,dfr"}, 1,
                            "approx.series.mine.num has a coefficient -1e+308");
}

TEST(Cli_BadInput, TheSamplingPeriodHasOneRangeAndOneMessage) {
  const std::string f = write_temp_file("slow.toml", "[sampling]\nT = 500\n");
  const std::string msg = "sampling.T must be in (0, 60] s, got 500 s (in ";
  for (const std::vector<std::string>& c : {std::vector<std::string>{"analyze", "tcrit"},
                                            {"analyze", "loop"},
                                            {"simulate"},
                                            {"design", "pi"},
                                            {"codegen", "--target", "uno"}}) {
    auto a = c;
    a.insert(a.end(), {"--config", f});
    expect_one_bad_input_line(a, 1, msg);
    const auto r = run_wncs(a);
    EXPECT_NE(r.err.find("slow.toml:2)"), std::string::npos) << r.err;
  }
  expect_one_bad_input_line({"discretize", "plant", "--T", "500"}, 2, "--T must be in (0, 60]");
}

TEST(Cli_BadInput, ABadDelayIsAUsageErrorEverywhere) {
  for (const std::vector<std::string>& c : {std::vector<std::string>{"analyze", "loop", "--delay", "uniform:x"},
                                            {"design", "pi", "--delay", "uniform:x"},
                                            {"simulate", "--delay", "uniform:x"}})
    expect_one_bad_input_line(c, 2, "uniform:x");
}

TEST(Cli_BadInput, SimulateMeasuresStepInfoAgainstItsOwnSetpoint) {
  // The file's set-point is 100; --setpoint 50 must be the one the run and its step info use.
  const auto j = wncs::test::run_json({"simulate", "--setpoint", "50", "--duration", "10"});
  ASSERT_TRUE(j.contains("step_info")) << j.dump();
  const double sse = j["step_info"]["steady_state_error"].get<double>();
  EXPECT_LT(std::abs(sse), 1.0) << j["step_info"].dump();
  EXPECT_EQ(j["setpoint"].get<double>(), 50.0);
}
