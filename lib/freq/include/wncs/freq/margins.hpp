#pragma once
/// @file margins.hpp
/// Stability margins of a loop transfer function L (negative unit feedback), continuous L(jw) or sampled
/// L(e^{jwT}), as MATLAB's allmargin and python-control's stability_margins define them:
/// - phase crossover w_pc: arg L = -180 deg (L on the negative real axis); gain margin there 1/|L|;
/// - gain crossover w_gc: |L| = 1; phase margin there 180 + arg L, in (-180, 180] deg;
/// - delay margin at w_gc: the smallest extra delay tau >= 0 that puts L e^{-jw tau} on -1:
///   ((180 + arg L) mod 360 deg in rad) / w_gc [s].
/// The summary picks python-control's choice: the smallest gain margin, the phase margin of smallest
/// magnitude, the smallest delay margin, each with its frequency. Frequencies in rad/s (for a sampled loop
/// w = theta / T, up to Nyquist pi/T; a phase crossover exactly at Nyquist counts when L(-1) < 0).
/// The margins are those of the loop as given: they mean robustness only if the closed loop is stable.
#include <complex>
#include <functional>
#include <optional>
#include <vector>

#include "wncs/core/transfer_function.hpp"
#include "wncs/discretize/plant.hpp"

namespace wncs::freq {

using cplx = std::complex<double>;

/// One crossing: frequency [rad/s] and the margin measured there.
struct Crossing {
  double w = 0.0;
  double margin = 0.0;  ///< gain margin (ratio), phase margin [deg] or delay margin [s]
};

struct Margins {
  std::optional<Crossing> gain;   ///< smallest gain margin (ratio) at its phase crossover; nullopt: none (infinite)
  std::optional<Crossing> phase;  ///< phase margin [deg] of smallest magnitude at its gain crossover; nullopt: none
  std::optional<Crossing> delay;  ///< smallest delay margin [s] at its gain crossover; nullopt: none (infinite)
  std::vector<Crossing> all_gain, all_phase, all_delay;  ///< every crossing, by frequency (allmargin)
  double w_min = 0.0, w_max = 0.0;                       ///< the frequency range searched [rad/s]
};

/// Margins of a continuous loop L(jw) = num(jw)/den(jw) e^{-jw dead_time}. The search range is
/// [1e-3, 1e3] times the smallest/largest nonzero root magnitude of num and den (at least [1e-3, 1e3]
/// rad/s), widened until |L| < 1e-3 at the top; crossings are bracketed on a grid of 400 points per
/// decade (finer where the dead time turns the phase faster than 0.2 rad per point) and refined by
/// bisection to 1e-13 relative. Throws InputError for a zero or improper L or a negative dead time.
Margins continuous_margins(const TransferFunction& L, double dead_time = 0.0);

/// Margins of a sampled loop L(z) (negative powers of z, den[0] != 0, T > 0) on w in (0, pi/T].
Margins sampled_margins(const discretize::DiscreteTf& L);

/// The paper's loop without predictor: the continuous PI Kp + Ki/s (eq. (15)) times G(s) (dead time kept).
TransferFunction pi_loop(const TransferFunction& plant, double kp, double ki);

/// The sampled loop of eq. (3): C(z) = Kp + Ki z^-1/(1 - z^-1) = Kp + Ki/(z - 1) times the ZOH G(z) at T
/// (the position-form PI sums Ki e(i) once per sample, i < n: the lib/loop/margin.hpp model).
discretize::DiscreteTf sampled_pi_loop(const discretize::DiscreteTf& g_zoh, double kp, double ki);

/// Bode data of a response: magnitude [dB] and unwrapped phase [deg] at the given frequencies [rad/s].
struct Bode {
  std::vector<double> w, mag_db, phase_deg;
};
Bode bode(const std::function<cplx(double)>& response, const std::vector<double>& w);
/// n log-spaced frequencies from lo to hi (inclusive), n >= 2.
std::vector<double> logspace(double lo, double hi, int n);

/// L(jw) e^{-jw dead_time} and L(e^{jwT}) as functions of w, for bode().
std::function<cplx(double)> continuous_response(const TransferFunction& L, double dead_time = 0.0);
std::function<cplx(double)> sampled_response(const discretize::DiscreteTf& L);

}  // namespace wncs::freq
