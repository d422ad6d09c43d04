// wncs approx compare|fit: JSON contract, agreement with the library, bad input, help, plots.
#include <gtest/gtest.h>
#include <algorithm>
#include <sstream>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

using nlohmann::json;
using wncs::test::run_wncs;

TEST(Cli_Approx, CompareJsonKeepsTheContractAndScalesInTau) {
  auto r = run_wncs({"approx", "compare", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["series"].size(), 6u);
  for (const auto& s : j["series"]) {
    ASSERT_TRUE(s.contains("name"));
    ASSERT_TRUE(s["stable"].is_boolean());
    ASSERT_TRUE(s.contains("average"));
    ASSERT_EQ(s["ise"].size(), 3u);
    for (const auto& c : s["ise"]) {
      ASSERT_TRUE(c.contains("tau"));
      ASSERT_TRUE(c.contains("value"));
      ASSERT_TRUE(c["paper"].is_number());  // Table 3 has every cell
    }
    if (s["name"] == "marshall") {
      EXPECT_FALSE(s["stable"].get<bool>());
      EXPECT_TRUE(s["average"].is_null());
      for (const auto& c : s["ise"]) {
        EXPECT_TRUE(c["value"].is_null());
        EXPECT_TRUE(c["finite_value"].is_number());
        EXPECT_NE(c["reason"].get<std::string>().find("imaginary axis"), std::string::npos);
      }
    } else {
      EXPECT_TRUE(s["stable"].get<bool>());
      // ISE(tau) = tau ISE(1) for the scale-free series, and the average is the mean of the columns.
      const double one = s["ise"][2]["value"].get<double>();
      double sum = 0;
      for (const auto& c : s["ise"]) {
        EXPECT_NEAR(c["value"].get<double>(), c["tau"].get<double>() * one, 1e-12 * one);
        sum += c["value"].get<double>();
      }
      EXPECT_NEAR(s["average"].get<double>(), sum / 3, 1e-12);
    }
  }
  EXPECT_TRUE(j["ranking_differs"].is_boolean());
  EXPECT_EQ(j["ranking"].size(), 6u);
  EXPECT_EQ(j["ranking"].back(), "marshall");
}

TEST(Cli_Approx, CompareFiniteHorizonTableAndCsv) {
  auto j = run_wncs(
      {"approx", "compare", "--series", "marshall,pade(1,1)", "--tau", "1", "--horizon", "3", "--format", "json"});
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const json d = json::parse(j.out);
  ASSERT_EQ(d["series"].size(), 2u);
  // Marshall over [0, 3]: y = 1 - 2 cos(4t): closed form 3 - sin 4 + sin(8)/4 + 2*2 + (sin 24 - sin 8)/4.
  const double want = 3 - std::sin(4.0) + std::sin(8.0) / 4 + 4 + (std::sin(24.0) - std::sin(8.0)) / 4;
  EXPECT_NEAR(d["series"][0]["ise"][0]["value"].get<double>(), want, 1e-9);
  EXPECT_EQ(d["series"][1]["name"], "pade(1,1)");
  EXPECT_TRUE(d["series"][1]["ise"][0]["paper"].is_null());

  auto t = run_wncs({"approx", "compare"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  for (const char* s :
       {"pade", "marshall", "product", "laguerre", "paynter", "dfr", "ranking (exact)", "ranking (paper)"})
    EXPECT_NE(t.out.find(s), std::string::npos) << s;
  auto c = run_wncs({"approx", "compare", "--format", "csv", "--tau", "0.04,1"});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_EQ(wncs::test::count_lines(c.out), 1 + 6 * 2);
  EXPECT_EQ(c.out.rfind("series,stability,tau,ise", 0), 0u);
  // A missing value is an empty CSV field, not "-": Marshall has no infinite-horizon ISE (its ise field is
  // empty, its finite_horizon_ise filled), ise2 is not in Table 3 (paper, ratio, paper_average, paper_rank empty).
  auto m = run_wncs({"approx", "compare", "--format", "csv", "--tau", "1", "--series", "marshall,ise2"});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_EQ(m.out.find(",-"), std::string::npos) << m.out;
  EXPECT_NE(m.out.find("\nmarshall,marginal,1,,4"), std::string::npos) << m.out;
  const auto ise2 = m.out.find("\nise2,stable,1,0.1");
  ASSERT_NE(ise2, std::string::npos) << m.out;
  const std::string row = m.out.substr(ise2 + 1, m.out.find('\n', ise2 + 1) - ise2 - 1);
  EXPECT_EQ(std::count(row.begin(), row.end(), ','), 10) << row;
  EXPECT_EQ(row.substr(row.size() - 1), ",") << row;  // paper_rank: empty
}

TEST(Cli_Approx, FitCsvLeavesMissingValuesEmpty) {
  // Marshall has no infinite-horizon ISE: its fields are empty (not "-"); the fit's own ratio is 1.
  auto c = run_wncs({"approx", "fit", "--tau", "1", "--format", "csv"});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_EQ(c.out.rfind("series,ise_tau1,ratio_to_fit,ise_tau_1\n", 0), 0u) << c.out;
  EXPECT_NE(c.out.find("\nmarshall,,,\n"), std::string::npos) << c.out;
  // The fit's row: ISE(1) twice (ise_tau1 and the tau = 1 column, ISE(tau) = tau ISE(1)), ratio 1.
  const auto at = c.out.find("\nise2,");
  ASSERT_NE(at, std::string::npos) << c.out;
  std::vector<std::string> cells;
  std::stringstream row(c.out.substr(at + 1, c.out.find('\n', at + 1) - at - 1));
  for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
  ASSERT_EQ(cells.size(), 4u) << c.out;
  EXPECT_EQ(cells[1], cells[3]);
  EXPECT_EQ(cells[2], "1");
  EXPECT_EQ(c.out.find('-'), std::string::npos) << c.out;
}

TEST(Cli_Approx, FitBeatsTable2AndIsUsableAsASeries) {
  auto r = run_wncs({"approx", "fit", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["name"], "ise2");
  const double best = j["ise_tau1"].get<double>();
  EXPECT_LT(j["gradient_norm"].get<double>(), 1e-5);
  for (const auto& c : j["comparison"])
    if (!c["ise_tau1"].is_null()) {
      EXPECT_GE(c["ise_tau1"].get<double>(), best * (1 - 1e-12)) << c["name"];
    }
  // The same coefficients reach compare through --series ise2, with the same ISE.
  auto cmp = run_wncs({"approx", "compare", "--series", "ise2", "--tau", "1", "--format", "json"});
  ASSERT_EQ(cmp.exit_code, 0) << cmp.err;
  const json k = json::parse(cmp.out);
  EXPECT_NEAR(k["series"][0]["ise"][0]["value"].get<double>(), best, 1e-12);
  EXPECT_EQ(k["series"][0]["den"], j["den"]);
  auto g = run_wncs({"approx", "fit", "--general", "1,2", "--format", "json"});
  ASSERT_EQ(g.exit_code, 0) << g.err;
  EXPECT_EQ(json::parse(g.out)["name"], "ise(1,2)");
}

TEST(Cli_Approx, BadInputGetsOneClearError) {
  struct Case {
    std::vector<std::string> args;
    int code;
    std::string needle;
  };
  const std::string cfg = wncs::test::write_temp_file("zero.toml", "[approx.series.z]\nnum = [1.0]\nden = [0.0]\n");
  const std::string bad = wncs::test::write_temp_file("bad.toml", "[approx.series.b]\nnum = [1.0, 2.0]\n");
  for (const Case& c : std::vector<Case>{
           // A flag value out of its table range is a usage error (exit 2), as in every command.
           {{"approx", "compare", "--tau", "-0.1"}, 2, "--tau must be in [0, 3600] s"},
           {{"approx", "compare", "--average-over", "-1:1:0.5"}, 2, "--average-over must be in [0, 3600] s"},
           {{"approx", "compare", "--plot-tau", "0"}, 2, "--plot-tau must be > 0 s"},
           {{"approx", "fit", "--tau", "0.1,-1"}, 2, "--tau must be in [0, 3600] s"},
           {{"approx", "compare", "--tau", "1e300"}, 2, "--tau must be in [0, 3600] s"},
           {{"approx", "fit", "--plot-tau", "-1"}, 2, "--plot-tau"},
           {{"approx", "fit", "--order", "7"}, 2, "--order must be in [1, 6], got 7"},
           {{"approx", "compare", "--series", "nosuch"}, 1, "unknown delay series 'nosuch'"},
           {{"approx", "compare", "--horizon", "0"}, 2, "--horizon must be > 0 s or inf"},
           {{"approx", "compare", "--horizon", "abc"}, 2, "--horizon"},
           {{"approx", "compare", "--config", cfg, "--series", "z"}, 1, "den"},
           {{"approx", "compare", "--config", bad, "--series", "b"}, 1, "den"},
           {{"approx", "compare", "--plot", "out.eps"}, 1, ".svg, .png or .pdf"},
           {{"approx", "compare", "--nope"}, 2, "nope"},
           {{"approx", "fit", "--order", "0"}, 2, "--order"},
           {{"approx", "fit", "--general", "3,2"}, 2, "--general M"},
           {{"approx", "fit", "--order", "3", "--general", "1,2"}, 2, "not both"},
       }) {
    auto r = run_wncs(c.args);
    EXPECT_EQ(r.exit_code, c.code) << c.args.back() << ": " << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
    EXPECT_EQ(wncs::test::count_lines(r.err), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

TEST(Cli_Approx, HelpTeachesAndPlotIsWritten) {
  for (const char* cmd : {"compare", "fit"}) {
    auto h = run_wncs({"approx", cmd, "--help"});
    EXPECT_EQ(h.exit_code, 0);
    EXPECT_NE(h.out.find("Examples:"), std::string::npos);
    EXPECT_NE(h.out.find("ISE"), std::string::npos);
  }
  const std::string dir = wncs::test::temp_dir();
  const std::string svg = dir + "/approx.svg";
  auto p = run_wncs({"approx", "compare", "--series", "dfr,pade", "--plot", svg});
  if (p.exit_code == 1 && p.err.find("gnuplot") != std::string::npos) GTEST_SKIP() << "no gnuplot";
  ASSERT_EQ(p.exit_code, 0) << p.err;
  ASSERT_TRUE(std::filesystem::exists(svg));
  EXPECT_GT(std::filesystem::file_size(svg), 1000u);
  std::filesystem::remove_all(dir);
}
