// lib/loop's constant-delay analysis at t_m = 0: the ASP's DFR filter at t_m = 0 has a zero
// numerator (G_sp = (1 - G_dm) G_hat = 0) and the denominator (1 + z^-1)^2 (1 - 0.922 z^-1); the runtime's
// recursion (controller.c predictor_step: y = -sum a_j y_past, every b_j = 0) starts from reset_filter's zeros
// and has no input, so those poles are never the loop's. The analysis leaves them out (ClosedLoop::at_rest).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>

#include "wncs/approx/series.hpp"
#include "wncs/core/config.hpp"
#include "wncs/core/poly.hpp"
#include "wncs/core/system.hpp"
#include "wncs/discretize/predictor.hpp"
#include "wncs/loop/closed_loop.hpp"
#include "wncs/loop/constant.hpp"
#include "wncs/loop/margin.hpp"
#include "wncs/sim/loop.hpp"

namespace {

using namespace wncs;
using namespace wncs::loop;

System with_gains(double kp, double ki) {
  System s = system_from_config(Config::builtin_default());
  s.pi.kp = kp;
  s.pi.ki = ki;
  return s;
}

LoopModel asp(const System& s) {
  LoopOptions o;
  o.predictor = Predictor::asp;
  return LoopModel(s, o);
}

TEST(ConstantDelay_DfrAtZero, FilterPolesStartAtRestAndTheLoopIsTheOneWithoutPredictor) {
  // The paper's gains and the fig12 cost design's (docs/design.md), which the report called unstable at 0.
  for (auto [kp, ki] : {std::pair{1.69, 0.1488}, std::pair{0.750666, 0.0545414}}) {
    const System s = with_gains(kp, ki);
    const LoopModel m = asp(s);
    // At t_m = 0 G_sp = 0, so the loop is the one without predictor (plus the filter's input history, pole 0):
    // its spectral radius from another realisation (lib/loop without predictor).
    const DelayPoint p = analyze_delay(m, 0, 0.0);
    const double none = analyze_delay(LoopModel(s, {}), 0, 0.0).spectral_radius;
    EXPECT_NEAR(p.spectral_radius, none, 1e-9) << kp;
    EXPECT_TRUE(p.stable) << kp;
    // The poles left out are the roots of the filter's denominator at t_m = 0, from lib/discretize directly.
    const auto f = discretize::predictor_filter(approx::series_by_name("dfr"), s.plant, s.T);
    const auto c = discretize::evaluate(f, 0.0);
    for (double b : c.num) EXPECT_EQ(b, 0.0);
    std::vector<double> z_asc(c.den.rbegin(), c.den.rend());  // 1 + a1 q + a2 q^2 + a3 q^3, q = 1/z
    const auto roots = Poly(z_asc).roots();
    ASSERT_EQ(p.at_rest, static_cast<int>(roots.size()));
    for (auto r : roots) {
      double best = 1e9;
      for (auto it = p.poles.end() - p.at_rest; it != p.poles.end(); ++it) best = std::min(best, std::abs(*it - r));
      EXPECT_LT(best, 1e-6) << "denominator root " << r;
    }
    EXPECT_EQ(std::count_if(p.poles.end() - p.at_rest, p.poles.end(),
                            [](std::complex<double> z) { return std::abs(z + 1.0) < 1e-6; }),
              2);  // the double z = -1 (|z| = 1: the old "spectral radius 1" at d = 0)
    // The margin row: stable from 0 up to the first instability (before: "unstable at 0" for the design).
    EXPECT_GE(first_instability(m, 0.0, 60).max_stable_delay_samples, 0) << kp;
    // At t_m > 0 the numerator is not zero: nothing is left out.
    EXPECT_EQ(analyze_delay(m, 1, s.T).at_rest, 0);
  }
}

TEST(ConstantDelay_DfrAtZero, TheRestStatesStayZeroInTheStepResponseAndTheRuntimeSettles) {
  const System s = with_gains(0.750666, 0.0545414);
  const ClosedLoop cl = asp(s).closed_loop(0, 0.0);
  ASSERT_EQ(cl.at_rest.size(), 3u);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(cl.A.rows());
  for (int k = 0; k < 2000; ++k) {
    x = cl.A * x + cl.B * 100.0;
    for (long i : cl.at_rest) ASSERT_EQ(x(i), 0.0) << "step " << k;
  }
  EXPECT_NEAR((cl.Ce * x)(0) + 100.0, 0.0, 1e-6);  // e -> 0: the loop settles
  // The runtime (lib/sim: the C controller with its predictor_step, t_m from the estimator) at a constant
  // round trip of 0: its step settles too, as the moving part's spectral radius < 1 says.
  sim::SimOptions o = sim::scenario("fig12");
  o.network = sim::parse_delay_spec("constant:0");
  o.duration = 20;
  const auto res = sim::simulate(sim::make_design(s, o), sim::run_options(o));
  ASSERT_FALSE(res.trace.y.empty());
  double tail = 0;
  for (std::size_t k = res.trace.y.size() * 3 / 4; k < res.trace.y.size(); ++k)
    tail = std::max(tail, std::abs(res.trace.y[k] - o.setpoint));
  EXPECT_LT(tail, 0.01 * o.setpoint);
}

}  // namespace
