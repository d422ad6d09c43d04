// Quiet wrong answers and absurd sizes (issue 12): each case gave exit 0 with a wrong or empty answer,
// or crashed, before; now it is exact or refused with one line naming the input.
#include <gtest/gtest.h>

#include <filesystem>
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
    const auto r = run_wncs({"approx", "compare", "--tau", "1", "--series", "pade", "--horizon", h, "--format", "json"});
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
           {{"simulate", "--config", tiny, "--duration", "60"}, 1, "controller steps"},
       })
    expect_refused(c);
}

TEST(Cli_Hardening, CodegenRefusesFirmwareThatCannotWork) {
  const std::string out = wncs::test::temp_dir();
  const auto big = write_temp_file("kp.toml", "[controller]\nkp = 1e39\n");
  const auto small = write_temp_file("ithres.toml", "[controller]\ni_thres = 1e-50\n");
  for (const Case& c : std::vector<Case>{
           {{"codegen", "--target", "uno", "--config", big, "--node", "controller", "--out", out}, 1, "controller.kp = 1e+39"},
           {{"codegen", "--target", "due", "--config", small, "--node", "controller", "--out", out}, 1,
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
           {{"simulate", "--runs", "0"}, 1, "--runs"},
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
    EXPECT_EQ(r.out, base.out) << t;
  }
  const auto ms = run_wncs({"simulate", "--delay", "uniform:30ms:130ms", "--duration", "2", "--format", "json"});
  ASSERT_EQ(ms.exit_code, 0) << ms.err;
  EXPECT_EQ(nlohmann::json::parse(ms.out)["delay"], "uniform:0.03:0.13");
  const auto slow = write_temp_file("slow.toml", "[sampling]\nT = 20\n");
  const auto bad_unit = write_temp_file("unit.toml", "[sampling]\nT = \"20 parsecs\"\n");
  for (const Case& c : std::vector<Case>{
           {{"simulate", "--delay", "uniform:30:130", "--duration", "10"}, 1, "not shorter than the simulated duration"},
           {{"simulate", "--config", slow, "--duration", "600"}, 1, "more than 20 times the plant's slowest time constant"},
           {{"simulate", "--config", bad_unit}, 1, "sampling.T must be a duration"},
           {{"simulate", "--duration", "5 fortnights"}, 2, "--duration must be a duration"},
       })
    expect_refused(c);
}
