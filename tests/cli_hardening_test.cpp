// Quiet wrong answers and absurd sizes: each case gave exit 0 with a wrong or empty answer,
// or crashed, before; now it is exact or refused with one line naming the input.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace fs = std::filesystem;
using wncs::test::run_wncs;
using wncs::test::write_temp_file;

namespace {
struct Case {
  std::vector<std::string> args;
  int code;
  std::string needle;
};

/// t [s] as a time in ms with the digits of the original (0.0213 -> "21.3").
std::string fmt_ms(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", t * 1000.0);
  return buf;
}

void expect_refused(const Case& c) {
  const auto r = run_wncs(c.args);
  std::string cmd;
  for (const auto& a : c.args) cmd += a + " ";
  EXPECT_EQ(r.exit_code, c.code) << cmd << "\n" << r.err << r.out.substr(0, 300);
  EXPECT_NE(r.err.find(c.needle), std::string::npos) << cmd << "\n" << r.err;
  EXPECT_EQ(wncs::test::count_lines(r.err), 1) << cmd << "\n" << r.err;
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << cmd << "\n" << r.out;
}
}  // namespace

TEST(Cli_Hardening, AnIseHorizonIsExactOrRefused) {
  // The infinite-horizon ISE (Lyapunov) is the reference; pade's error at tau = 1 decays like e^{-3 t},
  // so over 1e15 s (or 1e308 s) the two agree to double precision. Before: negative (-x) at 1e15.
  auto value = [](const std::string& h) {
    const auto r =
        run_wncs({"approx", "compare", "--tau", "1", "--series", "pade", "--horizon", h, "--format", "json"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    return j["series"][0]["ise"][0]["value"];
  };
  const auto inf = value("inf");
  ASSERT_TRUE(inf.is_number()) << inf;
  for (const char* h : {"1e15", "1e308"}) {
    const auto v = value(h);
    ASSERT_TRUE(v.is_number()) << h << ": " << v;
    EXPECT_NEAR(v.get<double>(), inf.get<double>(), 1e-12) << h;
    EXPECT_GT(v.get<double>(), 0.0);
  }
}

TEST(Cli_Hardening, IllConditionedOrOversizedPlantsAreRefused) {
  const auto stiff = write_temp_file("stiff.toml", "[plant]\nnum = [4.159]\nden = [1e-20, 1, 3.888]\n");
  std::string big = "[plant]\nnum = [1]\nden = [1";
  for (int i = 0; i < 25; ++i) big += ", 1";
  const auto order = write_temp_file("order.toml", big + "]\n");
  const auto dead = write_temp_file("dead.toml", "[plant]\ndead_time = 1e300\n");
  const auto tiny = write_temp_file("tiny.toml", "[sampling]\nT = 1e-6\n");
  for (const Case& c : std::vector<Case>{
           {{"simulate", "--config", stiff}, 1, "plant.den has a negligible leading coefficient"},
           {{"analyze", "tcrit", "--config", stiff}, 1, "ill-conditioned"},
           {{"simulate", "--config", order}, 1, "order 25; at most 20"},
           {{"simulate", "--config", dead}, 1, "plant.dead_time must be in [0, 86400]"},
           {{"simulate", "--config", tiny, "--duration", "60"}, 1, "periods; at most 5e+06"},
       })
    expect_refused(c);
}

TEST(Cli_Hardening, CodegenRefusesFirmwareThatCannotWork) {
  const std::string out = wncs::test::temp_dir();
  const auto big = write_temp_file("kp.toml", "[controller]\nkp = 1e39\n");
  const auto small = write_temp_file("ithres.toml", "[controller]\ni_thres = 1e-50\n");
  for (const Case& c : std::vector<Case>{
           {{"codegen", "--target", "uno", "--config", big, "--node", "controller", "--out", out},
            1,
            "controller.kp = 1e+39"},
           {{"codegen", "--target", "due", "--config", small, "--node", "controller", "--out", out},
            1,
            "controller.i_thres = 1e-50"},
           {{"simulate", "--config", big}, 1, "binary32"},
       })
    expect_refused(c);
  EXPECT_TRUE(fs::is_empty(out));  // nothing written, no hidden temporary folder
  fs::remove_all(out);
}

TEST(Cli_Hardening, KeysNoCommandReadsAreErrors) {
  const auto net = write_temp_file("net.toml", "[network]\nloss = 0.5\n");
  const auto est = write_temp_file("est.toml", "[estimator]\nwindow = 3\n");
  const auto approx = write_temp_file("approx.toml", "[approx]\nseries2 = 1\n");
  const auto tm = write_temp_file("tm.toml", "[sim]\ntm_min = 0.5\ntm_max = 0.1\n");
  for (const Case& c : std::vector<Case>{
           {{"simulate", "--config", net}, 1, "network.loss is not read by any command"},
           {{"simulate", "--config", est}, 1, "estimator.window is not read"},
           {{"analyze", "tcrit", "--config", approx}, 1, "unknown key 'series2' in [approx]"},
           {{"simulate", "--config", tm}, 1, "sim.tm_max must be >= sim.tm_min"},
       })
    expect_refused(c);
  const auto r = run_wncs({"simulate", "--config", tm});
  EXPECT_EQ(r.err.find("sim.tm_max sim.tm_max"), std::string::npos) << r.err;  // no key printed twice
}

TEST(Cli_Hardening, SystemFilesThatAreNotSmallTextFiles) {
  const std::string dir = wncs::test::temp_dir();
  for (const Case& c : std::vector<Case>{
           {{"analyze", "tcrit", "--config", "/dev/zero"}, 1, "larger than 4 MB"},
           {{"analyze", "tcrit", "--config", dir}, 1, "Is a directory"},
           {{"analyze", "tcrit", "--config", dir + "/missing.toml"}, 1, "No such file or directory"},
       })
    expect_refused(c);
  // A hostile file name is echoed on one line, shortened, its control characters escaped.
  const std::string weird = dir + "/a\nb" + std::string(200, 'x') + ".toml";
  const auto r = run_wncs({"analyze", "tcrit", "--config", weird});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(wncs::test::count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("a\\nb"), std::string::npos) << r.err;
  EXPECT_LT(r.err.size(), 250u) << r.err;
  fs::remove_all(dir);
}

TEST(Cli_Hardening, SizesAreBoundedAndUnknownChoicesAreUsageErrors) {
  for (const Case& c : std::vector<Case>{
           {{"simulate", "--runs", "2", "--threads", "-1"}, 2, "--threads must be in [0, 1024]"},
           {{"simulate", "--runs", "2", "--threads", "100000"}, 2, "--threads must be in [0, 1024]"},
           {{"simulate", "--runs", "0"}, 2, "--runs must be in [1, 1000000]"},
           {{"simulate", "--scenario", "fig13"}, 2, "fig13"},
           {{"codegen", "--target", "mega"}, 2, "mega"},
           {{"simulate", "--predictor", "ssp"}, 2, "ssp"},
           {{"discretize", "plant", "--method", "mega"}, 2, "mega"},
       })
    expect_refused(c);
}

TEST(Cli_Hardening, DurationsTakeUnitsAndImplausibleUnitsAreCaught) {
  // One parser (lib/core parse_duration): 20ms, 0.02s and 20000us are the paper's T = 0.02 s, so the
  // runs are identical to the default one.
  const auto base = run_wncs({"simulate", "--duration", "2", "--format", "json"});
  ASSERT_EQ(base.exit_code, 0) << base.err;
  for (const char* t : {"\"20ms\"", "\"0.02s\"", "\"20000us\""}) {
    const auto cfg = write_temp_file("t.toml", std::string("[sampling]\nT = ") + t + "\n");
    const auto r = run_wncs({"simulate", "--config", cfg, "--duration", "2s", "--format", "json"});
    EXPECT_EQ(r.exit_code, 0) << t << ": " << r.err;
    // The same run; only the statement that the file has no [sim] delay (the default link) differs.
    auto a = nlohmann::json::parse(r.out), b = nlohmann::json::parse(base.out);
    EXPECT_FALSE(a["defaults"]["delay"].is_null());
    a.erase("defaults");
    b.erase("defaults");
    EXPECT_EQ(a, b) << t;
  }
  const auto ms = run_wncs({"simulate", "--delay", "uniform:30ms:130ms", "--duration", "2", "--format", "json"});
  ASSERT_EQ(ms.exit_code, 0) << ms.err;
  EXPECT_EQ(nlohmann::json::parse(ms.out)["delay"], "uniform:0.03:0.13");
  const auto slow = write_temp_file("slow.toml", "[sampling]\nT = 20\n");
  const auto bad_unit = write_temp_file("unit.toml", "[sampling]\nT = \"20 parsecs\"\n");
  for (const Case& c : std::vector<Case>{
           {{"simulate", "--delay", "uniform:30:130", "--duration", "10"},
            1,
            "not shorter than the simulated duration"},
           {{"simulate", "--config", slow, "--duration", "600"},
            1,
            "more than 20 times the plant's slowest time constant"},
           {{"simulate", "--config", bad_unit}, 1, "sampling.T must be a duration"},
           {{"simulate", "--duration", "5 fortnights"}, 2, "--duration must be a duration"},
       })
    expect_refused(c);
}

namespace {
std::string join(const std::vector<std::string>& a) {
  std::string s;
  for (const auto& w : a) s += w + " ";
  return s;
}
}  // namespace

// Every duration flag of every command takes a unit suffix through the one parser (lib/core
// parse_duration): the run with "20ms" prints exactly what the run with "0.02" prints, and a bad unit
// is a usage error (exit 2) naming the flag. {command words, flag, value with a unit, the same in seconds}.
TEST(Cli_Hardening, EveryDurationFlagTakesAUnitSuffix) {
  const std::string log = std::string(WNCS_SOURCE_DIR) + "/examples/table1-trace.csv";
  const std::string step = std::string(WNCS_SOURCE_DIR) + "/examples/motor-step.csv";
  struct Flag {
    std::vector<std::string> cmd;
    std::string flag, with_unit, seconds;
  };
  const std::vector<Flag> flags{
      {{"analyze", "roots"}, "--tau", "300ms", "0.3"},
      {{"analyze", "roots"}, "--sweep", "0:100ms:50000us", "0:0.1:0.05"},
      {{"analyze", "tcrit"}, "--max-tau", "500ms", "0.5"},
      {{"analyze", "tcrit"}, "--require-tcrit", "100ms", "0.1"},
      {{"analyze", "loop", "--predictor", "csp", "--delays", "0:3samples"}, "--tm", "60ms", "0.06"},
      {{"analyze", "loop", "--predictor", "asp", "--delays", "0:3samples"}, "--tm-error", "20ms", "0.02"},
      {{"analyze", "loop", "--predictor", "asp", "--delays", "0:3samples"}, "--tm-max", "500ms", "0.5"},
      {{"analyze", "loop", "--predictor", "asp", "--delays", "0:2samples", "--map"},
       "--tm-range",
       "0:40ms:20ms",
       "0:0.04:0.02"},
      {{"analyze", "loop"}, "--delays", "0:100000us", "0:0.1s"},
      {{"analyze", "loop", "--predictor", "asp"}, "--delay", "uniform:30ms:130ms", "uniform:0.03:0.13"},
      {{"approx", "compare"}, "--tau", "240ms,1s", "0.24,1"},
      {{"approx", "compare"}, "--horizon", "20000ms", "20"},
      {{"approx", "compare"}, "--fallback-horizon", "10s", "10"},
      {{"approx", "compare"}, "--average-over", "0:1s:500ms", "0:1:0.5"},
      {{"approx", "compare"}, "--plot-tau", "500ms", "0.5"},
      {{"approx", "fit"}, "--tau", "240ms", "0.24"},
      {{"approx", "fit"}, "--plot-tau", "500ms", "0.5"},
      {{"discretize", "plant", "--method", "zoh"}, "--T", "10ms", "0.01"},
      {{"discretize", "predictor"}, "--T", "10ms", "0.01"},
      {{"discretize", "predictor"}, "--tau", "240ms", "0.24"},
      {{"estimate", log}, "--T", "20ms", "0.02"},
      {{"estimate", log}, "--tm-initial", "30ms", "0.03"},
      {{"simulate"}, "--duration", "1000ms", "1"},
      {{"simulate", "--duration", "1", "--predictor", "csp"}, "--tm", "60ms", "0.06"},
      {{"simulate", "--duration", "1"}, "--tm-initial", "40ms", "0.04"},
      {{"simulate", "--duration", "1"}, "--tm-max", "800ms", "0.8"},
      {{"simulate", "--duration", "1"}, "--delay", "uniform:30ms:130ms", "uniform:0.03:0.13"},
      {{"sysid", "fit", step}, "--T", "10ms", "0.01"},
      {{"sysid", "fit", step}, "--estimate", "0s:3000ms", "0:3"},
      {{"sysid", "fit", step}, "--validate", "1000ms:3s", "1:3"},
  };
  for (const auto& f : flags) {
    auto a = f.cmd, b = f.cmd, bad = f.cmd;
    a.insert(a.end(), {f.flag, f.with_unit, "--format", "json"});
    b.insert(b.end(), {f.flag, f.seconds, "--format", "json"});
    // a --delay spec is checked by lib/design's parser, and a bad one is a usage error as every flag value
    const bool spec = f.flag == "--delay";
    bad.insert(bad.end(), {f.flag, spec ? "uniform:20 parsecs:1" : "20 parsecs"});
    const auto ra = run_wncs(a), rb = run_wncs(b);
    EXPECT_EQ(ra.exit_code, rb.exit_code) << join(a) << "\n" << ra.err << rb.err;
    EXPECT_TRUE(ra.exit_code == 0 || ra.exit_code == 3) << join(a) << "\n" << ra.err;
    EXPECT_EQ(ra.out, rb.out) << join(a);
    EXPECT_FALSE(ra.out.empty()) << join(a);
    const auto rbad = run_wncs(bad);
    EXPECT_EQ(rbad.exit_code, 2) << join(bad) << "\n" << rbad.err;
    EXPECT_NE(rbad.err.find(f.flag), std::string::npos) << join(bad) << "\n" << rbad.err;
    EXPECT_EQ(wncs::test::count_lines(rbad.err), 1) << join(bad) << "\n" << rbad.err;
  }
  // capture's --duration needs a serial port; its value is parsed by the same function before the port
  // is opened.
  const auto cap = run_wncs({"capture", "--port", "/nonexistent-port", "--out", "x.csv", "--duration", "20 parsecs"});
  EXPECT_EQ(cap.exit_code, 2) << cap.err;
  EXPECT_NE(cap.err.find("--duration must be a duration"), std::string::npos) << cap.err;
}

// Plausibility checks: the usual unit mistakes are refused with a message naming the fix
// (exit 1); --allow-implausible proceeds with a one-line warning.
TEST(Cli_Hardening, UnitMistakesAreCaughtWithAFlagToProceed) {
  // A sysid log whose time column is in ms: the same samples with t x 1000. The fit that used to print
  // G = 0.00416/(s + 0.00389), "fit 98.8 %" is refused; with --time-unit ms it is the fit in seconds.
  const std::string step = std::string(WNCS_SOURCE_DIR) + "/examples/motor-step.csv";
  std::ifstream in(step);
  std::string line, ms_text;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 't') {
      ms_text += line + "\n";
      continue;
    }
    const auto c = line.find(',');
    ms_text += fmt_ms(std::stod(line.substr(0, c))) + line.substr(c) + "\n";
  }
  const auto ms_csv = write_temp_file("ms-step.csv", ms_text);
  const auto ref = run_wncs({"sysid", "fit", step, "--format", "json"});
  ASSERT_EQ(ref.exit_code, 0) << ref.err;
  const auto refused = run_wncs({"sysid", "fit", ms_csv});
  EXPECT_EQ(refused.exit_code, 1) << refused.out;
  EXPECT_NE(refused.err.find("a time column in ms read as seconds"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("--time-unit ms"), std::string::npos) << refused.err;
  EXPECT_EQ(wncs::test::count_lines(refused.err), 1) << refused.err;
  const auto fixed = run_wncs({"sysid", "fit", ms_csv, "--time-unit", "ms", "--format", "json"});
  ASSERT_EQ(fixed.exit_code, 0) << fixed.err;
  const auto jr = nlohmann::json::parse(ref.out), jf = nlohmann::json::parse(fixed.out);
  EXPECT_NEAR(jf["K"].get<double>(), jr["K"].get<double>(), 1e-6 * jr["K"].get<double>());
  EXPECT_NEAR(jf["a"].get<double>(), jr["a"].get<double>(), 1e-6 * jr["a"].get<double>());
  const auto forced = run_wncs({"sysid", "fit", ms_csv, "--allow-implausible", "--format", "json"});
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_NE(forced.err.find("warning:"), std::string::npos) << forced.err;

  // --delay uniform:30:130 (ms typed as seconds) was reported "stable" by analyze loop, and simulate ran
  // an hour of a loop whose feedback arrives after 30 s.
  for (const auto& args :
       std::vector<std::vector<std::string>>{{"analyze", "loop", "--delay", "uniform:30:130"},
                                             {"simulate", "--delay", "uniform:30:130", "--duration", "3600"}}) {
    const auto r = run_wncs(args);
    EXPECT_EQ(r.exit_code, 1) << join(args) << r.out.substr(0, 200);
    EXPECT_NE(r.err.find("delays are in seconds (write 30ms"), std::string::npos) << join(args) << r.err;
    EXPECT_NE(r.err.find("--allow-implausible"), std::string::npos) << r.err;
    EXPECT_EQ(wncs::test::count_lines(r.err), 1) << r.err;
  }
  const auto sim_forced = run_wncs(
      {"simulate", "--delay", "uniform:30:130", "--duration", "100", "--allow-implausible", "--format", "json"});
  EXPECT_EQ(sim_forced.exit_code, 0) << sim_forced.err;
  EXPECT_NE(sim_forced.err.find("warning: the smallest round trip is 30 s"), std::string::npos) << sim_forced.err;
  // The paper's own delays (30..130 ms) and fig12's (0.37..0.64 s) pass without a word.
  const auto ok =
      run_wncs({"analyze", "loop", "--delay", "uniform:0.37:0.64", "--predictor", "asp", "--format", "json"});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(ok.err, "");
}

// Plant order 200 (as num/den, as a 200-state A, or a 200-state [dde]) hung every command; now every
// command that reads the plant refuses it at once with the bound, naming the key and file:line.
TEST(Cli_Hardening, Order200IsRefusedByEveryCommand) {
  const int n = 200;
  std::string den = "[plant]\nnum = [1]\nden = [1";
  for (int i = 0; i < n; ++i) den += ", 1";
  const auto tf = write_temp_file("o200.toml", den + "]\n");
  auto square = [&](const char* diag) {
    std::string m = "[";
    for (int i = 0; i < n; ++i) {
      m += i ? ",[" : "[";
      for (int j = 0; j < n; ++j) m += std::string(j ? "," : "") + (i == j ? diag : "0");
      m += "]";
    }
    return m + "]";
  };
  std::string ones = "[1";
  for (int i = 1; i < n; ++i) ones += ",1";
  ones += "]";
  const auto ss =
      write_temp_file("ss200.toml", "[plant]\nA = " + square("-1") + "\nB = " + ones + "\nC = " + ones + "\n");
  const auto dde =
      write_temp_file("dde200.toml", "[dde]\nA0 = " + square("-1") + "\nA = [" + square("0.5") + "]\ndelays = [0.1]\n");
  const std::string log = std::string(WNCS_SOURCE_DIR) + "/examples/table1-trace.csv";
  const std::string step = std::string(WNCS_SOURCE_DIR) + "/examples/motor-step.csv";
  const std::vector<std::vector<std::string>> commands{{"simulate"},
                                                       {"analyze", "roots"},
                                                       {"analyze", "tcrit"},
                                                       {"analyze", "loop"},
                                                       {"analyze", "margins"},
                                                       {"discretize", "plant"},
                                                       {"discretize", "predictor"},
                                                       {"codegen", "--target", "uno", "--out", wncs::test::temp_dir()},
                                                       {"estimate", log},
                                                       {"sysid", "fit", step}};
  for (const auto& c : commands) {
    for (const auto& [cfg, needle] : std::vector<std::pair<std::string, std::string>>{
             {tf, "plant.den gives a plant of order 200; at most 20"}, {ss, "plant.A has 200 states"}}) {
      auto a = c;
      a.insert(a.end(), {"--config", cfg});
      expect_refused({a, 1, needle});
    }
  }
  // A 200-state [dde] is work analyze roots does in a fraction of a second; the crossing scan of
  // analyze tcrit (n^3 per point) refuses it at once, and the reader refuses more than 1000 states.
  expect_refused({{"analyze", "tcrit", "--config", dde}, 1, "at most 50 states (this DDE has 200)"});
  // 200 decoupled states x_i' = -(1 + i/100) x_i + 0.5 x_i(t - 0.1): the rightmost root is real and simple,
  // s = -1 + 0.5 e^{-0.1 s} (i = 0); the fixed point iteration s <- -1 + 0.5 e^{-0.1 s} contracts (factor 0.05).
  std::string a0 = "[";
  for (int i = 0; i < n; ++i) {
    a0 += i ? ",[" : "[";
    for (int j = 0; j < n; ++j) a0 += std::string(j ? "," : "") + (i == j ? std::to_string(-1.0 - i / 100.0) : "0");
    a0 += "]";
  }
  const auto distinct =
      write_temp_file("dde200d.toml", "[dde]\nA0 = " + a0 + "]\nA = [" + square("0.5") + "]\ndelays = [0.1]\n");
  const auto roots = run_wncs({"analyze", "roots", "--config", distinct, "--format", "json"});
  ASSERT_EQ(roots.exit_code, 0) << roots.err;
  double s = -0.5;
  for (int it = 0; it < 200; ++it) s = -1.0 + 0.5 * std::exp(-0.1 * s);
  const auto j = nlohmann::json::parse(roots.out);
  EXPECT_NEAR(j["roots"][0]["re"].get<double>(), s, 1e-10) << roots.out.substr(0, 400);
  EXPECT_EQ(j["roots"][0]["im"].get<double>(), 0.0) << roots.out.substr(0, 400);
  EXPECT_EQ(j["roots"][0]["multiplicity"].get<int>(), 1) << roots.out.substr(0, 400);
}

// Messages: one line, the echoed input at most ~80 characters with control characters escaped,
// whatever the command and whatever the bad value (a terminal escape, a tab, a newline, 300 characters).
TEST(Cli_Hardening, EchoedInputIsShortAndEscaped) {
  const std::string hostile = "a\x1b[2J\tb\nc" + std::string(300, 'x');
  const std::vector<std::vector<std::string>> runs{{"analyze", "roots", "--method", hostile},
                                                   {"simulate", "--predictor", hostile},
                                                   {"simulate", "--scenario", hostile},
                                                   {"simulate", "--series", hostile},
                                                   {"codegen", "--target", hostile},
                                                   {"discretize", "plant", "--method", hostile},
                                                   {"discretize", "predictor", "--emit", hostile},
                                                   {"sysid", "fit", "x.csv", "--model", hostile},
                                                   {"analyze", "loop", "--delays", hostile},
                                                   {"analyze", "loop", "--model", hostile, "--predictor", "dsp"},
                                                   {"approx", "fit", "--general", hostile},
                                                   {"estimate", "x.csv", "--T", hostile},
                                                   {"simulate", "--format", hostile},
                                                   {hostile}};
  for (const auto& a : runs) {
    const auto r = run_wncs(a);
    EXPECT_NE(r.exit_code, 0) << join(a);
    EXPECT_EQ(wncs::test::count_lines(r.err), 1) << join(a) << "\n" << r.err;
    EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << join(a) << "\n" << r.err;
    EXPECT_EQ(r.err.find('\t'), std::string::npos) << join(a) << "\n" << r.err;
    EXPECT_LT(r.err.size(), 400u) << join(a) << "\n" << r.err;
    EXPECT_NE(r.err.find("a\\x1b[2J\\tb\\nc"), std::string::npos) << join(a) << "\n" << r.err;
  }
}

// T = 20 (ms typed as seconds) for a plant whose time constant is 0.26 s: simulate refused it, but
// codegen wrote firmware and analyze loop/margins and discretize printed a loop of a settled plant.
TEST(Cli_Hardening, SamplingFarBeyondThePlantsTimeConstantIsCaught) {
  const auto slow = write_temp_file("slow.toml", "[sampling]\nT = 20\n");
  const std::string out = wncs::test::temp_dir();
  for (const auto& a :
       std::vector<std::vector<std::string>>{{"codegen", "--target", "uno", "--out", out, "--config", slow},
                                             {"analyze", "loop", "--config", slow},
                                             {"analyze", "margins", "--config", slow},
                                             {"discretize", "plant", "--config", slow},
                                             {"discretize", "predictor", "--config", slow}})
    expect_refused({a, 1, "sampling.T = 20 s is more than 20 times the plant's slowest time constant (0.257 s)"});
  expect_refused({{"discretize", "plant", "--method", "zoh", "--T", "20"}, 1, "--T = 20 s is more than 20 times"});
  EXPECT_FALSE(fs::exists(out + "/wncs_controller"));
  const auto forced = run_wncs({"discretize", "plant", "--method", "zoh", "--T", "20", "--allow-implausible"});
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_NE(forced.err.find("warning: --T = 20 s"), std::string::npos) << forced.err;
  // T = 20 ms is fine and silent.
  const auto ok = run_wncs({"discretize", "plant", "--method", "zoh", "--T", "20ms"});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(ok.err, "");
}
