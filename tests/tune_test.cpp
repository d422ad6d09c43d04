// lib/tune: PI tuning (`wncs design pi`). Every designed figure is checked by another
// computation: the delay margin by the characteristic polynomial's roots (lib/loop's margin.hpp, not the
// state-space eigenvalues the tuner uses), the nominal cost by stepping the linear loop, the cost optimum by
// perturbing the designed gains, the IAE by lib/sim's Monte Carlo of the full loop with the same seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/system.hpp"
#include "wncs/loop/jump.hpp"
#include "wncs/loop/margin.hpp"
#include "wncs/sim/loop.hpp"
#include "wncs/tune/pi.hpp"

namespace {

using namespace wncs;

System paper() { return system_from_config(Config::builtin_default()); }

/// E sum e^2 T of the step r at a constant round trip of 0, by stepping the loop 5000 samples from rest.
double stepped_nominal_cost(const System& s, double r) {
  loop::LoopModel m(s, {});
  const loop::ClosedLoop c = m.closed_loop(0, 0.0, 0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(c.A.rows());
  double J = 0;
  for (int k = 0; k < 5000; ++k) {
    const double e = (c.Ce * x)(0) + r;
    J += e * e * s.T;
    x = c.A * x + c.B * r;
  }
  return J;
}

TEST(TunePi_DelayMargin, LargerMarginThanThePapersGainsConfirmedByTheCharacteristicPolynomial) {
  const System sys = paper();
  tune::TuneOptions o;
  o.objective = tune::Objective::delay_margin;
  o.loop.predictor = loop::Predictor::none;
  o.starts = 2;
  o.max_evals = 30;
  const auto r = tune::tune_pi(sys, o);
  ASSERT_TRUE(r.feasible);
  System d = sys;
  d.pi.kp = r.designed.kp;
  d.pi.ki = r.designed.ki;
  // The margins from the roots of (z - 1) A(z) z^d + (Kp (z - 1) + Ki) B(z) (sampled_loop_margin).
  const auto ref = loop::sampled_loop_margin(sys), des = loop::sampled_loop_margin(d);
  EXPECT_EQ(ref.max_stable_delay_samples, 10);  // analyze tcrit's sampled loop (README)
  EXPECT_EQ(des.max_stable_delay_samples, r.designed.margin_samples);
  EXPECT_GT(des.max_stable_delay_samples, ref.max_stable_delay_samples);
  // The constraint held: nominal cost within 25 % of the paper gains', computed by stepping the loop.
  const double j_ref = stepped_nominal_cost(sys, 100), j_des = stepped_nominal_cost(d, 100);
  EXPECT_NEAR(r.reference.nominal_cost, j_ref, 1e-6 * j_ref);
  EXPECT_NEAR(r.designed.nominal_cost, j_des, 1e-6 * j_des);
  EXPECT_LE(j_des, 1.25 * j_ref * (1 + 1e-9));
  EXPECT_LE(r.designed.kp * 100, sys.pi.drive_max);  // the drive range
}

TEST(TunePi_Cost, DesignedCostIsALocalMinimumAndBeatsThePapersGainsInSimulatedIae) {
  const System sys = paper();
  tune::TuneOptions o;
  o.objective = tune::Objective::cost;
  o.loop.predictor = loop::Predictor::none;
  sim::SimOptions so;
  so.predictor = sim::PredictorKind::none;
  so.network = sim::parse_delay_spec("uniform:0.03:0.13");  // fig10's delays, without predictor
  o.delay = loop::round_trip_distribution(so.network, sys.T);
  o.starts = 2;
  o.max_evals = 40;
  const auto r = tune::tune_pi(sys, o);
  ASSERT_TRUE(r.feasible);
  ASSERT_TRUE(r.designed.ms_stable);
  EXPECT_LT(r.designed.cost, r.reference.cost);
  // A local minimum: 3 % steps in either gain do not lower J (a check independent of NLopt's path).
  for (double fk : {0.97, 1.03})
    for (double fi : {0.97, 1.0, 1.03}) {
      const auto f = tune::evaluate(sys, o, r.designed.kp * fk, r.designed.ki * fi);
      EXPECT_GE(f.cost, r.designed.cost * (1 - 1e-4)) << fk << " " << fi;
    }
  // The full nonlinear loop (clamps, estimator) over 200 runs, the same seeds for both gain pairs.
  so.setpoint = 100;
  auto mc = [&](double kp, double ki) {
    System s = sys;
    s.pi.kp = kp;
    s.pi.ki = ki;
    so.record = false;
    return sim::monte_carlo(sim::make_design(s, so), sim::run_options(so), 200);
  };
  const auto ref = mc(r.reference.kp, r.reference.ki), des = mc(r.designed.kp, r.designed.ki);
  EXPECT_LT(des.iae.median, ref.iae.median) << "designed " << des.iae.median << " paper " << ref.iae.median;
}

TEST(TunePi_MaxOvershoot, TheDesignedGainsMeetTheOvershootRequirementInTheirOwnRuns) {
  // iae with --max-overshoot 5 under fig10's delays without predictor: the paper's gains overshoot ~27 %.
  const System sys = paper();
  sim::SimOptions so;
  so.predictor = sim::PredictorKind::none;
  so.network = sim::parse_delay_spec("uniform:0.03:0.13");
  tune::TuneOptions o;
  o.objective = tune::Objective::iae;
  o.loop.predictor = loop::Predictor::none;
  o.sim = sim::make_design(sys, so);
  o.max_overshoot = 5;
  o.runs = 30;
  o.starts = 2;
  o.max_evals = 30;
  const auto r = tune::tune_pi(sys, o);
  ASSERT_TRUE(r.feasible);
  // The same 30 runs (seed 1) of the full loop, computed here: median overshoot within the requirement.
  auto runs = [&](double kp, double ki) {
    design::Design d = *o.sim;
    d.system.pi.kp = kp;
    d.system.pi.ki = ki;
    sim::RunOptions run;
    run.record = false;
    return sim::monte_carlo(d, run, 30);
  };
  const auto des = runs(r.designed.kp, r.designed.ki), ref = runs(sys.pi.kp, sys.pi.ki);
  EXPECT_LE(des.overshoot_percent.median, 5.0);
  EXPECT_GT(ref.overshoot_percent.median, 5.0);
  EXPECT_NEAR(r.designed.objective, des.iae.median, 1e-9 * des.iae.median);  // the objective is that median
  EXPECT_EQ(des.stable_share, 1.0);
}

TEST(TunePi_Infeasible, NoStabilisingGainInTheBoundsIsReported) {
  const System sys = paper();
  tune::TuneOptions o;
  o.objective = tune::Objective::cost;
  o.loop.predictor = loop::Predictor::none;
  o.delay = loop::round_trip_distribution(sim::parse_delay_spec("uniform:0.9:1.0"), sys.T);
  o.kp_min = 2.0;
  o.kp_max = 2.5;
  o.ki_min = 0.5;
  o.ki_max = 2.0;
  o.starts = 1;
  o.max_evals = 10;
  const auto r = tune::tune_pi(sys, o);
  EXPECT_FALSE(r.feasible);
  EXPECT_FALSE(r.designed.ms_stable);
  o.kp_min = 3;  // above the drive range's Kp <= 255 / 100
  o.kp_max = 4;
  EXPECT_THROW(tune::tune_pi(sys, o), InputError);
}

TEST(TunePi_WriteConfig, ReplacedGainsAreReadBackAndTheRestIsKept) {
  const std::string base(Config::builtin_default_text());
  const std::string text = tune::replace_gains(base, 1.2345678901234567, 0.0987654321, "designed");
  const System s = system_from_config(Config::from_string(text, "tuned.toml"));
  EXPECT_DOUBLE_EQ(s.pi.kp, 1.2345678901234567);
  EXPECT_DOUBLE_EQ(s.pi.ki, 0.0987654321);
  const System p = paper();
  EXPECT_EQ(s.pi.drive_max, p.pi.drive_max);
  EXPECT_EQ(s.T, p.T);
  EXPECT_EQ(s.pi.i_thres, p.pi.i_thres);
  EXPECT_THROW(tune::replace_gains("[plant]\nnum = [1]\n", 1, 1, "x"), InputError);
}

/// The quasi-polynomial of DDE (15) for the first-order plant b / (s + a) (the paper's: a = 3.888, b = 4.159):
/// p(s) = s (s + a) + b (Kp s + Ki) e^{-s tau}, evaluated here directly (not through lib/tds).
struct QuasiPoly {
  double a, b, kp, ki, tau;
  std::complex<double> operator()(std::complex<double> s) const {
    return s * (s + a) + b * (kp * s + ki) * std::exp(-s * tau);
  }
};

/// Zeros of p inside the rectangle [re_lo, re_hi] x [-im_hi, im_hi] by the argument principle: the winding of
/// p along the boundary, sampled finely enough that no step turns the argument by more than pi / 2 (checked).
int zeros_in_rectangle(const QuasiPoly& p, double re_lo, double re_hi, double im_hi) {
  using C = std::complex<double>;
  const C corners[5] = {{re_lo, -im_hi}, {re_hi, -im_hi}, {re_hi, im_hi}, {re_lo, im_hi}, {re_lo, -im_hi}};
  double turn = 0;
  for (int side = 0; side < 4; ++side) {
    const int steps = 200000;
    C prev = p(corners[side]);
    for (int k = 1; k <= steps; ++k) {
      const C s = corners[side] + (corners[side + 1] - corners[side]) * (static_cast<double>(k) / steps);
      const C cur = p(s);
      const double d = std::arg(cur / prev);
      EXPECT_LT(std::abs(d), std::numbers::pi / 2) << "contour too coarse at " << s;
      turn += d;
      prev = cur;
    }
  }
  return static_cast<int>(std::lround(turn / (2 * std::numbers::pi)));
}

TEST(TunePi_Abscissa, MinimumIsTheTripleRootOfTheQuasiPolynomialInClosedForm) {
  // Closed form (derived for this test): a triple root s0 of p (p = p' = p'' = 0) of p(s) = s^2 + a s + (k1 s + k0)
  // e^{-s tau} (k1 = b Kp, k0 = b Ki): with u = (k1 s0 + k0) E, v = k1 E, E = e^{-s0 tau}, the three equations read
  // u = -(s0^2 + a s0), v - tau u = -(2 s0 + a), tau^2 u - 2 tau v = -2, so z = s0 tau solves
  // z^2 + (a tau + 4) z + 2 (a tau + 1) = 0, and k1 = v e^{z}, k0 = u e^{z} - k1 s0. Of the two roots z the one
  // nearer 0 gives positive gains. Coalescing roots are where a spectral abscissa minimum typically lies
  // (Michiels & Niculescu, "Stability and stabilization of time-delay systems", ch. on fixed-order design; the
  // multiplicity-induced dominancy of Boussaada, Niculescu et al.): that it is the rightmost root is checked below
  // by counting zeros right of it.
  System sys = paper();
  sys.pi.i_thres = 1e9;  // the integral clamp's bound Ki >= u_ss / i_thres (0.0546 here) would cut off the minimum
  const double a = sys.plant.tf.den.c[0] / sys.plant.tf.den.c[1], b = sys.plant.tf.num.c[0] / sys.plant.tf.den.c[1];
  const double tau = 0.2;
  const double at = a * tau;
  const double z = (-(at + 4) + std::sqrt(at * at + 8)) / 2, s0 = z / tau;
  const double u = -(s0 * s0 + a * s0), v = tau * u - (2 * s0 + a);
  // lib/tune's DDE takes the PI of eq. (3) as Kp + (Ki / T) / s: the per-sample Ki is k0 T / b.
  const double kp0 = v * std::exp(z) / b, ki0 = (u * std::exp(z) - v * std::exp(z) * s0) / b * sys.T;
  ASSERT_GT(kp0, 0);
  ASSERT_GT(ki0, 0);
  // At the closed-form gains: no zero right of s0 + 0.05 (a large rectangle: for Re s >= c the term s^2 dominates
  // beyond |s| ~ 100), three in a small box around s0.
  const QuasiPoly p0{a, b, kp0, ki0 / sys.T, tau};
  EXPECT_EQ(zeros_in_rectangle(p0, s0 + 0.05, 200, 200), 0);
  EXPECT_EQ(zeros_in_rectangle(p0, s0 - 0.5, s0 + 0.05, 0.5), 3);

  tune::TuneOptions o;
  o.objective = tune::Objective::abscissa;
  o.loop.predictor = loop::Predictor::none;
  o.tau = tau;
  o.starts = 4;
  o.max_evals = 80;
  const auto r = tune::tune_pi(sys, o);
  ASSERT_TRUE(r.feasible);
  ASSERT_TRUE(r.designed.has_abscissa);
  const double alpha = r.designed.abscissa.value;
  // The optimiser reaches the closed-form minimum (-4.6095 for -4.6106, gains within 0.05 %; a triple root: the
  // abscissa grows like the cube root of a gain error, and lib/tds finds a triple root to about 1e-4).
  EXPECT_NEAR(alpha, s0, 0.005 * std::abs(s0)) << r.designed.kp << " " << r.designed.ki;
  EXPECT_GE(alpha, s0 - 1e-3);  // not below the minimum
  EXPECT_NEAR(r.designed.kp, kp0, 0.01 * kp0);
  EXPECT_NEAR(r.designed.ki, ki0, 0.01 * ki0);
  EXPECT_LT(alpha, r.reference.abscissa.value);
  // The designed gains' reported rightmost root, checked by the quasi-polynomial itself: a zero of p (relative to
  // the size of its terms) and no zero to its right.
  const QuasiPoly pd{a, b, r.designed.kp, r.designed.ki / sys.T, tau};
  const auto s = r.designed.abscissa.root;
  EXPECT_LT(std::abs(pd(s)),
            1e-6 * (std::norm(s) + a * std::abs(s) + b * (r.designed.kp * std::abs(s) + r.designed.ki / sys.T)));
  EXPECT_EQ(zeros_in_rectangle(pd, alpha + 0.01, 200, 200), 0);
  // The paper's gains: lib/tds's abscissa at tau = 0.2 agrees with the quasi-polynomial's zero count.
  const QuasiPoly pr{a, b, sys.pi.kp, sys.pi.ki / sys.T, tau};
  EXPECT_EQ(zeros_in_rectangle(pr, r.reference.abscissa.value + 0.01, 200, 200), 0);
  EXPECT_GE(zeros_in_rectangle(pr, r.reference.abscissa.value - 0.01, 200, 200), 1);
}

// What makes the cost point the right way on fig12 (asp, round trip 0.37..0.636 s), measured on three gain pairs
// along a ray from the paper's: the simulated IAE median (200 runs of the full loop, the same seeds) falls as the
// gains shrink; so does J with the jump model's start-up transient (branch jump: no drive until the first
// arrival, t_m on the estimator's ramp from 0), with rho = 0 and with rho = G(0)^2. The stationary model
// (t_m = the last round trip from the first step, startup = false) with rho = 0 ranks them the other way: the
// error-only design without the start-up raised the simulated IAE (docs/design.md).
TEST(TunePi_CostWeight, OnFig12TheStartupCostRanksGainsAsTheSimulatedIaeDoes) {
  const System sys = paper();
  const double g0 = sys.plant.tf.num.c[0] / sys.plant.tf.den.c[0];
  const double rho = g0 * g0;  // the drive deviation priced like the output change it makes in steady state
  const sim::SimOptions so = sim::scenario("fig12", sim::SimOptions{});
  loop::LoopOptions lo;
  lo.predictor = loop::Predictor::asp;
  const auto dist = loop::round_trip_distribution(so.network, sys.T);
  std::vector<double> iae, j0, jrho, jstat;
  for (double f : {1.0, 0.75, 0.5}) {
    System s = sys;
    s.pi.kp *= f;
    s.pi.ki *= f;
    const loop::LoopModel m(s, lo);
    loop::JumpOptions jo;
    jo.setpoint = 100;
    const auto j = loop::analyze_jump(m, dist, jo);
    ASSERT_TRUE(j.ms_stable) << f;
    j0.push_back(j.cost_error);
    jrho.push_back(j.cost_error + rho * j.cost_drive);
    jo.startup = false;
    jstat.push_back(loop::analyze_jump(m, dist, jo).cost_error);
    sim::SimOptions run = so;
    run.record = false;
    iae.push_back(sim::monte_carlo(sim::make_design(s, run), sim::run_options(run), 200).iae.median);
  }
  for (int k = 1; k < 3; ++k) {
    EXPECT_LT(iae[k], iae[k - 1]) << k;    // smaller gains: lower simulated IAE
    EXPECT_LT(j0[k], j0[k - 1]) << k;      // and lower J with the start-up, error only
    EXPECT_LT(jrho[k], jrho[k - 1]) << k;  // and with a drive weight
  }
  EXPECT_GT(jstat[2], jstat[0]);  // the stationary error-only J prefers the paper's gains to the half gains
}

}  // namespace
