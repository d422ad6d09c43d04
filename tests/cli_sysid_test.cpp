// wncs sysid fit through the executable: formats, the JSON contract, --write-config read back as every
// command reads a system file, bad input (exit 1, the line named, no half-written file), usage errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "wncs/core/config.hpp"
#include "wncs/core/system.hpp"

using wncs::test::run_wncs;
using wncs::test::temp_dir;
using wncs::test::write_temp_file;

namespace {
const std::string kLog = std::string(WNCS_SOURCE_DIR) + "/examples/motor-step.csv";
}

TEST(Cli_Sysid, HelpTeaches) {
  auto r = run_wncs({"sysid", "fit", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* s : {"Usage: wncs sysid fit", "first-order-delay", "--write-config", "Examples:", "default"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
}

TEST(Cli_Sysid, JsonContractAndConsistentNumbers) {
  auto r = run_wncs({"sysid", "fit", kLog, "--model", "first-order-delay", "--estimate", "0:6", "--validate", "6:10",
                     "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"model", "K", "a", "theta", "fit_percent", "std_errors", "termination"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["model"], "first-order-delay");
  EXPECT_TRUE(j["std_errors"].contains("K"));
  EXPECT_GE(j["theta"].get<double>(), 0.0);
  const double K = j["K"], a = j["a"], T = j["discrete"]["T"];
  EXPECT_DOUBLE_EQ(j["time_constant"].get<double>(), 1 / a);
  // G(0) = K/a, the DC gain, beside the numerator K.
  EXPECT_DOUBLE_EQ(j["dc_gain"].get<double>(), j["K"].get<double>() / a);
  EXPECT_DOUBLE_EQ(j["discrete"]["paper_form"]["b"].get<double>(), K * T);
  EXPECT_DOUBLE_EQ(j["discrete"]["zoh"]["p"].get<double>(), std::exp(-a * T));
  const double fit = j["fit_percent"], r2 = j["r2"];
  EXPECT_NEAR(r2, 1 - (1 - fit / 100) * (1 - fit / 100), 1e-12);
  EXPECT_GT(j["validation"]["n"].get<int>(), 0);
  // Deterministic output.
  auto again = run_wncs({"sysid", "fit", kLog, "--model", "first-order-delay", "--estimate", "0:6", "--validate",
                         "6:10", "--format", "json"});
  EXPECT_EQ(again.out, r.out);
}

TEST(Cli_Sysid, TableAndCsv) {
  auto t = run_wncs({"sysid", "fit", kLog});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  for (const char* s : {"std error", "fit ", "termination", "ZOH", "paper's form"})
    EXPECT_NE(t.out.find(s), std::string::npos) << s;
  auto c = run_wncs({"sysid", "fit", kLog, "--format", "csv"});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_EQ(c.out.rfind("quantity,value,std_error\n", 0), 0u);
  EXPECT_NE(c.out.find("\nK,"), std::string::npos);
}

TEST(Cli_Sysid, WriteConfigIsReadBackExactlyByTheSystemLoader) {
  const std::string dir = temp_dir();
  const std::string base = dir + "/base.toml";
  std::ofstream(base) << "# my rig\n[plant]\nnum = [1.0]\nden = [1.0, 1.0]\n\n[sampling]\nT = 0.01\n\n[controller]\n"
                         "kp = 2.5  # tuned\nki = 0.2\n";
  const std::string out = dir + "/motor.toml";
  auto r = run_wncs({"sysid", "fit", kLog, "--model", "first-order-delay", "--config", base, "--write-config", out,
                     "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  const wncs::System s = wncs::system_from_config(wncs::Config::from_file(out));
  EXPECT_EQ(s.plant.tf.num, (wncs::Poly{j["K"].get<double>()}));
  EXPECT_EQ(s.plant.tf.den, (wncs::Poly{j["a"].get<double>(), 1.0}));
  EXPECT_EQ(s.plant.dead_time, j["theta"].get<double>());
  EXPECT_EQ(s.T, 0.01);
  EXPECT_EQ(s.pi.kp, 2.5);
  EXPECT_EQ(j["discrete"]["T"].get<double>(), 0.01);  // --T defaults to the system file's
  std::ifstream in(out);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("# my rig"), std::string::npos);
  EXPECT_NE(text.find("kp = 2.5  # tuned"), std::string::npos);
  EXPECT_NE(r.err.find("wrote"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(Cli_Sysid, BadDataIsOneClearErrorAndNoFileIsWritten) {
  struct Case {
    std::string csv, expect;
  };
  const Case cases[] = {
      {"t,u\n0,1\n0.1,2\n", "bad.csv:1: no output column 'y'"},
      {"t,u,y\n0,0,0\n0.1,1,1\n0.1,1,2\n", "bad.csv:4: time must be strictly increasing"},
      {"t,u,y\n0,0,0\n0.2,1,1\n0.1,1,2\n", "bad.csv:4: time must be strictly increasing"},
      {"t,u,y\n0,0,0\n0.1,1,NaN\n", "bad.csv:3: column 'y' must be finite"},
      {"t,u,y\n0,0,0\n0.1,1,1\n0.2,1,2\n", "too few samples"},
      {"t,u,y\n0,0,0\n0.1,0,1\n0.2,0,2\n0.3,0,1\n0.4,0,2\n0.5,0,3\n", "unidentifiable"},
  };
  const std::string dir = temp_dir();
  for (const auto& c : cases) {
    const std::string path = dir + "/bad.csv";
    std::ofstream(path) << c.csv;
    const std::string out = dir + "/never.toml";
    auto r = run_wncs({"sysid", "fit", path, "--write-config", out});
    EXPECT_EQ(r.exit_code, 1) << c.expect;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_EQ(wncs::test::count_lines(r.err), 1) << r.err;
    EXPECT_TRUE(r.out.empty());
    EXPECT_FALSE(std::filesystem::exists(out));
  }
  std::filesystem::remove_all(dir);
}

TEST(Cli_Sysid, DivergingFitIsAnError) {
  // y is the integral of u: an integrator, no finite pole fits.
  std::string csv = "t,u,y\n";
  double y = 0;
  for (int i = 0; i < 200; ++i) {
    const double u = (i / 20) % 2 ? 1.0 : 3.0;
    csv += std::to_string(0.01 * i) + "," + std::to_string(u) + "," + std::to_string(y) + "\n";
    y += 0.01 * u;
  }
  auto r = run_wncs({"sysid", "fit", write_temp_file("integ.csv", csv)});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("diverged"), std::string::npos) << r.err;
}

TEST(Cli_Sysid, UsageErrors) {
  EXPECT_EQ(run_wncs({"sysid", "fit"}).exit_code, 2);
  EXPECT_EQ(run_wncs({"sysid", "fit", kLog, "--estimate", "5"}).exit_code, 2);
  EXPECT_EQ(run_wncs({"sysid", "fit", kLog, "--estimate", "6:1"}).exit_code, 2);
  EXPECT_EQ(run_wncs({"sysid", "fit", kLog, "--T", "-1"}).exit_code, 2);
  auto m = run_wncs({"sysid", "fit", kLog, "--model", "second-order"});
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.err.find("first-order-delay"), std::string::npos);
  // A flag value out of its table range (sysid::fit_option_table) is a usage error naming the flag, exit 2;
  // the same value in [sysid] is an input error naming the file's line, exit 1.
  auto r = run_wncs({"sysid", "fit", kLog, "--restarts", "51"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--restarts must be in [0, 50], got 51"), std::string::npos) << r.err;
  const std::string cfg = wncs::test::write_temp_file("restarts.toml", "[sysid]\nrestarts = 51\n");
  auto rf = run_wncs({"sysid", "fit", kLog, "--config", cfg});
  EXPECT_EQ(rf.exit_code, 1);
  EXPECT_NE(rf.err.find("sysid.restarts"), std::string::npos) << rf.err;
  EXPECT_NE(rf.err.find("restarts.toml:2"), std::string::npos) << rf.err;
  auto col = run_wncs({"sysid", "fit", kLog, "--input-col", "pwm"});
  EXPECT_EQ(col.exit_code, 1);
  EXPECT_NE(col.err.find("no input column 'pwm'"), std::string::npos);
}

TEST(Cli_Sysid, PlotIsWritten) {
  const std::string dir = temp_dir();
  const std::string svg = dir + "/fit.svg";
  auto r = run_wncs({"sysid", "fit", kLog, "--plot", svg});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(svg);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("<svg"), std::string::npos);
  std::filesystem::remove_all(dir);
}
