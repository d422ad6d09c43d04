// lib/freq step_info: against the MATLAB stepinfo values that python-control's control/tests/timeresp_test.py
// uses (fixtures siso_tf_kpos, siso_tf_kneg, siso_tf_step_matlab, siso_ss_step_matlab; its
// assert_step_info_match allows atol = dt on times, dt its own simulation grid, and rtol 5e-3 on the rest) and
// closed forms. MATLAB's times come from its sampled grid: we sample exactly at 1 ms and interpolate, so
// times differ from MATLAB's by up to about a MATLAB grid step; where they differ the closed form decides. The step
// responses are sampled exactly: the ZOH discretisation is exact for a step input.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "wncs/core/error.hpp"
#include "wncs/core/state_space.hpp"
#include "wncs/discretize/plant.hpp"
#include "wncs/freq/stepinfo.hpp"

using namespace wncs;
using namespace wncs::freq;

namespace {
struct Response {
  std::vector<double> t, y;
};

// Step response of the discrete H (negative powers of z) for a unit step at k = 0.
Response dstep(const discretize::DiscreteTf& g, double dt, int count) {
  Response r;
  for (int n = 0; n < count; ++n) {
    double acc = 0;
    for (std::size_t k = 0; k < g.num.size() && static_cast<int>(k) <= n; ++k) acc += g.num[k];
    for (std::size_t k = 1; k < g.den.size() && static_cast<int>(k) <= n; ++k)
      acc -= g.den[k] * r.y[static_cast<std::size_t>(n) - k];
    r.y.push_back(acc);
    r.t.push_back(n * dt);
  }
  return r;
}
Response step(const TransferFunction& tf, double dt, double tend) {
  auto g = discretize::discretize_plant(Plant{tf, 0.0}, dt, discretize::Method::zoh);
  return dstep(g, dt, static_cast<int>(std::round(tend / dt)) + 1);
}
TransferFunction tf_of(std::vector<double> n, std::vector<double> d) {
  return {Poly::from_descending(n), Poly::from_descending(d)};
}
}  // namespace

TEST(StepInfo_Matlab, siso_tf_kpos_and_kneg) {
  // (-s + 1)/(s^2 + s + 1): RiseTime 1.242, SettlingTime 9.110, SettlingMin 0.90, SettlingMax 1.208,
  // Overshoot 20.840, Undershoot 28.0, Peak 1.208, PeakTime 4.282, SteadyStateValue 1.0. kneg: the negative.
  for (double sign : {1.0, -1.0}) {
    auto r = step(tf_of({-sign, sign}, {1, 1, 1}), 1e-3, 40);
    StepInfoOptions o;
    o.y_final = sign;  // the DC gain (python-control and MATLAB take it from the model)
    auto s = step_info(r.t, r.y, o);
    ASSERT_TRUE(s.rise_time && s.settling_time);
    EXPECT_NEAR(*s.rise_time, 1.242, 0.12);  // MATLAB's grid step here is about 0.1 s
    EXPECT_NEAR(*s.settling_time, 9.110, 0.12);
    EXPECT_NEAR(s.overshoot, 20.840, 5e-3 * 20.840);
    EXPECT_NEAR(s.undershoot, 28.0, 5e-3 * 28.0);
    EXPECT_NEAR(s.peak, 1.208, 5e-3 * 1.208);
    EXPECT_NEAR(s.peak_time, 4.282, 0.12);
    EXPECT_NEAR(sign > 0 ? *s.settling_min : -*s.settling_max, 0.90, 5e-3);
    EXPECT_NEAR(sign > 0 ? *s.settling_max : -*s.settling_min, 1.208, 5e-3);
    // Closed form: the peak is where the impulse response e^{-t/2}(-cos wd t + (1.5/wd) sin wd t) vanishes the
    // second time, wd t = 7 pi/6 (wd = sqrt(3)/2): t = 4.2324, not MATLAB's grid point 4.282.
    EXPECT_NEAR(s.peak_time, 7 * std::numbers::pi / 6 / (std::sqrt(3.0) / 2), 1e-3);
  }
}

TEST(StepInfo_Matlab, siso_tf_step_matlab_online_help) {
  // (s^2 + 5 s + 5)/(s^4 + 1.65 s^3 + 5 s^2 + 6.5 s + 2): RiseTime 3.8456, SettlingTime 27.9762,
  // SettlingMin 2.0689, SettlingMax 2.6873, Overshoot 7.4915, Undershoot 0, Peak 2.6873, PeakTime 8.0530, 2.5.
  auto r = step(tf_of({1, 5, 5}, {1, 1.65, 5, 6.5, 2}), 1e-3, 60);
  StepInfoOptions o;
  o.y_final = 2.5;
  auto s = step_info(r.t, r.y, o);
  ASSERT_TRUE(s.rise_time && s.settling_time);
  EXPECT_NEAR(*s.rise_time, 3.8456, 5e-3);
  // MATLAB's peak 2.6873 lies on its grid, the exact peak 2.68855 between: the overshoot follows the peak.
  EXPECT_NEAR(s.overshoot, 7.4915, 0.06);
  EXPECT_NEAR(s.overshoot, 100 * (s.peak / 2.5 - 1), 1e-12);
  EXPECT_EQ(s.undershoot, 0.0);
  EXPECT_NEAR(s.peak, 2.6873, 5e-3 * 2.6873);
  EXPECT_NEAR(s.peak_time, 8.0530, 0.05);
  EXPECT_NEAR(*s.settling_min, 2.0689, 5e-3 * 2.0689);
  EXPECT_NEAR(*s.settling_max, 2.6873, 5e-3 * 2.6873);
  // MATLAB's SettlingTime 27.9762 misses the response's last excursion out of the 2 % band (|y - 2.5| > 0.05),
  // which the exact 1 ms samples show near 29.3 s; ours is where that excursion ends.
  double worst = 0;
  for (std::size_t k = 0; k < r.t.size(); ++k)
    if (r.t[k] > 27.9762) worst = std::max(worst, std::abs(r.y[k] - 2.5));
  EXPECT_GT(worst, 0.05);
  EXPECT_GT(*s.settling_time, 27.9762);
  EXPECT_NEAR(*s.settling_time, 29.335, 1e-3);
  for (std::size_t k = 0; k < r.t.size(); ++k)
    if (r.t[k] > *s.settling_time) {
      EXPECT_LE(std::abs(r.y[k] - 2.5), 0.05 + 1e-12) << r.t[k];
    }
}

