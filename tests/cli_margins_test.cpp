// wncs analyze margins and the new forms of wncs discretize plant: JSON contracts, the cross-checks the
// issue asks for (continuous delay margin = analyze tcrit's tau_crit; sampled delay margin consistent with
// the sampled loop's whole-sample critical delay of lib/loop/margin), state-space and biproper input,
// fractional dead time, and one clear error for bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_support.hpp"

using nlohmann::json;
using wncs::test::run_wncs;
using wncs::test::write_temp_file;

TEST(Cli_Margins, DelayMarginsAgreeWithTcrit) {
  auto m = run_wncs({"analyze", "margins", "--format", "json"});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  auto j = json::parse(m.out);
  for (const char* k : {"gain_margin", "gain_crossover", "phase_margin", "phase_crossover", "delay_margin", "sampled"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"gain_margin", "gain_crossover", "phase_margin", "phase_crossover", "delay_margin"})
    EXPECT_TRUE(j["sampled"].contains(k)) << k;
  auto t = run_wncs({"analyze", "tcrit", "--format", "json"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  auto jt = json::parse(t.out);
  // The continuous loop as built (Kp + (Ki/T)/s) G(s): the delay margin is analyze tcrit's critical delay
  // (lib/tds, exact crossing conditions), at the same frequency.
  EXPECT_NEAR(j["delay_margin"].get<double>(), jt["tau_crit"].get<double>(), 1e-9);
  EXPECT_NEAR(j["gain_crossover"].get<double>(), jt["omega"].get<double>(), 1e-8);
  EXPECT_TRUE(j["gain_margin"].is_null());  // first order plant + PI: the phase never reaches -180 deg
  // Sampled: d whole samples are stable iff d T < delay margin, so lib/sim's largest stable d is
  // ceil(DM / T) - 1.
  const double T = j["sampled"]["T"].get<double>();
  const int dmax = jt["sampled_loop"]["max_stable_delay_samples"].get<int>();
  EXPECT_EQ(static_cast<int>(std::ceil(j["sampled"]["delay_margin"].get<double>() / T)) - 1, dmax);
  EXPECT_NEAR(j["sampled"]["delay_margin_samples"].get<double>() * T, j["sampled"]["delay_margin"].get<double>(),
              1e-15);
  // The sampled loop's phase crossover is at Nyquist (L(-1) < 0): the gain margin is -1/L(-1).
  EXPECT_NEAR(j["sampled"]["phase_crossover"].get<double>(), M_PI / T, 1e-9);
  EXPECT_TRUE(j["sampled"]["closed_loop_stable"].get<bool>());
}

TEST(Cli_Margins, TableAndPlot) {
  auto r = run_wncs({"analyze", "margins"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* s : {"delay margin [s]", "0.209375", "T = 0.02 s", "G(s) = 4.159/(s + 3.888)"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
  EXPECT_EQ(r.out.find("e^(-0 s)"), std::string::npos);
  const std::string png = wncs::test::temp_dir() + "/bode.png";
  auto p = run_wncs({"analyze", "margins", "--plot", png});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_GT(std::filesystem::file_size(png), 1000u);
  auto bad = run_wncs({"analyze", "margins", "--plot", wncs::test::temp_dir() + "/bode.txt"});
  EXPECT_EQ(bad.exit_code, 1);
}

TEST(Cli_DiscretizePlant, StateSpaceBiproperAndFractionalDeadTime) {
  // The paper's plant written as state space gives the same G(z) as num/den.
  auto ss = write_temp_file("ss.toml", "[plant]\nA = [[-3.888]]\nB = [[1.0]]\nC = [[4.159]]\nD = 0.0\n");
  auto a = run_wncs({"discretize", "plant", "--config", ss, "--method", "zoh", "--format", "json"});
  auto b = run_wncs({"discretize", "plant", "--method", "zoh", "--format", "json"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(json::parse(a.out)["num"], json::parse(b.out)["num"]);
  EXPECT_EQ(json::parse(a.out)["den"], json::parse(b.out)["den"]);
  // Biproper (s + 2)/(s + 5) with a fractional dead time: zoh by the modified z-transform.
  auto bp = write_temp_file("bp.toml", "[plant]\nnum = [1, 2]\nden = [1, 5]\ndead_time = 0.005\n");
  auto z = run_wncs({"discretize", "plant", "--config", bp, "--method", "zoh", "--format", "json"});
  ASSERT_EQ(z.exit_code, 0) << z.err;
  auto jz = json::parse(z.out);
  // Step response: 0 at k = 0, then 0.4 + 0.6 e^{-5 (kT - 0.005)}: the sum of num over den at z = 1 is 0.4.
  double n = 0, d = 0;
  for (double v : jz["num"]) n += v;
  for (double v : jz["den"]) d += v;
  EXPECT_NEAR(n / d, 0.4, 1e-13);
  EXPECT_NEAR(jz["num"][0].get<double>(), 0.0, 1e-15);
  // Every method on the biproper plant: impulse does not apply (note on stderr), the seven others do.
  auto all = run_wncs({"discretize", "plant", "--config", bp, "--method", "all", "--format", "json"});
  ASSERT_EQ(all.exit_code, 0) << all.err;
  EXPECT_EQ(json::parse(all.out).size(), 1u);  // with a fractional dead time only zoh applies
  EXPECT_NE(all.err.find("foh left out"), std::string::npos) << all.err;
  // The loop analyses refuse the direct feed-through with the key named.
  auto m = run_wncs({"analyze", "margins", "--config", bp});
  EXPECT_EQ(m.exit_code, 1);
  EXPECT_NE(m.err.find("plant.den"), std::string::npos) << m.err;
  // Table: T printed with G(z), the dead time with G(s).
  auto t = run_wncs({"discretize", "plant", "--config", bp, "--method", "zoh"});
  EXPECT_NE(t.out.find("T = 0.02 s"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("e^(-0.005 s)"), std::string::npos) << t.out;
}

TEST(Cli_DiscretizePlant, GbtAlphaPrewarpAndErrors) {
  auto g = run_wncs({"discretize", "plant", "--method", "gbt", "--alpha", "0", "--format", "json"});
  auto e = run_wncs({"discretize", "plant", "--method", "euler", "--format", "json"});
  ASSERT_EQ(g.exit_code, 0) << g.err;
  auto jg = json::parse(g.out), je = json::parse(e.out);
  EXPECT_EQ(jg["alpha"].get<double>(), 0.0);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_NEAR(jg["num"][k].get<double>(), je["num"][k].get<double>(), 1e-15);
    EXPECT_NEAR(jg["den"][k].get<double>(), je["den"][k].get<double>(), 1e-15);
  }
  auto w = run_wncs({"discretize", "plant", "--method", "tustin", "--prewarp", "5.8564", "--format", "json"});
  ASSERT_EQ(w.exit_code, 0) << w.err;
  EXPECT_EQ(json::parse(w.out)["prewarp"].get<double>(), 5.8564);
  auto bad = run_wncs({"discretize", "plant", "--method", "tustin", "--prewarp", "200"});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("--prewarp"), std::string::npos);
  auto misuse = run_wncs({"discretize", "plant", "--method", "zoh", "--alpha", "0.3"});
  EXPECT_EQ(misuse.exit_code, 2);
  auto ba = run_wncs({"discretize", "plant", "--method", "gbt", "--alpha", "2"});
  EXPECT_EQ(ba.exit_code, 1);
  auto both = write_temp_file("both.toml", "[plant]\nnum = [1]\nden = [1, 1]\nA = [[-1]]\nB = [1]\nC = [1]\n");
  auto bo = run_wncs({"discretize", "plant", "--config", both});
  EXPECT_EQ(bo.exit_code, 1);
  EXPECT_NE(bo.err.find("exclusive"), std::string::npos) << bo.err;
}

TEST(Cli_SimulateStepInfo, AgreesWithTheTraceItDescribes) {
  // The step_info of the single run against the CSV trace of the same run, computed here independently:
  // peak = max y, overshoot = 100 (peak - y_final)/y_final, the 90 % level first reached at the rise time's end.
  const std::string csv = wncs::test::temp_dir() + "/run.csv";
  auto r = run_wncs({"simulate", "--duration", "4", "--format", "json", "--csv", csv});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = json::parse(r.out);
  ASSERT_TRUE(j.contains("step_info")) << r.out;
  const auto& s = j["step_info"];
  EXPECT_EQ(s["settling_band"].get<double>(), 0.02);
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header t,setpoint,speed,...
  std::vector<double> t, y;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string a, b, c;
    std::getline(ss, a, ',');
    std::getline(ss, b, ',');
    std::getline(ss, c, ',');
    t.push_back(std::stod(a));
    y.push_back(std::stod(c));
  }
  ASSERT_GT(y.size(), 10u);
  const double yf = y.back(), peak = *std::max_element(y.begin(), y.end());
  EXPECT_NEAR(s["steady_state_value"].get<double>(), yf, 1e-6 * std::abs(yf));
  EXPECT_NEAR(s["peak"].get<double>(), peak, 1e-6 * peak);
  EXPECT_NEAR(s["overshoot_percent"].get<double>(), std::max(0.0, 100 * (peak - yf) / yf), 1e-4);
  EXPECT_NEAR(s["steady_state_error"].get<double>(), 100.0 - yf, 1e-6 * 100);
  ASSERT_TRUE(s["rise_time"].is_number());
  std::size_t k10 = 0, k90 = 0;
  while (y[k10] < 0.1 * yf) ++k10;
  while (y[k90] < 0.9 * yf) ++k90;
  // The interpolated rise time lies within one sample of the sample-based one.
  const double T = t[1] - t[0];
  EXPECT_NEAR(s["rise_time"].get<double>(), t[k90] - t[k10], 2 * T + 1e-12);
  auto bad = run_wncs({"simulate", "--duration", "1", "--settling-band", "1.5"});
  EXPECT_EQ(bad.exit_code, 2);  // a flag value out of its table range is a usage error (cli/options.hpp)
  EXPECT_NE(bad.err.find("--settling-band"), std::string::npos);
}
