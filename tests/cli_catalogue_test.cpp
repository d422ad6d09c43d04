// The plant catalogue (examples/catalogue/): plants other than the paper's, each a system file, through the
// analysis commands. Every number is checked against a computation made here, independently of the tool:
//  - the continuous loop as built, Gc(s) = Kp + (Ki/T)/s (the PI of eq. (3) adds Ki e(i) every period): its
//    crossings from F(w) = |P(jw)|^2 - |Q(jw)|^2 = 0 (P = s den, Q = (Kp s + Ki/T) num), found by a scan of w and
//    bisection, the delay from e^{-jw tau} = -P/Q, the direction from the sign of F'(w) (the classical criterion
//    of Cooke and van den Driessche), the stability at the plant's dead time from the roots of P + Q counted with
//    the crossings below it;
//  - the sampled loop: G(z) by ZOH from the partial fractions of G(s) (sum of r_i (e^{p_i T} - 1)/p_i /
//    (z - e^{p_i T})), the dead time as whole samples, and the roots of (z - 1) A(z) z^d + (Kp (z - 1) + Ki) B(z);
//  - the roots of analyze roots by their residual in the quasi-polynomial;
//  - the settings each command reports (T, Kp, Ki per second, the search window) equal the file's.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"
#include "wncs/core/poly.hpp"

using wncs::Poly;
using wncs::test::run_wncs;
using cplx = std::complex<double>;

