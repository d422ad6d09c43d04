// The worst case over every round-trip sequence (lib/loop switched.hpp): certificates re-checked by a different
// factorisation, counterexamples replayed through the loop's own matrices, the pattern search against brute force,
// and a single admissible delay against the constant-delay analysis.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/system.hpp"
#include "wncs/loop/constant.hpp"
#include "wncs/loop/switched.hpp"

namespace {

using namespace wncs;
using namespace wncs::loop;
using MatL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

// The built-in paper system: G = 4.159 / (s + 3.888), T = 0.02 s, Kp = 1.69, Ki = 0.1488.
System switched_paper() { return system_from_config(Config::builtin_default()); }

LoopModel model(Predictor p, const System& sys = switched_paper()) {
  LoopOptions o;
  o.predictor = p;
  return LoopModel(sys, o);
}

/// The loop's own matrix for a step with round trip d after one of dprev, in the full realisation (no reduction).
Eigen::MatrixXd full_step(const LoopModel& m, int d, int dprev, int dmax) {
  const bool pair = m.options().predictor == Predictor::asp || m.options().predictor == Predictor::dsp;
  return m.closed_loop(d, model_delay(m, pair ? dprev : d), dmax).A;
}

double full_rate(const LoopModel& m, const std::vector<int>& d, int dmax) {
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(m.states(dmax), m.states(dmax));
  for (std::size_t i = 0; i < d.size(); ++i) P = full_step(m, d[i], d[(i + d.size() - 1) % d.size()], dmax) * P;
  return std::pow(spectral_radius(P), 1.0 / static_cast<double>(d.size()));
}

/// Independent check of a certificate: a long-double Cholesky (LLT) of every LMI gamma^2 P_from - A^T P_to A and of
/// every P, on the system's own matrices.
void expect_certificate_holds(const SwitchedSystem& s, const Certificate& c) {
  ASSERT_EQ(c.P.size(), c.mode_dependent ? s.ages.size() : 1u);
  const long double g2 = static_cast<long double>(c.gamma) * c.gamma;
  for (const auto& P : c.P) {
    Eigen::LLT<MatL> llt(P.cast<long double>());
    EXPECT_EQ(llt.info(), Eigen::Success);
  }
  for (const auto& e : s.edges) {
    const MatL A = s.A[static_cast<std::size_t>(e.mat)].cast<long double>();
    const MatL Pf = c.P[c.mode_dependent ? static_cast<std::size_t>(e.from) : 0].cast<long double>();
    const MatL Pt = c.P[c.mode_dependent ? static_cast<std::size_t>(e.to) : 0].cast<long double>();
    MatL S = g2 * Pf - A.transpose() * Pt * A;
    S = 0.5L * (S + S.transpose()).eval();
    Eigen::LLT<MatL> llt(S);
    EXPECT_EQ(llt.info(), Eigen::Success) << "edge " << s.ages[e.from] << " -> " << s.ages[e.to];
  }
}

TEST(Switched_SingleDelay, EqualsTheConstantDelayRadiusForEveryPredictor) {
  for (Predictor p : {Predictor::none, Predictor::csp, Predictor::asp, Predictor::dsp}) {
    const LoopModel m = model(p);
    for (int d : {0, 3, 7}) {
      SwitchedOptions o;
      o.dmin = o.dmax = d;
      const SwitchedResult r = analyze_switched(m, o);
      const double rho = analyze_delay(m, d, model_delay(m, d), false).spectral_radius;
      SCOPED_TRACE(::testing::Message() << predictor_name(p) << " d = " << d);
      EXPECT_NEAR(r.jsr_lower, rho, 1e-9 * rho);
      ASSERT_EQ(r.verdict, Verdict::certified);
      EXPECT_GE(r.jsr_upper, rho);
      EXPECT_LT(r.jsr_upper, 1.0);
      const SwitchedSystem s = switched_system(m, d, d, o.switching);
      expect_certificate_holds(s, *r.cert);
    }
  }
}

TEST(Switched_Reduction, PatternProductsHaveTheFullLoopsRadius) {
  // dsp's delay line beyond the longest tap is left out (and the buffer stays): the same radius for any pattern.
  for (Predictor p : {Predictor::none, Predictor::asp, Predictor::dsp}) {
    const LoopModel m = model(p);
    const SwitchedSystem s = switched_system(m, 2, 7, Switching::arbitrary);
    if (p == Predictor::dsp) EXPECT_GT(s.unread_tail, 40);  // the 1 s line: 51 taps, 7 read
    for (const std::vector<int>& d : {std::vector<int>{2, 7}, {7, 7, 3}, {5, 2, 6, 4}, {2, 3, 4, 5, 6, 7}}) {
      const double red = std::pow(spectral_radius(pattern_product(s, d)), 1.0 / static_cast<double>(d.size()));
      EXPECT_NEAR(red, full_rate(m, d, 7), 1e-9) << predictor_name(p);
    }
  }
}

TEST(Switched_Patterns, LowerBoundEqualsBruteForceOverShortPatterns) {
  for (Switching sw : {Switching::newest_wins, Switching::arbitrary}) {
    for (Predictor p : {Predictor::none, Predictor::asp}) {
      const LoopModel m = model(p);
      SwitchedOptions o;
      o.dmin = 8;
      o.dmax = 11;
      o.switching = sw;
      o.max_pattern_length = 4;
      o.structured_patterns = false;
      o.bisection_steps = 0;
      const SwitchedResult r = analyze_switched(m, o);
      ASSERT_EQ(r.pattern_length, 4);
      // Every sequence of length 1..4 over 8..11 that the model admits (cyclically), in the full realisation.
      double best = 0;
      std::vector<int> seq;
      std::function<void(int)> rec = [&](int len) {
        if (static_cast<int>(seq.size()) == len) {
          for (std::size_t i = 0; i < seq.size(); ++i)
            if (sw == Switching::newest_wins && seq[i] > seq[(i + seq.size() - 1) % seq.size()] + 1) return;
          best = std::max(best, full_rate(m, seq, 11));
          return;
        }
        for (int d = 8; d <= 11; ++d) {
          seq.push_back(d);
          rec(len);
          seq.pop_back();
        }
      };
      for (int len = 1; len <= 4; ++len) rec(len);
      EXPECT_NEAR(r.jsr_lower, best, 1e-9) << switching_name(sw) << " " << predictor_name(p);
      // The reported pattern replays to the reported bound through the full loop's matrices.
      EXPECT_NEAR(full_rate(m, r.worst.d, 11), r.jsr_lower, 1e-9);
    }
  }
}

TEST(Switched_Fig10, NoPredictorIsCertifiedUnderBothModels) {
  const LoopModel m = model(Predictor::none);
  for (Switching sw : {Switching::newest_wins, Switching::arbitrary}) {
    SwitchedOptions o;
    o.dmin = 2;
    o.dmax = 7;  // RTT 0.03..0.13 s at T = 0.02
    o.switching = sw;
    o.max_products = 20000;  // (a shorter search: the test's time)
    const SwitchedResult r = analyze_switched(m, o);
    ASSERT_EQ(r.verdict, Verdict::certified) << r.method;
    EXPECT_LE(r.jsr_lower, r.jsr_upper);
    EXPECT_LT(r.jsr_upper, 1.0);
    // Every constant delay of the range is a pattern: the lower bound is at least their largest radius.
    double worst_constant = 0;
    for (int d = 2; d <= 7; ++d)
      worst_constant = std::max(worst_constant, analyze_delay(m, d, 0.0, false).spectral_radius);
    EXPECT_GE(r.jsr_lower, worst_constant - 1e-12);
    expect_certificate_holds(switched_system(m, 2, 7, sw), *r.cert);
  }
}

TEST(Switched_Counterexample, AnUnstableConstantDelayInTheRangeIsFoundAndReplays) {
  // No predictor: 11 samples is the first unstable constant round trip.
  const LoopModel m = model(Predictor::none);
  SwitchedOptions o;
  o.dmin = 8;
  o.dmax = 12;
  o.max_products = 20000;
  o.bisection_steps = 1;
  const SwitchedResult r = analyze_switched(m, o);
  ASSERT_EQ(r.verdict, Verdict::not_stable);
  EXPECT_GT(r.jsr_lower, analyze_delay(m, 12, 0.0, false).spectral_radius - 1e-12);
  const SwitchedSystem s = switched_system(m, 8, 12, o.switching);
  EXPECT_NEAR(std::pow(spectral_radius(pattern_product(s, r.worst.d)), 1.0 / r.worst.d.size()), r.jsr_lower, 1e-12);
  EXPECT_NEAR(full_rate(m, r.worst.d, 12), r.jsr_lower, 1e-9);
  EXPECT_GE(r.jsr_upper, r.jsr_lower);
}

TEST(Switched_Refusal, AboveTheStateBoundIsOneClearError) {
  const LoopModel m = model(Predictor::none);
  SwitchedOptions o;
  o.dmin = 0;
  o.dmax = 300;
  try {
    analyze_switched(m, o);
    FAIL() << "expected a refusal";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the bound is 200 states"), std::string::npos) << e.what();
  }
  EXPECT_THROW(switched_system(m, 5, 4, Switching::arbitrary), InputError);
  EXPECT_THROW(switching_from_name("sometimes"), InputError);
}

TEST(Switched_Verify, APerturbedCertificateIsRejectedOrItsGammaGrows) {
  const LoopModel m = model(Predictor::none);
  SwitchedOptions o;
  o.dmin = 2;
  o.dmax = 7;
  o.max_products = 5000;
  o.bisection_steps = 0;
  const SwitchedResult r = analyze_switched(m, o);
  ASSERT_TRUE(r.cert);
  const SwitchedSystem s = switched_system(m, 2, 7, o.switching);
  // A P that is not positive definite is no certificate.
  std::vector<Eigen::MatrixXd> bad = r.cert->P;
  bad[0] = -bad[0];
  EXPECT_FALSE(verify_certificate(s, bad, r.cert->mode_dependent));
  // The identity is a valid (weak) quadratic function: its gamma is the largest induced 2-norm.
  std::vector<Eigen::MatrixXd> id(r.cert->P.size(), Eigen::MatrixXd::Identity(s.states, s.states));
  const auto c = verify_certificate(s, id, r.cert->mode_dependent);
  ASSERT_TRUE(c);
  double norm = 0;
  for (const auto& e : s.edges)
    norm = std::max(norm, Eigen::JacobiSVD<Eigen::MatrixXd>(s.A[e.mat]).singularValues()(0));
  EXPECT_NEAR(c->gamma, norm, 1e-6 * norm);
  EXPECT_GE(c->gamma, norm);
}

}  // namespace
