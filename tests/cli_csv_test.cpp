// The CSVs of the commands (every column typed; tests/csv/check_csv.py checks all commands'
// shapes): here their numbers, against an independent computation.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"

using wncs::test::run_wncs;

namespace {

using Table = std::vector<std::map<std::string, std::string>>;

/// A CSV without quoted fields, as rows of column -> cell.
Table parse_csv(const std::string& text) {
  std::istringstream is(text);
  std::string line;
  std::vector<std::string> head;
  Table rows;
  auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::string cur;
    for (char c : l) {
      if (c == ',') {
        f.push_back(cur);
        cur.clear();
      } else {
        cur += c;
      }
    }
    f.push_back(cur);
    return f;
  };
  while (std::getline(is, line)) {
    if (line.empty()) continue;
    auto f = split(line);
    if (head.empty()) {
      head = f;
      continue;
    }
    EXPECT_EQ(f.size(), head.size()) << line;
    std::map<std::string, std::string> r;
    for (std::size_t i = 0; i < head.size() && i < f.size(); ++i) r[head[i]] = f[i];
    rows.push_back(r);
  }
  return rows;
}

double num(const std::string& s) { return std::stod(s); }

// zoh of the paper's plant 4.159/(s + 3.888) at T = 0.02: a = e^{-3.888 T}, G(z) = (4.159/3.888)(1 - a) z^-1 /
// (1 - a z^-1) (the ZOH closed form of a first-order lag); euler: 4.159 T z^-1 / (1 - (1 - 3.888 T) z^-1).
TEST(Cli_Csv, DiscretizePlantHasOneNumberPerColumn) {
  auto r = run_wncs({"discretize", "plant", "--method", "all", "--format", "csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto t = parse_csv(r.out);
  ASSERT_GE(t.size(), 8u);
  const double T = 0.02, a = std::exp(-3.888 * T);
  bool seen_zoh = false, seen_euler = false, seen_bd = false;
  for (auto& row : t) {
    EXPECT_EQ(num(row["T"]), T);
    EXPECT_EQ(num(row["den_0"]), 1.0);
    if (row["method"] == "zoh") {
      seen_zoh = true;
      EXPECT_NEAR(num(row["num_0"]), 0.0, 1e-15);
      EXPECT_NEAR(num(row["num_1"]), 4.159 / 3.888 * (1 - a), 1e-11);
      EXPECT_NEAR(num(row["den_1"]), -a, 1e-11);
      EXPECT_NEAR(num(row["pole_1_re"]), a, 1e-11);
      EXPECT_EQ(num(row["pole_1_im"]), 0.0);
      EXPECT_NEAR(num(row["dc_gain"]), 4.159 / 3.888, 1e-10);
      EXPECT_EQ(row["alpha"], "");
    }
    if (row["method"] == "euler") {
      seen_euler = true;
      EXPECT_NEAR(num(row["num_1"]), 4.159 * T, 1e-12);
      EXPECT_NEAR(num(row["den_1"]), -(1 - 3.888 * T), 1e-12);
    }
    if (row["method"] == "backward_diff") {
      seen_bd = true;
      EXPECT_EQ(row["num_1"], "0");  // a shorter numerator: its higher coefficients are 0, not missing
    }
    if (row["method"] == "gbt") {
      EXPECT_EQ(num(row["alpha"]), 0.5);
    }
  }
  EXPECT_TRUE(seen_zoh && seen_euler && seen_bd);
  auto pw = parse_csv(run_wncs({"discretize", "plant", "--method", "tustin", "--prewarp", "5", "--format", "csv"}).out);
  ASSERT_EQ(pw.size(), 1u);
  EXPECT_EQ(num(pw[0]["prewarp_rad_per_s"]), 5.0);
}

// The symbolic predictor as one table: its polynomials in tau, evaluated at tau = 0.1 and normalised by den_0,
// give the numeric coefficients `--tau 0.1` prints (that path evaluates the filter directly).
TEST(Cli_Csv, DiscretizePredictorSymbolicTableEvaluatesToTheNumericOne) {
  auto sym = run_wncs({"discretize", "predictor", "--format", "csv"});
  ASSERT_EQ(sym.exit_code, 0) << sym.err;
  const double tau = 0.1;
  std::map<std::pair<std::string, int>, double> sp;  // (part, k) -> value at tau
  for (auto& row : parse_csv(sym.out)) {
    if (row["filter"] != "sp") continue;
    sp[{row["part"], std::stoi(row["k"])}] += num(row["coefficient"]) * std::pow(tau, std::stoi(row["tau_power"]));
  }
  const double d0 = sp[{"den", 0}];
  ASSERT_NE(d0, 0.0);
  auto numeric = parse_csv(run_wncs({"discretize", "predictor", "--tau", "0.1", "--format", "csv"}).out);
  ASSERT_GE(numeric.size(), 3u);
  for (auto& row : numeric) {
    const int k = std::stoi(row["k"]);
    const double b = sp[{"num", k}] / d0, a = sp[{"den", k}] / d0;
    EXPECT_NEAR(num(row["num"]), b, 1e-9) << k;
    EXPECT_NEAR(num(row["den"]), a, 1e-9) << k;
  }
}

// The single run's CSV is its JSON flattened: one row, booleans true/false, counts as integers.
TEST(Cli_Csv, SimulateSingleRunIsOneTypedRowMatchingTheJson) {
  std::vector<std::string> a{"simulate", "--scenario", "fig12", "--duration", "5", "--loss", "0.1"};
  auto c = run_wncs([&] {
    auto v = a;
    v.insert(v.end(), {"--format", "csv"});
    return v;
  }());
  auto j = run_wncs([&] {
    auto v = a;
    v.insert(v.end(), {"--format", "json"});
    return v;
  }());
  ASSERT_EQ(c.exit_code, 0) << c.err;
  auto t = parse_csv(c.out);
  ASSERT_EQ(t.size(), 1u);
  auto& row = t[0];
  const auto js = nlohmann::json::parse(j.out);
  EXPECT_EQ(row["stable"], js["stable"].get<bool>() ? "true" : "false");
  EXPECT_EQ(row["oscillating"], js["oscillating"].get<bool>() ? "true" : "false");
  EXPECT_NEAR(num(row["iae"]), js["iae"].get<double>(), 1e-5 * js["iae"].get<double>());
  EXPECT_EQ(std::stoull(row["counters_drives_lost"]), js["counters"]["drives_lost"].get<unsigned long long>());
  EXPECT_EQ(std::stoull(row["counters_drives_sent"]), js["counters"]["drives_sent"].get<unsigned long long>());
  EXPECT_GT(std::stoull(row["counters_drives_lost"]), 0u);
  EXPECT_NEAR(num(row["step_info_rise_time"]), js["step_info"]["rise_time"].get<double>(), 1e-5);
  EXPECT_EQ(row["tm"], "");  // asp: no fixed t_m
  EXPECT_EQ(row["predictor"], "asp");
  for (auto& [k, v] : row) EXPECT_EQ(v.find(" of "), std::string::npos) << k;
}

}  // namespace