namespace {

constexpr double kPi = std::numbers::pi;

/// One catalogue plant: the file and, written out here again, what it says.
struct Plant {
  const char* file;
  std::vector<double> num, den;  ///< descending powers of s, as in the file
  double dead_time, T, kp, ki;   ///< ki per sample, as in the file
};

const std::vector<Plant> kCatalogue = {
    {"heater", {0.02}, {1.0, 0.025}, 0.0, 0.5, 3.0, 0.0375},
    {"fast-first-order", {5000.0}, {1.0, 100.0}, 0.0, 0.001, 0.02, 0.002},
    {"second-order", {1.0}, {1.0, 3.0, 2.0}, 0.0, 0.05, 2.0, 0.05},
    {"lightly-damped", {4.0}, {1.0, 0.4, 4.0}, 0.0, 0.05, 0.1, 0.01},
    {"dead-time", {0.4}, {1.0, 0.2}, 1.0, 0.1, 1.0, 0.02},
    {"integrating", {1.0}, {1.0, 1.0, 0.0}, 0.0, 0.1, 0.5, 0.01},
    {"unstable", {1.0}, {1.0, -1.0}, 0.0, 0.01, 3.0, 0.02},
};

std::string fmt_num(double x) {
  std::ostringstream o;
  o.precision(17);
  o << x;
  return o.str();
}

std::string path(const Plant& p) { return std::string(WNCS_SOURCE_DIR) + "/examples/catalogue/" + p.file + ".toml"; }

nlohmann::json run_json(const std::vector<std::string>& args) {
  const auto r = run_wncs(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

/// The loop's quasi-polynomial P(s) + Q(s) e^{-s tau_dde}, with P = s den, Q = (Kp s + Ki/T) num.
struct Quasi {
  Poly P, Q;
  double dead_time;
};
Quasi as_built(const Plant& p) {
  return {Poly{0.0, 1.0} * Poly::from_descending(p.den), Poly{p.ki / p.T, p.kp} * Poly::from_descending(p.num),
          p.dead_time};
}

struct Cross {
  double w, tau_dde;  ///< tau_dde: the first loop delay (network + dead time) of this frequency in [0, 2 pi / w)
  bool destabilizing;
};

/// Every crossing frequency in [1e-5, 1e5] rad/s: sign changes of F(w) on a log grid, bisected.
std::vector<Cross> crossings(const Quasi& q) {
  auto F = [&](double w) { return std::norm(q.P(cplx(0, w))) - std::norm(q.Q(cplx(0, w))); };
  std::vector<Cross> out;
  const int n = 20000;
  double w0 = 1e-5, f0 = F(w0);
  for (int i = 1; i <= n; ++i) {
    const double w1 = 1e-5 * std::pow(1e10, double(i) / n), f1 = F(w1);
    if ((f0 < 0) != (f1 < 0)) {
      double a = w0, b = w1;
      for (int it = 0; it < 200 && b - a > 1e-15 * b; ++it) {
        const double m = 0.5 * (a + b);
        ((F(m) < 0) == (f0 < 0) ? a : b) = m;
      }
      const double w = 0.5 * (a + b);
      const cplx s(0, w);
      double th = -std::arg(-q.P(s) / q.Q(s));
      while (th < 0) th += 2 * kPi;
      out.push_back({w, th / w, f1 > f0});
    }
    w0 = w1;
    f0 = f1;
  }
  return out;
}

/// The critical network delay of the continuous loop: nullopt when stable for every delay.
struct Expected {
  bool stable_at_zero;
  std::optional<double> tau_crit, omega;
};
Expected expected_tcrit(const Quasi& q) {
  const auto cs = crossings(q);
  int rhp = 0;  // right-half-plane roots of P + Q (zero loop delay), then moved by the crossings below the dead time
  Poly pq = q.P;
  pq.c.resize(std::max(q.P.c.size(), q.Q.c.size()), 0.0);
  for (std::size_t i = 0; i < q.Q.c.size(); ++i) pq.c[i] += q.Q.c[i];
  for (const cplx r : pq.roots())
    if (r.real() > 0) ++rhp;
  std::vector<std::pair<double, bool>> all;  // (tau_dde, destabilizing) of every crossing up to far beyond
  for (const auto& c : cs)
    for (int k = 0; k < 50; ++k) all.push_back({c.tau_dde + 2 * kPi * k / c.w, c.destabilizing});
  for (const auto& [t, up] : all)
    if (t < q.dead_time) rhp += up ? 2 : -2;
  Expected e{rhp == 0, {}, {}};
  if (!e.stable_at_zero) {
    e.tau_crit = 0.0;
    return e;
  }
  for (const auto& c : cs)
    for (int k = 0; k < 50; ++k) {
      const double tau = c.tau_dde + 2 * kPi * k / c.w - q.dead_time;
      if (tau >= 0 && c.destabilizing && (!e.tau_crit || tau < *e.tau_crit)) {
        e.tau_crit = tau;
        e.omega = c.w;
      }
    }
  return e;
}

// --- complex polynomials (ascending coefficients) for the sampled loop ---
using CPoly = std::vector<cplx>;
CPoly mul(const CPoly& a, const CPoly& b) {
  CPoly r(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) r[i + j] += a[i] * b[j];
  return r;
}
CPoly add(CPoly a, const CPoly& b) {
  if (b.size() > a.size()) a.resize(b.size(), 0.0);
  for (std::size_t i = 0; i < b.size(); ++i) a[i] += b[i];
  return a;
}
double spectral_radius(CPoly p) {
  while (p.size() > 1 && std::abs(p.back()) < 1e-300) p.pop_back();
  const auto n = static_cast<Eigen::Index>(p.size()) - 1;
  if (n < 1) return 0.0;
  Eigen::MatrixXcd C = Eigen::MatrixXcd::Zero(n, n);
  for (Eigen::Index i = 1; i < n; ++i) C(i, i - 1) = 1.0;
  for (Eigen::Index i = 0; i < n; ++i) C(i, n - 1) = -p[static_cast<std::size_t>(i)] / p.back();
  const Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(C, false);
  const Eigen::VectorXcd ev = es.eigenvalues();
  double r = 0;
  for (Eigen::Index i = 0; i < ev.size(); ++i) r = std::max(r, std::abs(ev[i]));
  return r;
}

/// The largest network delay d (whole samples) with the sampled loop stable for 0..d; -1: unstable at 0.
/// G(z) by ZOH from the partial fractions of G(s) (distinct poles), the dead time as whole samples.
int expected_sampled_samples(const Plant& p, int dmax = 400) {
  const Poly den = Poly::from_descending(p.den), num = Poly::from_descending(p.num);
  const auto poles = den.roots();
  const Poly dden = den.derivative();
  CPoly A{1.0}, B{0.0};
  std::vector<cplx> k, zp;
  for (const cplx pi : poles) {
    const cplx r = num(pi) / dden(pi), e = std::exp(pi * p.T);
    zp.push_back(e);
    k.push_back(std::abs(pi) < 1e-12 ? r * p.T : r * (e - 1.0) / pi);
  }
  for (const cplx e : zp) A = mul(A, {-e, 1.0});
  for (std::size_t i = 0; i < zp.size(); ++i) {
    CPoly t{k[i]};
    for (std::size_t j = 0; j < zp.size(); ++j)
      if (j != i) t = mul(t, {-zp[j], 1.0});
    B = add(B, t);
  }
  const int d0 = static_cast<int>(std::lround(p.dead_time / p.T));
  const CPoly lhs = mul({-1.0, 1.0}, A), pic{p.ki - p.kp, p.kp};  // (z - 1) A(z);  Kp (z - 1) + Ki
  const CPoly rhs = mul(pic, B);
  int last = -1;
  for (int d = 0; d <= dmax; ++d) {
    CPoly zd(static_cast<std::size_t>(d0 + d) + 1, 0.0);
    zd.back() = 1.0;
    if (spectral_radius(add(mul(lhs, zd), rhs)) >= 1.0) break;
    last = d;
  }
  return last;
}

}  // namespace

TEST(CliCatalogue, TcritIsTheContinuousLoopAsBuiltAndTheSampledLoop) {
  for (const Plant& p : kCatalogue) {
    SCOPED_TRACE(p.file);
    const Expected e = expected_tcrit(as_built(p));
    const auto j = run_json({"analyze", "tcrit", "--config", path(p), "--format", "json"});
    ASSERT_TRUE(e.stable_at_zero) << "a catalogue loop is stable without network delay";
    EXPECT_TRUE(j["stable_at_zero"].get<bool>());
    ASSERT_TRUE(e.tau_crit.has_value());
    ASSERT_FALSE(j["tau_crit"].is_null()) << "the default window reaches the first crossing";
    EXPECT_NEAR(j["tau_crit"].get<double>(), *e.tau_crit, 1e-9 * (1 + *e.tau_crit));
    EXPECT_NEAR(j["omega"].get<double>(), *e.omega, 1e-8 * *e.omega);
    EXPECT_EQ(j["window"]["from"], "system");
    EXPECT_GE(j["max_tau"].get<double>(), *e.tau_crit);
    const int d = expected_sampled_samples(p);
    ASSERT_FALSE(j["sampled_loop"].is_null());
    EXPECT_EQ(j["sampled_loop"]["max_stable_delay_samples"].get<int>(), d);
    EXPECT_NEAR(j["sampled_loop"]["tau_crit"].get<double>(), d * p.T, 1e-12);
  }
}

TEST(CliCatalogue, HeaterFiguresOfTheIssue) {
  // 0.8/(40 s + 1), T = 0.5 s, Kp = 3, Ki = 0.0375 per sample: |P| = |Q| at w = 0.06 rad/s exactly
  // (w^4 + a^2 w^2 = b^2 (Kp^2 w^2 + (Ki/T)^2) with a = 0.025, b = 0.02: w^2 = 0.0036), tau = 26.18 s.
  const auto j = run_json({"analyze", "tcrit", "--config", path(kCatalogue[0]), "--format", "json"});
  EXPECT_NEAR(j["omega"].get<double>(), 0.06, 1e-12);
  EXPECT_NEAR(j["tau_crit"].get<double>(), 26.1799387799, 1e-8);
  EXPECT_EQ(j["sampled_loop"]["max_stable_delay_samples"].get<int>(), 52);
  EXPECT_EQ(j["model"], "as-built");
  // The same loop with Ki read per second (DDE (16) as printed) gives the optimistic 31.53 s.
  const auto p = run_json(
      {"analyze", "tcrit", "--config", path(kCatalogue[0]), "--model", "dde16-as-printed", "--format", "json"});
  Plant printed = kCatalogue[0];
  printed.ki *= printed.T;  // as_built() divides by T: Ki/T of this is the file's Ki
  EXPECT_NEAR(p["tau_crit"].get<double>(), *expected_tcrit(as_built(printed)).tau_crit, 1e-8);
  EXPECT_NEAR(p["tau_crit"].get<double>(), 31.53, 0.01);
}

TEST(CliCatalogue, MarginsContinuousDelayMarginIsTcrit) {
  for (const Plant& p : kCatalogue) {
    SCOPED_TRACE(p.file);
    const Quasi q = as_built(p);
    const Expected e = expected_tcrit(q);
    const auto j = run_json({"analyze", "margins", "--config", path(p), "--allow-implausible", "--format", "json"});
    EXPECT_EQ(j["model"], "as-built");
    // The gain crossover of L(s) = Q/P (|L| = 1 is F(w) = 0): the phase margin from arg L there.
    if (p.dead_time == 0.0) {
      ASSERT_FALSE(j["delay_margin"].is_null());
      EXPECT_NEAR(j["delay_margin"].get<double>(), *e.tau_crit, 1e-6 * (1 + *e.tau_crit));
      const double wc = j["gain_crossover"].get<double>();
      EXPECT_NEAR(wc, *e.omega, 1e-6 * wc);
      const cplx L = q.Q(cplx(0, wc)) / q.P(cplx(0, wc));
      double pm = 180.0 + std::arg(L) * 180.0 / kPi;
      EXPECT_NEAR(j["phase_margin"].get<double>(), pm, 1e-5);
    }
    // The sampled delay margin bounds the whole-sample delay: floor(DM / T) is the sampled loop's d_max.
    const int d = expected_sampled_samples(p);
    ASSERT_FALSE(j["sampled"]["delay_margin_samples"].is_null());
    EXPECT_EQ(static_cast<int>(std::ceil(j["sampled"]["delay_margin_samples"].get<double>())) - 1, d);
  }
}

TEST(CliCatalogue, RootsAreRootsOfTheLoopAsBuilt) {
  for (const Plant& p : kCatalogue) {
    SCOPED_TRACE(p.file);
    const Quasi q = as_built(p);
    const Expected e = expected_tcrit(q);
    // Half and twice the critical delay: stable, then unstable.
    for (const double f : {0.5, 2.0}) {
      const double tau = f * *e.tau_crit;
      const auto j = run_json({"analyze", "roots", "--config", path(p), "--tau", fmt_num(tau), "--format", "json"});
      const double L = tau + p.dead_time;
      for (const auto& r : j["roots"]) {
        const cplx s(r["re"].get<double>(), r["im"].get<double>());
        const cplx v = q.P(s) + q.Q(s) * std::exp(-s * L);
        // Normwise backward error: |P + Q e| over sum |p_i| |s|^i + |e| sum |q_i| |s|^i (a PI zero that cancels a
        // plant pole makes P(s) = Q(s) = 0 there: a relative test on |P| + |Q| would divide by zero).
        double scale = 0;
        for (std::size_t i = 0; i < q.P.c.size(); ++i) scale += std::abs(q.P.c[i]) * std::pow(std::abs(s), double(i));
        for (std::size_t i = 0; i < q.Q.c.size(); ++i)
          scale += std::abs(q.Q.c[i]) * std::pow(std::abs(s), double(i)) * std::abs(std::exp(-s * L));
        EXPECT_LT(std::abs(v), 1e-10 * scale) << "root " << s;
      }
      const double rightmost = j["roots"][0]["re"].get<double>();
      EXPECT_EQ(rightmost < 0, f < 1) << "tau = " << tau << " rightmost " << rightmost;
    }
  }
}

TEST(CliCatalogue, EffectiveSettingsAreTheFiles) {
  // No paper default leaks: what each command reports it used is the file's.
  for (const Plant& p : kCatalogue) {
    SCOPED_TRACE(p.file);
    const auto t = run_json({"analyze", "tcrit", "--config", path(p), "--format", "json"});
    EXPECT_NEAR(t["ki_per_second"].get<double>(), p.ki / p.T, 1e-12 * p.ki / p.T);
    EXPECT_FALSE(t.contains("paper_tau_crit"));
    const auto m = run_json({"analyze", "margins", "--config", path(p), "--allow-implausible", "--format", "json"});
    EXPECT_DOUBLE_EQ(m["sampled"]["T"].get<double>(), p.T);
    const auto r = run_wncs({"analyze", "tcrit", "--config", path(p)});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out.find("eq. 14"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("DDE (16)"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("paper"), std::string::npos) << r.out;
    const auto rr =
        run_wncs({"analyze", "roots", "--config", path(p), "--tau", fmt_num(0.5 * t["tau_crit"].get<double>())});
    ASSERT_EQ(rr.exit_code, 0) << rr.err;
    EXPECT_EQ(rr.out.find("DDE (16)"), std::string::npos) << rr.out;
  }
}

TEST(CliCatalogue, PaperSystemShowsItsThreeNumbers) {
  // DDE (16) as printed 0.3657 s (paper 0.369 s), the continuous loop as built 0.2094 s, the sampled loop 10
  // samples = 0.20 s; the headline and --require-tcrit are the loop as built.
  const Plant paper{"-", {4.159}, {1.0, 3.888}, 0.0, 0.02, 1.69, 0.1488};
  Plant printed = paper;
  printed.ki *= printed.T;
  const double built = *expected_tcrit(as_built(paper)).tau_crit,
               as_printed = *expected_tcrit(as_built(printed)).tau_crit;
  EXPECT_NEAR(built, 0.2094, 1e-4);
  EXPECT_NEAR(as_printed, 0.3657, 1e-4);
  const auto j = run_json({"analyze", "tcrit", "--format", "json"});
  EXPECT_NEAR(j["tau_crit"].get<double>(), built, 1e-10);
  EXPECT_NEAR(j["dde16_as_printed_tau_crit"].get<double>(), as_printed, 1e-10);
  EXPECT_DOUBLE_EQ(j["paper_tau_crit"].get<double>(), 0.369);
  EXPECT_EQ(j["sampled_loop"]["max_stable_delay_samples"].get<int>(), expected_sampled_samples(paper));
  EXPECT_EQ(expected_sampled_samples(paper), 10);
  EXPECT_EQ(run_wncs({"analyze", "tcrit", "--require-tcrit", "0.25"}).exit_code, 3);
  EXPECT_EQ(run_wncs({"analyze", "tcrit", "--require-tcrit", "0.2"}).exit_code, 0);
  const auto p = run_json({"analyze", "tcrit", "--model", "dde16-as-printed", "--format", "json"});
  EXPECT_NEAR(p["tau_crit"].get<double>(), as_printed, 1e-10);
  EXPECT_NEAR(p["as_built_tau_crit"].get<double>(), built, 1e-10);
}

// --- every other command on the catalogue ---

namespace {

/// The round trips each file's loop meets: [sim] delay, else the default link uniform:0.03:0.13 s.
struct Link {
  double rtt_min, rtt_max;
};
Link link_of(const Plant& p) {
  const std::string f = p.file;
  return f == "heater" ? Link{2.0, 6.0} : f == "fast-first-order" ? Link{0.002, 0.008} : Link{0.03, 0.13};
}

/// The roots of s den + (Kp s + Ki/T) num (the continuous loop as built, no delay) as the eigenvalues of the
/// companion matrix (Eigen), not lib/core's polynomial roots: 1 / min |Re| is the slowest time constant.
double slowest_closed_loop_tc(const Plant& p) {
  const Quasi q = as_built(p);
  Poly pq = q.P;
  pq.c.resize(std::max(q.P.c.size(), q.Q.c.size()), 0.0);
  for (std::size_t i = 0; i < q.Q.c.size(); ++i) pq.c[i] += q.Q.c[i];
  const auto n = static_cast<Eigen::Index>(pq.c.size()) - 1;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 1; i < n; ++i) C(i, i - 1) = 1.0;
  for (Eigen::Index i = 0; i < n; ++i) C(i, n - 1) = -pq.c[static_cast<std::size_t>(i)] / pq.c.back();
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(C, false).eigenvalues();
  double rate = INFINITY;
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    EXPECT_LT(ev[i].real(), 0.0) << "a catalogue loop is stable without delay";
    rate = std::min(rate, std::abs(ev[i].real()));
  }
  return 1.0 / rate;
}

/// simulate's documented default duration: 10 tau_cl + 10 (largest round trip + dead time), two significant
/// digits up, in [100 T, min(3600, 1e6 T)].
double expected_duration(const Plant& p) {
  const double x = 10 * slowest_closed_loop_tc(p) + 10 * (link_of(p).rtt_max + p.dead_time);
  const double e = std::pow(10.0, std::floor(std::log10(x)) - 1);
  return std::clamp(std::ceil(x / e - 1e-9) * e, 100 * p.T, std::min(3600.0, 1e6 * p.T));
}

double setpoint_of(const Plant& p) {
  const std::string f = p.file;
  return f == "heater"             ? 30.0
         : f == "fast-first-order" ? 1000.0
         : f == "dead-time"        ? 20.0
         : f == "integrating"      ? 5.0
         : f == "unstable"         ? 1.0
                                   : 10.0;
}

}  // namespace

TEST(CliCatalogue, SimulateRunsTheLoopsTimeScaleAndSettles) {
  for (const Plant& p : kCatalogue) {
    SCOPED_TRACE(p.file);
    // No predictor: the loop as built, stable for every catalogue link (each largest round trip is below t_crit).
    const auto j =
        run_json({"simulate", "--config", path(p), "--predictor", "none", "--allow-implausible", "--format", "json"});
    EXPECT_NEAR(j["duration"].get<double>(), expected_duration(p), 1e-9 * expected_duration(p));
    EXPECT_FALSE(j["defaults"]["duration"].is_null());
    EXPECT_DOUBLE_EQ(j["setpoint"].get<double>(), setpoint_of(p));
    // The step settles within the run: the mean error over its last 20 % is within 2 % of r, and stepinfo's final
    // value is r within 2 % (an independent reading of the same trace: the last sample).
    EXPECT_TRUE(j["stable"].get<bool>());
    EXPECT_LT(std::abs(j["steady_state_error"].get<double>()), 0.02 * setpoint_of(p));
    EXPECT_NEAR(j["step_info"]["steady_state_value"].get<double>(), setpoint_of(p), 0.02 * setpoint_of(p));
  }
}

TEST(CliCatalogue, AnalyzeLoopIsTheSampledLoop) {
  for (const Plant& p : kCatalogue) {
    SCOPED_TRACE(p.file);
    const auto j = run_json({"analyze", "loop", "--config", path(p), "--allow-implausible", "--format", "json"});
    EXPECT_EQ(j["predictor"], "none");
    EXPECT_DOUBLE_EQ(j["T"].get<double>(), p.T);
    EXPECT_EQ(j["max_stable_delay_samples"].get<int>(), expected_sampled_samples(p));
    // csp's t_m without [sim] tm_fixed: the mean round trip of the file's delay (not the paper's 0.06 s).
    const auto c = run_json({"analyze", "loop", "--config", path(p), "--predictor", "csp", "--delays", "0",
                             "--allow-implausible", "--format", "json"});
    EXPECT_NEAR(c["tm"].get<double>(), 0.5 * (link_of(p).rtt_min + link_of(p).rtt_max), 1e-12);
  }
}

TEST(CliCatalogue, DiscretizeIsTheZohOfThePartialFractions) {
  for (const Plant& p : kCatalogue) {
    SCOPED_TRACE(p.file);
    const auto j = run_json({"discretize", "plant", "--config", path(p), "--method", "zoh", "--format", "json"});
    EXPECT_DOUBLE_EQ(j["T"].get<double>(), p.T);
    // G(z) = sum r_i (e^{p_i T} - 1)/p_i / (z - e^{p_i T}): its poles e^{p_i T} are the roots of den(z^-1) z^n, and
    // its DC gain G(1) is G(0) of the plant (a pole at 0 excepted).
    const auto den = j["den"].get<std::vector<double>>();
    const Poly sden = Poly::from_descending(p.den);
    for (const cplx s : sden.roots()) {
      const cplx z = std::exp(s * p.T);
      cplx v = 0;
      for (std::size_t k = 0; k < den.size(); ++k) v += den[k] * std::pow(z, -static_cast<double>(k));
      EXPECT_LT(std::abs(v), 1e-9) << "pole " << s;
    }
    if (std::abs(sden(0.0)) > 0) {
      const auto num = j["num"].get<std::vector<double>>();
      double a = 0, b = 0;
      for (double x : num) a += x;
      for (double x : den) b += x;
      EXPECT_NEAR(a / b, Poly::from_descending(p.num)(0.0) / sden(0.0), 1e-9 * std::abs(a / b));
    }
  }
}

TEST(CliCatalogue, DesignPiFiguresAreTheFilesLoop) {
  for (const Plant& p : kCatalogue) {
    SCOPED_TRACE(p.file);
    // The lightly damped loop's margin scan (161 samples, searched to 3 x 161 + 10 for both gain pairs) takes 6 s of
    // CPU: its sampled margin is checked by AnalyzeLoopIsTheSampledLoop, the same lib/loop scan.
    if (std::string(p.file) == "lightly-damped") continue;
    // The abscissa objective: the margin figures only for the two gain pairs (the lightly damped loop's 161
    // samples make every delay-margin evaluation a long scan).
    std::vector<std::string> args{"design", "pi",          "--config", path(p),  "--objective", "abscissa", "--starts",
                                  "1",      "--max-evals", "4",        "--runs", "3",           "--format", "json"};
    if (std::string(p.file) == "heater") {  // its [sim] loss: refused by the jump-linear figures, named
      const auto r = run_wncs(args);
      EXPECT_EQ(r.exit_code, 1);
      EXPECT_NE(r.err.find("--loss 0"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find("heater.toml:"), std::string::npos) << r.err;
      args.insert(args.end(), {"--loss", "0"});
    }
    const auto j = run_json(args);
    EXPECT_DOUBLE_EQ(j["setpoint"].get<double>(), setpoint_of(p));
    EXPECT_EQ(j["reference"]["margin_samples"].get<int>(), expected_sampled_samples(p));
    EXPECT_DOUBLE_EQ(j["reference"]["kp"].get<double>(), p.kp);
    // The abscissa at the largest round trip of the file's delay: its root is a root of the loop as built there.
    EXPECT_DOUBLE_EQ(j["tau"].get<double>(), link_of(p).rtt_max);
    EXPECT_NE(j["tau_from"].get<std::string>().find("largest round trip"), std::string::npos);
    EXPECT_NEAR(j["duration"].get<double>(), expected_duration(p), 1e-9 * expected_duration(p));
    const Quasi q = as_built(p);
    const auto& a = j["reference"]["abscissa"];
    const cplx s(a["root"]["re"].get<double>(), a["root"]["im"].get<double>());
    const double L = link_of(p).rtt_max + p.dead_time;
    const cplx v = q.P(s) + q.Q(s) * std::exp(-s * L);
    EXPECT_LT(std::abs(v), 1e-7 * (std::abs(q.P(s)) + std::abs(q.Q(s)) + 1)) << s;
    EXPECT_DOUBLE_EQ(a["value"].get<double>(), s.real());
    EXPECT_EQ(a["value"].get<double>() < 0, link_of(p).rtt_max < *expected_tcrit(q).tau_crit);
  }
}

TEST(CliCatalogue, ApproxCompareTakesTheFilesDelays) {
  // The heater's [sim] delay uniform:2:6: its smallest, mean and largest round trip, not Table 3's 0.04, 0.24, 1.
  const auto j =
      run_json({"approx", "compare", "--config", path(kCatalogue[0]), "--series", "pade(1,1)", "--format", "json"});
  EXPECT_EQ(j["taus"].get<std::vector<double>>(), (std::vector<double>{2.0, 4.0, 6.0}));
  // Pade (1,1)'s step response 1 - 2 e^{-2t/tau} against H(t - tau): ISE = 2 tau e^{-2} in closed form.
  ASSERT_EQ(j["series"].size(), 1u);
  for (const auto& c : j["series"][0]["ise"]) {
    const double tau = c["tau"].get<double>();
    EXPECT_NEAR(c["value"].get<double>(), 2 * tau * std::exp(-2.0), 1e-6 * tau);
  }
  // A file without [sim] delay keeps Table 3's delays (the approximants do not depend on the plant).
  const auto d = run_json({"approx", "compare", "--config", path(kCatalogue[2]), "--format", "json"});
  EXPECT_EQ(d["taus"].get<std::vector<double>>(), (std::vector<double>{0.04, 0.24, 1.0}));
}

TEST(CliCatalogue, NamesAreTheFilesOutput) {
  const auto r = run_wncs({"simulate", "--config", path(kCatalogue[0]), "--csv", "-"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("t,setpoint,temperature,duty_percent"), std::string::npos);
  EXPECT_NE(r.out.find("30 degC (temperature)"), std::string::npos);
  for (const Plant& p : kCatalogue) {
    SCOPED_TRACE(p.file);
    for (const std::vector<std::string>& cmd :
         {std::vector<std::string>{"simulate", "--config", path(p), "--predictor", "none", "--allow-implausible"},
          std::vector<std::string>{"analyze", "loop", "--config", path(p), "--allow-implausible"}}) {
      const auto o = run_wncs(cmd);
      ASSERT_EQ(o.exit_code, 0) << o.err;
      EXPECT_EQ(o.out.find("eq. (14)"), std::string::npos) << o.out;
      EXPECT_EQ(o.out.find("DDE (16)"), std::string::npos) << o.out;
    }
  }
}

TEST(CliCatalogue, RootsAtZeroDelayCountADoubleRoot) {
  // The fast first-order loop without delay: s (s + 100) + 5000 (0.02 s + 2) = (s + 100)^2, a double root.
  const auto j = run_json({"analyze", "roots", "--config", path(kCatalogue[1]), "--tau", "0", "--format", "json"});
  ASSERT_EQ(j["roots"].size(), 1u);
  EXPECT_NEAR(j["roots"][0]["re"].get<double>(), -100.0, 1e-6);
  EXPECT_NEAR(j["roots"][0]["im"].get<double>(), 0.0, 1e-6);
  EXPECT_EQ(j["roots"][0]["multiplicity"].get<int>(), 2);
}

TEST(CliCatalogue, HelpAndMessagesNameTheFilesSettings) {
  const std::string h = path(kCatalogue[0]);
  const auto help = run_wncs({"simulate", "--config", h, "--help"});
  ASSERT_EQ(help.exit_code, 0) << help.err;
  EXPECT_NE(help.out.find("--tm-max 8: [sim] tm_max"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--loss 0.1: [sim] loss"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--duration 460: the loop's time scale"), std::string::npos) << help.out;
  // The jump-linear analysis under the file's delay keeps the file's loss: refused, naming the line and a flag
  // that exists; --loss 0 analyses the lossless loop.
  const auto lossy = run_wncs({"analyze", "loop", "--config", h, "--delay", "uniform:2:6"});
  EXPECT_EQ(lossy.exit_code, 1);
  EXPECT_NE(lossy.err.find("heater.toml:"), std::string::npos) << lossy.err;
  EXPECT_NE(lossy.err.find("--loss 0"), std::string::npos) << lossy.err;
  const auto j =
      run_json({"analyze", "loop", "--config", h, "--delay", "uniform:2:6", "--loss", "0", "--format", "json"});
  EXPECT_TRUE(j["ms_stable"].get<bool>());
  // The DSP's line from the file's tm_max is the line of --tm-max 8: the same first instability.
  const auto a =
      run_json({"analyze", "loop", "--config", h, "--predictor", "dsp", "--delays", "0", "--format", "json"});
  const auto b = run_json(
      {"analyze", "loop", "--config", h, "--predictor", "dsp", "--delays", "0", "--tm-max", "8", "--format", "json"});
  EXPECT_EQ(a["max_stable_delay_samples"], b["max_stable_delay_samples"]);
  EXPECT_EQ(a["max_stable_delay_samples"].get<int>(), 79);
}
