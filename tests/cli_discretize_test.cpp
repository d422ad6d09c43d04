// wncs discretize plant|predictor: output contracts (JSON keys), agreement with the library and with an
// independent evaluation, help text, and one clear error for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

using nlohmann::json;
using wncs::test::run_wncs;

TEST(Cli_Discretize, PlantJsonContractAndClosedForms) {
  auto r = run_wncs({"discretize", "plant", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = json::parse(r.out);
  EXPECT_EQ(j["method"], "euler");
  EXPECT_DOUBLE_EQ(j["T"].get<double>(), 0.02);
  ASSERT_EQ(j["num"].size(), 2u);
  EXPECT_DOUBLE_EQ(j["num"][1].get<double>(), 4.159 * 0.02);
  EXPECT_DOUBLE_EQ(j["den"][0].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["den"][1].get<double>(), -(1 - 3.888 * 0.02));
  auto z = run_wncs({"discretize", "plant", "--method", "zoh", "--T", "0.01", "--format", "json"});
  ASSERT_EQ(z.exit_code, 0) << z.err;
  auto jz = json::parse(z.out);
  const double p = std::exp(-3.888 * 0.01);
  EXPECT_NEAR(jz["den"][1].get<double>(), -p, 1e-14);
  EXPECT_NEAR(jz["num"][1].get<double>(), 4.159 / 3.888 * (1 - p), 1e-14);
  auto all = run_wncs({"discretize", "plant", "--method", "all", "--format", "json"});
  ASSERT_EQ(all.exit_code, 0);
  EXPECT_EQ(json::parse(all.out).size(), 8u);  // zoh foh tustin euler backward_diff impulse matched gbt
}

TEST(Cli_Discretize, PlantTableComparesWithThePaper) {
  auto r = run_wncs({"discretize", "plant", "--method", "all"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* m : {"zoh", "tustin", "euler", "backward_diff", "eq. (2)"})
    EXPECT_NE(r.out.find(m), std::string::npos) << m;
  EXPECT_TRUE(r.err.empty());
}

TEST(Cli_Discretize, PredictorTauJsonEqualsIndependentEvaluation) {
  // (1 - G_dm(z)) G_hat(z) evaluated directly from the DFR series, Tustin and forward Euler.
  const double tau = 0.24, T = 0.02, a = 0.49, b = 0.0954;
  auto r = run_wncs({"discretize", "predictor", "--series", "dfr", "--tau", "0.24", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = json::parse(r.out);
  EXPECT_EQ(j["series"], "dfr");
  EXPECT_DOUBLE_EQ(j["T"].get<double>(), T);
  EXPECT_DOUBLE_EQ(j["tau"].get<double>(), tau);
  auto num = j["num"].get<std::vector<double>>(), den = j["den"].get<std::vector<double>>();
  ASSERT_FALSE(den.empty());
  EXPECT_DOUBLE_EQ(den[0], 1.0);
  for (std::complex<double> z : {std::complex<double>(0.3, 0.8), std::complex<double>(-1.7, 0.2), {2.0, -1.0}}) {
    const auto s = (2.0 / T) * (z - 1.0) / (z + 1.0);
    const auto x = s * tau;
    const auto gdm = (1.0 - a * x + b * x * x) / (1.0 + a * x + b * x * x);
    const auto ghat = (4.159 * T) / (z - (1.0 - 3.888 * T));
    const auto direct = (1.0 - gdm) * ghat;
    std::complex<double> n = 0, d = 0, q = 1.0 / z, qk = 1.0;
    for (std::size_t k = 0; k < std::max(num.size(), den.size()); ++k, qk *= q) {
      if (k < num.size()) n += num[k] * qk;
      if (k < den.size()) d += den[k] * qk;
    }
    EXPECT_NEAR(std::abs(n / d - direct), 0.0, 1e-12 * (1 + std::abs(direct)));
  }
}

TEST(Cli_Discretize, PredictorEmitsEveryKind) {
  auto t = run_wncs({"discretize", "predictor"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("numerator at z = 1: 0"), std::string::npos);
  auto j = run_wncs({"discretize", "predictor", "--series", "pade(2,2)", "--emit", "json"});
  ASSERT_EQ(j.exit_code, 0) << j.err;
  auto js = json::parse(j.out);
  EXPECT_EQ(js["num_at_z1"], "0");
  EXPECT_EQ(js["num"].size(), js["exact"]["num"].size());
  auto c = run_wncs({"discretize", "predictor", "--emit", "c", "--prefix", "my_sp"});
  ASSERT_EQ(c.exit_code, 0);
  EXPECT_NE(c.out.find("int my_sp_coefficients(double tau"), std::string::npos);
  auto l = run_wncs({"discretize", "predictor", "--emit", "latex"});
  ASSERT_EQ(l.exit_code, 0);
  EXPECT_NE(l.out.find("\\begin{align}"), std::string::npos);
  auto h = run_wncs({"discretize", "predictor", "--help"});
  EXPECT_EQ(h.exit_code, 0);
  for (const char* w : {"--series", "--emit", "--tau", "Examples", "eq. (11)"})
    EXPECT_NE(h.out.find(w), std::string::npos) << w;
  auto hp = run_wncs({"discretize", "plant", "--help"});
  EXPECT_EQ(hp.exit_code, 0);
  EXPECT_NE(hp.out.find("0.0831/(z - 0.92)"), std::string::npos);
}

TEST(Cli_Discretize, GivenPlantReproducesThePapersRoundedGhat) {
  // With G_hat = 0.0831/(z - 0.92) as printed, num[1] = 2 a (2/T) tau 0.0831 / D(tau) (DFR: a = 0.49).
  auto f = wncs::test::write_temp_file("given.toml",
                                       "[predictor]\nplant_method = \"given\"\nghat_num = [0.0831]\n"
                                       "ghat_den = [1, -0.92]\n");
  auto r = run_wncs({"discretize", "predictor", "--config", f, "--tau", "0.1", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = json::parse(r.out);
  const double tau = 0.1, D = 1 + 0.49 * 100 * tau + 0.0954 * 1e4 * tau * tau;
  EXPECT_NEAR(j["num"][1].get<double>(), 2 * 0.49 * 100 * tau * 0.0831 / D, 1e-14);
  EXPECT_NEAR(j["num"][3].get<double>(), -2 * 0.49 * 100 * tau * 0.0831 / D, 1e-14);
}

TEST(Cli_Discretize, BadInputGivesOneClearError) {
  struct Case {
    std::vector<std::string> args;
    int code;
    const char* needle;
  };
  const std::vector<Case> cases{
      // A flag value out of its table range is a usage error (exit 2), as in every command.
      {{"discretize", "predictor", "--tau", "-0.1"}, 2, "--tau must be >= 0 s, got -0.1 s"},
      {{"discretize", "predictor", "--T", "0"}, 2, "--T must be > 0 s, got 0 s"},
      {{"discretize", "predictor", "--T", "-0.02", "--tau", "0.1"}, 2, "--T must be > 0 s"},
      {{"discretize", "predictor", "--plant-method", "zz"}, 2, "--plant-method must be one of"},
      {{"discretize", "predictor", "--series-method", "zz"}, 2, "--series-method must be one of"},
      {{"discretize", "plant", "--T", "0"}, 2, "--T must be in (0, 60] s, got 0 s"},
      {{"discretize", "predictor", "--series", "nope"}, 1, "unknown delay series 'nope'"},
      {{"discretize", "plant", "--method", "trapezoid"}, 2, "--method must be one of"},
      {{"discretize", "predictor", "--emit", "pdf"}, 2, "--emit must be one of"},
      {{"discretize", "predictor", "--series-method", "zoh"}, 1, "not rational in tau"},
      {{"discretize", "predictor", "--emit", "c", "--prefix", "1x"}, 1, "C identifier"},
      {{"discretize", "predictor", "--tau", "0.1", "--emit", "c"}, 2, "--tau"},
      {{"discretize", "predictor", "--plant-method", "given"}, 1, "ghat_num"},
  };
  for (const auto& c : cases) {
    auto r = run_wncs(c.args);
    EXPECT_EQ(r.exit_code, c.code) << c.args.back() << ": " << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
    EXPECT_EQ(wncs::test::count_lines(r.err), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  // Malformed user series and a zero denominator in the system file.
  auto f = wncs::test::write_temp_file("bad_series.toml",
                                       "[approx.series.zero]\nnum = [1.0]\nden = [0.0]\n"
                                       "[approx.series.txt]\nnum = \"x\"\nden = [1.0]\n");
  for (const char* s : {"zero", "txt"}) {
    auto r = run_wncs({"discretize", "predictor", "--config", f, "--series", s});
    EXPECT_EQ(r.exit_code, 1) << s;
    EXPECT_EQ(wncs::test::count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(s), std::string::npos) << r.err;
  }
  // Unknown key in [predictor].
  auto k = wncs::test::write_temp_file("bad_key.toml", "[predictor]\nserie = \"dfr\"\n");
  auto rk = run_wncs({"discretize", "predictor", "--config", k});
  EXPECT_EQ(rk.exit_code, 1);
  EXPECT_NE(rk.err.find("serie"), std::string::npos) << rk.err;
  // [predictor] is shared with simulate: its fractional key is accepted (and ignored) here.
  auto fr = wncs::test::write_temp_file("fractional.toml", "[predictor]\nseries = \"pade\"\nfractional = true\n");
  auto rfr = run_wncs({"discretize", "predictor", "--config", fr, "--tau", "0.1", "--format", "json"});
  EXPECT_EQ(rfr.exit_code, 0) << rfr.err;
  EXPECT_NE(rfr.out.find("\"pade\""), std::string::npos) << rfr.out;
  // A bad [predictor] value names the key and the file's line (an input error, exit 1).
  auto m = wncs::test::write_temp_file("bad_method.toml", "[predictor]\nseries = \"dfr\"\nplant_method = \"zz\"\n");
  auto rm = run_wncs({"discretize", "predictor", "--config", m});
  EXPECT_EQ(rm.exit_code, 1);
  EXPECT_NE(rm.err.find("predictor.plant_method must be one of"), std::string::npos) << rm.err;
  EXPECT_NE(rm.err.find("bad_method.toml:3"), std::string::npos) << rm.err;
  // -o never leaves half a file: a directory that does not exist fails cleanly.
  auto ro = run_wncs({"discretize", "predictor", "--emit", "c", "-o", "/nonexistent-dir/x.c"});
  EXPECT_EQ(ro.exit_code, 1);
}
