// wncs analyze roots|tcrit through the executable: JSON contracts, determinism, exit codes, and one clear line
// for every bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "test_support.hpp"

using wncs::test::count_lines;
using wncs::test::run_wncs;
using wncs::test::write_temp_file;

namespace {

const std::string kMismatched = R"([dde]
A0 = [[-1.0, 0.0], [0.0, -2.0]]
A = [ [[0.5, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 0.5]] ]
delays = [0.3]
)";

/// Closed form of the paper's crossing (as in tds_test): |P(i w)| = |Q(i w)| then w tau = -arg(-P/Q) mod 2 pi.
double exact_tcrit() {
  const double a = 3.888, q1 = 1.69 * 4.159, q0 = 0.1488 * 4.159;
  const double B = a * a - q1 * q1, w = std::sqrt((-B + std::sqrt(B * B + 4 * q0 * q0)) / 2);
  const std::complex<double> s(0, w), P = s * s + a * s, Q = q1 * s + q0;
  double th = -std::arg(-P / Q);
  while (th < 0) th += 2 * std::numbers::pi;
  return th / w;
}

void expect_one_line_error(const wncs::test::RunResult& r, int code, const std::string& must_contain) {
  EXPECT_EQ(r.exit_code, code) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(must_contain), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

}  // namespace