TEST(StepInfo_Matlab, siso_ss_step_matlab_discrete) {
  // Discrete A = [[0.68, -0.34], [0.34, 0.68]], B = [0.18, 0.04], C = [-1.12, -1.10], D = 0.06, dt = 0.2, T = 4.6:
  // RiseTime 0.4, SettlingTime 2.8, Overshoot 24.6476, Undershoot 11.1224, Peak 0.6724, PeakTime 1, -0.5394.
  // The discrete transfer function from the realisation (ss_to_tf works for any matrices: z replaces s).
  auto h = ss_to_tf({{{0.68, -0.34}, {0.34, 0.68}}, {0.18, 0.04}, {-1.12, -1.10}, 0.06});
  discretize::DiscreteTf g{discretize::Method::zoh, 0.2, {}, {}};
  for (auto it = h.num.c.rbegin(); it != h.num.c.rend(); ++it) g.num.push_back(*it);
  for (auto it = h.den.c.rbegin(); it != h.den.c.rend(); ++it) g.den.push_back(*it);
  auto r = dstep(g, 0.2, 24);  // t = 0 .. 4.6
  StepInfoOptions o;
  o.interpolate = false;
  o.y_final = g.dc_gain();
  EXPECT_NEAR(*o.y_final, -0.5394, 1e-4);
  auto s = step_info(r.t, r.y, o);
  ASSERT_TRUE(s.rise_time && s.settling_time);
  EXPECT_NEAR(*s.rise_time, 0.4, 1e-12);
  // python-control's convention (the first sample back inside the band, 3.0) vs MATLAB's 2.8: within the
  // test's atol = dt = 0.2.
  EXPECT_NEAR(*s.settling_time, 2.8, 0.2 + 1e-12);
  EXPECT_NEAR(s.overshoot, 24.6476, 1e-4);
  EXPECT_NEAR(s.undershoot, 11.1224, 1e-4);  // y[0] = D = 0.06 on the other side of y_init = 0
  EXPECT_NEAR(s.peak, 0.6724, 1e-4);
  EXPECT_NEAR(s.peak_time, 1.0, 1e-12);
}

TEST(StepInfo_Closed, FirstAndSecondOrder) {
  // 1/(s + 1): rise ln 9, settling (2 %) ln 50, no overshoot.
  auto r = step(tf_of({1}, {1, 1}), 1e-3, 12);
  StepInfoOptions o1;
  o1.y_final = 1.0;
  auto s = step_info(r.t, r.y, o1);
  EXPECT_NEAR(*s.rise_time, std::log(9.0), 1e-6);
  EXPECT_NEAR(*s.settling_time, std::log(50.0), 1e-6);
  EXPECT_EQ(s.overshoot, 0.0);
  // 5 % band: ln 20.
  StepInfoOptions o5;
  o5.y_final = 1.0;
  o5.settling_band = 0.05;
  EXPECT_NEAR(*step_info(r.t, r.y, o5).settling_time, std::log(20.0), 1e-6);
  // wn^2/(s^2 + 2 zeta wn s + wn^2): overshoot 100 e^{-zeta pi/sqrt(1 - zeta^2)}, peak time pi/(wn sqrt(1 - zeta^2)).
  const double zeta = 0.3, wn = 2.0, wd = wn * std::sqrt(1 - zeta * zeta);
  auto r2 = step(tf_of({wn * wn}, {1, 2 * zeta * wn, wn * wn}), 1e-4, 20);
  StepInfoOptions o;
  o.y_final = 1.0;
  o.target = 1.2;
  auto s2 = step_info(r2.t, r2.y, o);
  EXPECT_NEAR(s2.overshoot, 100 * std::exp(-zeta * std::numbers::pi / std::sqrt(1 - zeta * zeta)), 1e-5);
  EXPECT_NEAR(s2.peak_time, std::numbers::pi / wd, 1e-4);
  EXPECT_NEAR(s2.peak, 1 + s2.overshoot / 100, 1e-12);
  EXPECT_NEAR(*s2.steady_state_error, 0.2, 1e-15);
}

TEST(StepInfo_Edges, NotSettledNotRisenAndBadInput) {
  // A ramp that never settles at its last value's band and never reaches 90 % of a given final value.
  std::vector<double> t{0, 1, 2, 3}, y{0, 0.1, 0.2, 0.3};
  StepInfoOptions o;
  o.y_final = 1.0;
  auto s = step_info(t, y, o);
  EXPECT_FALSE(s.rise_time);
  EXPECT_FALSE(s.settling_time);
  EXPECT_THROW(step_info({0}, {1}), InputError);
  EXPECT_THROW(step_info({0, 1}, {0, 1, 2}), InputError);
  EXPECT_THROW(step_info({0, 0}, {0, 1}), InputError);
  EXPECT_THROW(step_info({0, 1}, {0, 0}), InputError);  // final == initial
  StepInfoOptions bad;
  bad.settling_band = 0;
  EXPECT_THROW(step_info({0, 1}, {0, 1}, bad), InputError);
}
