// lib/loop: the sampled closed loop and its analyses (moved here with margin.* from lib/sim).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <string>

#include "wncs/core/error.hpp"
#include "wncs/core/poly.hpp"
#include "wncs/loop/margin.hpp"
#include "wncs/sim/loop.hpp"

namespace {

using namespace wncs;
using namespace wncs::loop;
using wncs::sim::PredictorKind;
using wncs::sim::SimOptions;

System paper() { return system_from_config(Config::builtin_default()); }

SimOptions constant_delay(double rtt, PredictorKind p, double duration = 20.0) {
  SimOptions o;
  o.predictor = p;
  o.network = sim::parse_delay_spec("constant:" + std::to_string(rtt));
  o.duration = duration;
  o.setpoint = 100.0;
  return o;
}

TEST(SampledLoopMargin_Characteristic, RootsSatisfyTheLoopEquation) {
  // Independent check of the characteristic polynomial: at each root z, 1 + C(z) G(z) z^-d = 0 with
  // G(z) the ZOH of b/(s + a) in closed form and C(z) = Kp + Ki/(z - 1) (eq. (3)).
  System sys = paper();
  const double a = 3.888, k = 4.159, T = sys.T;
  const double p = std::exp(-a * T), g = k / a * (1 - p);
  for (int d : {0, 1, 5, 12}) {
    Poly cp(sampled_loop_characteristic(sys, d));
    for (auto z : cp.roots()) {
      std::complex<double> C = sys.pi.kp + sys.pi.ki / (z - 1.0), G = g / (z - p);
      std::complex<double> r = 1.0 + C * G * std::pow(z, -d);
      EXPECT_LT(std::abs(r), 1e-6) << "d = " << d << " z = " << z;
    }
  }
}

TEST(SampledLoopMargin_Paper, BoundaryIsWhereTheSpectralRadiusCrossesOne) {
  auto m = sampled_loop_margin(paper());
  ASSERT_GE(m.max_stable_delay_samples, 1);
  EXPECT_FALSE(m.limited);
  ASSERT_EQ(m.spectral_radius.size(), static_cast<std::size_t>(m.max_stable_delay_samples) + 2);
  EXPECT_LT(m.spectral_radius[static_cast<std::size_t>(m.max_stable_delay_samples)], 1.0);
  EXPECT_GE(m.spectral_radius.back(), 1.0);
  EXPECT_DOUBLE_EQ(m.tau_crit, m.max_stable_delay_samples * 0.02);
  // Far below the DDE (16) value: eq. (3) sums per sample, so the continuous integral gain is Ki/T.
  double dde_paper = continuous_delay_margin(paper().plant, 1.69, 0.1488);
  EXPECT_NEAR(dde_paper, 0.369, 0.01);  // section 5's t_crit, from the frequency-domain crossing
  double dde_ki_over_t = continuous_delay_margin(paper().plant, 1.69, 0.1488 / 0.02);
  EXPECT_LT(m.tau_crit, dde_paper);
  EXPECT_LT(std::abs(m.tau_crit - dde_ki_over_t), 0.03 + 0.02);  // within a ZOH half-sample + one sample
}

TEST(SampledLoopMargin_Limit, ApproachesTheContinuousMarginWithKiOverTAsTShrinks) {
  // Same continuous PI (kp, ki_c = 7.44/s) sampled ever faster: the sampled critical delay tends to the
  // continuous delay margin (a different algorithm: gain-crossover phase), the gap bounded by a multiple of T.
  System sys = paper();
  const double ki_c = 0.1488 / 0.02;
  double cont = continuous_delay_margin(sys.plant, sys.pi.kp, ki_c);
  for (double T : {0.02, 0.005, 0.0025}) {
    sys.T = T;
    sys.pi.ki = ki_c * T;
    auto m = sampled_loop_margin(sys, 5000);
    double gap = std::abs(m.tau_crit + T / 2 - cont);
    EXPECT_LT(gap, 1.5 * T) << "T = " << T;  // tau_crit is quantised to whole samples
  }
}

TEST(Simulator_ConstantDelay, AgreesWithTheSampledLoopAnalysis) {
  System sys = paper();
  auto m = sampled_loop_margin(sys);
  const int d = m.max_stable_delay_samples;
  // A constant RTT in ((d-1)T, dT] acts as d whole samples (the plant applies drives at its ticks).
  auto stable = sim::simulate(sys, constant_delay((d - 0.5) * sys.T, PredictorKind::none, 30.0));
  auto unstable = sim::simulate(sys, constant_delay((d + 0.5) * sys.T, PredictorKind::none, 30.0));
  EXPECT_TRUE(stable.metrics.stable) << "d = " << d << " p2p " << stable.metrics.tail_peak_to_peak;
  EXPECT_FALSE(unstable.metrics.stable) << "d + 1 = " << d + 1 << " p2p " << unstable.metrics.tail_peak_to_peak;
  EXPECT_TRUE(unstable.metrics.oscillating);
  // The estimator measures ceil(RTT / T) T: the hold at the plant is part of the round trip.
  EXPECT_NEAR(stable.trace.rtt.back(), d * sys.T, 1e-6);
}

TEST(Simulator_Predictor, AspSteadyStateErrorVanishesWithConstantDelayBeyondTheMargin) {
  // Beyond the no-predictor margin, the ASP must still settle on r: its output tends to zero in steady
  // state (otherwise e2 = r - y_d - y would leave an offset y).
  System sys = paper();
  auto m = sampled_loop_margin(sys);
  auto r = sim::simulate(sys, constant_delay((m.max_stable_delay_samples + 4.5) * sys.T, PredictorKind::asp, 30.0));
  EXPECT_TRUE(r.metrics.stable);
  EXPECT_LT(std::abs(r.metrics.steady_state_error), 1.0);
  auto none = sim::simulate(sys, constant_delay((m.max_stable_delay_samples + 4.5) * sys.T, PredictorKind::none, 30.0));
  EXPECT_FALSE(none.metrics.stable);
}

}  // namespace