TEST(CliAnalyzeRoots, JsonContractSortedWithConjugates) {
  // DDE (16) as the paper prints it (Ki read per second): the named reproduction.
  const auto r = run_wncs({"analyze", "roots", "--tau", "0.3", "--model", "dde16-as-printed", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["tau"].get<double>(), 0.3);
  EXPECT_GE(j["order"].get<int>(), 2);
  const auto& roots = j["roots"];
  ASSERT_GE(roots.size(), 4u);
  for (std::size_t i = 0; i < roots.size(); ++i) {
    const double re = roots[i]["re"], im = roots[i]["im"];
    EXPECT_LT(roots[i]["residual"].get<double>(), 1e-12);
    if (i > 0) {
      EXPECT_LE(re, roots[i - 1]["re"].get<double>());
    }
    // the quasi-polynomial of eq. (15) vanishes
    const std::complex<double> s(re, im);
    const auto P = s * s + 3.888 * s, Qe = (7.02871 * s + 0.6188592) * std::exp(-0.3 * s);
    EXPECT_LT(std::abs(P + Qe) / (std::abs(P) + std::abs(Qe)), 1e-5);
    if (im != 0.0) {
      bool conj = false;
      for (const auto& o : roots) conj = conj || (o["re"] == re && o["im"] == -im);
      EXPECT_TRUE(conj);
    }
  }
}

TEST(CliAnalyzeRoots, SweepJsonAndDeterministicOutput) {
  const auto a = run_wncs({"analyze", "roots", "--sweep", "0.01:0.5:0.01", "--format", "json"});
  const auto b = run_wncs({"analyze", "roots", "--sweep", "0.01:0.5:0.01", "--format", "json"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  const auto j = nlohmann::json::parse(a.out);
  ASSERT_EQ(j["taus"].size(), 50u);
  ASSERT_EQ(j["roots"].size(), 50u);
  for (const auto& row : j["roots"]) {
    ASSERT_GE(row.size(), 4u);
    EXPECT_TRUE(row[0].contains("re") && row[0].contains("im"));
  }
  const auto csv = run_wncs({"analyze", "roots", "--sweep", "0.1:0.2:0.05", "--format", "csv"});
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  EXPECT_EQ(csv.out.rfind("tau,rank,branch,re,im,residual\n", 0), 0u) << csv.out;
}

TEST(CliAnalyzeTcrit, ExactValueBesideThePaperAndRequirement) {
  const auto t = run_wncs({"analyze", "tcrit"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("paper (Galerkin, Fig. 9, DDE (16) as printed): 0.369 s"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("DDE (16) as printed (Ki per second): t_crit = 0.365727 s"), std::string::npos) << t.out;
  // The headline (the first t_crit line) is the continuous loop as built, Kp + (Ki/T)/s.
  EXPECT_EQ(t.out.find("t_crit = "), t.out.find("t_crit = 0.209375 s")) << t.out;

  const auto j =
      nlohmann::json::parse(run_wncs({"analyze", "tcrit", "--model", "dde16-as-printed", "--format", "json"}).out);
  EXPECT_NEAR(j["tau_crit"].get<double>(), exact_tcrit(), 1e-10);
  EXPECT_GT(j["omega"].get<double>(), 0);
  ASSERT_GE(j["crossings"].size(), 1u);
  EXPECT_EQ(j["crossings"][0]["direction"], "destabilizing");
  EXPECT_DOUBLE_EQ(j["crossings"][0]["tau"].get<double>(), j["tau_crit"].get<double>());

  // --require-tcrit gates on the loop as built (0.2094 s), not on DDE (16) as printed (0.3657 s).
  EXPECT_EQ(run_wncs({"analyze", "tcrit", "--require-tcrit", "0.2"}).exit_code, 0);
  const auto fail = run_wncs({"analyze", "tcrit", "--require-tcrit", "0.3", "--format", "json"});
  EXPECT_EQ(fail.exit_code, 3);
  EXPECT_EQ(count_lines(fail.err), 1) << fail.err;
  EXPECT_NE(fail.err.find("requirement not met"), std::string::npos);
  EXPECT_FALSE(fail.out.empty());  // the data is still written
}

TEST(CliAnalyze, ThreeStateExampleFromFile) {
  const std::string file = std::string(WNCS_SOURCE_DIR) + "/examples/dde-3state.toml";
  const auto r = run_wncs({"analyze", "roots", "--config", file, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GE(nlohmann::json::parse(r.out)["roots"].size(), 4u);
  const auto t = run_wncs({"analyze", "tcrit", "--config", file, "--max-tau", "5", "--format", "json"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_TRUE(nlohmann::json::parse(t.out)["tau_crit"].is_number());
  // --tau cannot replace two delays
  expect_one_line_error(run_wncs({"analyze", "roots", "--config", file, "--tau", "0.2"}), 1, "2 delays");
}

TEST(CliAnalyze, BadInputGetsOneClearLineAndItsExitCode) {
  // A flag value out of its table range (tds::roots_option_table, tcrit_option_table) is a usage error, exit 2.
  expect_one_line_error(run_wncs({"analyze", "roots", "--tau=-0.1"}), 2, "--tau must be >= 0 s, got -0.1 s");
  // not a finite duration: a usage error, from the one duration parser every duration flag uses
  expect_one_line_error(run_wncs({"analyze", "roots", "--tau", "nan"}), 2, "--tau must be a duration");
  expect_one_line_error(run_wncs({"analyze", "roots", "--tau", "abc"}), 2, "--tau must be a duration");
  expect_one_line_error(run_wncs({"analyze", "roots", "--sweep=-0.2:0.1:0.1"}), 2, "--sweep must be >= 0 s");
  expect_one_line_error(run_wncs({"analyze", "roots", "--count", "0"}), 2, "--count must be in [1, 1000]");
  expect_one_line_error(run_wncs({"analyze", "roots", "--order", "1"}), 2, "--order must be 0 (automatic) or in");
  expect_one_line_error(run_wncs({"analyze", "roots", "--threads", "65"}), 2, "--threads must be in [1, 64]");
  expect_one_line_error(run_wncs({"analyze", "roots", "--method", "qr"}), 2, "--method must be dense, sparse or auto");
  expect_one_line_error(run_wncs({"analyze", "tcrit", "--max-tau", "2e6"}), 2, "--max-tau must be in (0, 1000000] s");
  expect_one_line_error(run_wncs({"analyze", "tcrit", "--require-tcrit", "0"}), 2, "--require-tcrit must be > 0 s");
  expect_one_line_error(run_wncs({"analyze", "roots", "--bogus"}), 2, "bogus");
  expect_one_line_error(run_wncs({"analyze", "tcrit", "--max-tau", "0"}), 2, "--max-tau");
  expect_one_line_error(run_wncs({"analyze", "roots", "--config", write_temp_file("mismatch.toml", kMismatched)}), 1,
                        "dde.A");
  expect_one_line_error(run_wncs({"analyze", "roots", "--config", write_temp_file("empty.toml", "")}), 1, "empty.toml");
  expect_one_line_error(
      run_wncs({"analyze", "tcrit", "--config", write_temp_file("malformed.toml", "[dde\nA0 = [[1]]\n")}), 1,
      "malformed.toml");
  expect_one_line_error(
      run_wncs({"analyze", "roots", "--config",
                write_temp_file("negdelay.toml", "[dde]\nA0 = [[-1.0]]\nA = [ [[0.5]] ]\ndelays = [-0.1]\n")}),
      1, "dde.delays");
  expect_one_line_error(
      run_wncs({"analyze", "roots", "--config",
                write_temp_file("typo.toml", "[dde]\nA0 = [[-1.0]]\nA = [ [[0.5]] ]\ndelay = [0.1]\n")}),
      1, "delay");
  expect_one_line_error(run_wncs({"analyze", "roots", "--config", "/nonexistent/sys.toml"}), 1,
                        "/nonexistent/sys.toml");
}

TEST(CliAnalyze, HelpTeaches) {
  for (const std::string sub : {"roots", "tcrit"}) {
    const auto r = run_wncs({"analyze", sub, "--help"});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("Usage: wncs analyze " + sub), std::string::npos);
    EXPECT_NE(r.out.find("Examples:"), std::string::npos);
  }
}

TEST(CliAnalyze, PlotWritesAnImageOrFailsCleanly) {
  const std::string dir = wncs::test::temp_dir();
  const std::string svg = dir + "/fig9.svg";
  const auto r = run_wncs({"analyze", "roots", "--sweep", "0.01:0.6:0.01", "--plot", svg});
  if (r.exit_code != 0) {  // no gnuplot on this machine: one clear line, and no file
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(svg));
    return;
  }
  std::ifstream in(svg);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("<svg"), std::string::npos);
  EXPECT_NE(ss.str().find("crit"), std::string::npos);  // the t_crit marker (gnuplot typesets t_crit)
  const auto bad =
      run_wncs({"analyze", "roots", "--tau", "0.3", "--plot", dir + "/x.eps"});  // .svg, .png and .pdf are written
  EXPECT_EQ(bad.exit_code, 1);
}

namespace {
/// Independent check of the sampled loop: G(z) = b q / (1 - p q) (ZOH of K/(s+a)), PI of eq. (3)
/// U = (Kp + Ki q/(1-q)) E, round-trip delay q^d: (1-q)(1-pq) + (Kp(1-q) + Ki q) b q^(1+d) = 0 in q = 1/z.
/// Stable iff every root in q lies outside the unit circle.
bool sampled_loop_stable(int d) {
  const double K = 4.159, a = 3.888, T = 0.02, kp = 1.69, ki = 0.1488;
  const double p = std::exp(-a * T), b = K / a * (1 - p);
  std::vector<double> c(static_cast<std::size_t>(d) + 3, 0.0);  // ascending in q
  c[0] += 1;
  c[1] += -1 - p;
  c[2] += p;
  c[static_cast<std::size_t>(d) + 1] += kp * b;
  c[static_cast<std::size_t>(d) + 2] += (ki - kp) * b;
  // Roots by the companion matrix of the polynomial in z = 1/q (reverse order): all |z| < 1.
  const std::size_t n = c.size() - 1;
  std::vector<std::complex<double>> z(n);
  // Durand-Kerner on the monic polynomial in z: z^n + c[1] z^(n-1) + ... + c[n].
  for (std::size_t i = 0; i < n; ++i) z[i] = std::pow(std::complex<double>(0.4, 0.9), static_cast<double>(i));
  auto f = [&](std::complex<double> x) {
    std::complex<double> r = 1.0;
    for (std::size_t k = 1; k <= n; ++k) r = r * x + c[k];
    return r;
  };
  for (int it = 0; it < 2000; ++it)
    for (std::size_t i = 0; i < n; ++i) {
      std::complex<double> den = 1.0;
      for (std::size_t j = 0; j < n; ++j)
        if (j != i) den *= z[i] - z[j];
      z[i] -= f(z[i]) / den;
    }
  for (auto r : z)
    if (std::abs(r) >= 1.0) return false;
  return true;
}
}  // namespace

TEST(CliAnalyzeTcrit, SampledLoopAgreesWithAnIndependentRootCount) {
  auto r = run_wncs({"analyze", "tcrit", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("sampled_loop"));
  const int d = j["sampled_loop"]["max_stable_delay_samples"].get<int>();
  EXPECT_NEAR(j["sampled_loop"]["tau_crit"].get<double>(), d * 0.02, 1e-12);
  ASSERT_GE(d, 0);
  for (int k = 0; k <= d; ++k) EXPECT_TRUE(sampled_loop_stable(k)) << "d = " << k;
  EXPECT_FALSE(sampled_loop_stable(d + 1));
  // The sampled loop (per-sample Ki of eq. 3) is not DDE (16) (continuous Ki): its margin is smaller.
  EXPECT_LT(j["sampled_loop"]["tau_crit"].get<double>(), j["tau_crit"].get<double>());
  auto t = run_wncs({"analyze", "tcrit"});
  EXPECT_NE(t.out.find("sampled loop as implemented"), std::string::npos) << t.out;
}

namespace {
/// x' = -x + y(t - tau), y' = -y: det Delta = (s + 1)^2 at every tau (closed form): the only root is -1, double.
std::string double_root_file(double tau) {
  return write_temp_file("double_root_" + std::to_string(static_cast<int>(tau)) + ".toml",
                         "[dde]\nA0 = [[-1.0, 0.0], [0.0, -1.0]]\nA = [ [[0.0, 1.0], [0.0, 0.0]] ]\ndelays = [" +
                             std::to_string(tau) + "]\n");
}
}  // namespace

TEST(CliAnalyzeRootsVerdicts, DoubleRootAtLongDelaysWithMultiplicityOrAClearRefusal) {
  for (double tau : {10.0, 20.0, 40.0}) {
    const auto r = run_wncs({"analyze", "roots", "--config", double_root_file(tau), "--format", "json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["roots"].size(), 1u) << r.out;
    EXPECT_NEAR(j["roots"][0]["re"].get<double>(), -1.0, 1e-6);
    EXPECT_EQ(j["roots"][0]["im"].get<double>(), 0.0);
    EXPECT_EQ(j["roots"][0]["multiplicity"].get<int>(), 2);
    EXPECT_EQ(j["found"].get<int>(), 2);
    EXPECT_TRUE(j["exhausted"].get<bool>());
    EXPECT_EQ(j["verdict"], "stable");
    EXPECT_TRUE(j.contains("method") && j.contains("N"));
  }
  // The fixed order that listed -36 +- 48j with residual 0: now one line and exit 1 (only 2 of 4 roots).
  expect_one_line_error(
      run_wncs({"analyze", "roots", "--config", double_root_file(20), "--order", "200", "--tau", "20"}), 1,
      "only 2 of 4 roots");
}

TEST(CliAnalyzeRootsVerdicts, MarginalVerdictWithTolerance) {
  const std::string file = write_temp_file("zero.toml", "[dde]\nA0 = [[0.0]]\nA = [ [[0.0]] ]\ndelays = [1.0]\n");
  const auto r = run_wncs({"analyze", "roots", "--config", file});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("marginally stable at tau = 1 s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("|Re s| <= 1e-09"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("UNSTABLE"), std::string::npos) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;  // no "NOT converged" false alarm
}

TEST(CliAnalyzeRootsBounds, HugeDelayRefusedAndManyRootsAreRoots) {
  expect_one_line_error(run_wncs({"analyze", "roots", "--tau", "1e14"}), 1, "exceeds the bound");
  const auto r = run_wncs({"analyze", "roots", "--tau", "0.3", "--count", "100", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GE(j["found"].get<int>(), 100);
  for (const auto& x : j["roots"]) {  // the loop as built, Kp + (Ki/T)/s, as a quasi-polynomial evaluated here
    const std::complex<double> s(x["re"].get<double>(), x["im"].get<double>());
    const std::complex<double> P = s * s + 3.888 * s,
                               Qe = (1.69 * 4.159 * s + 0.1488 / 0.02 * 4.159) * std::exp(-s * 0.3);
    EXPECT_LT(std::abs(P + Qe) / (std::abs(P) + std::abs(Qe)), 1e-12) << s;
  }
}
