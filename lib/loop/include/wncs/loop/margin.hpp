#pragma once
/// @file margin.hpp
/// The critical delay of the loop as actually implemented: the sampled loop of the plant's zero-order
/// hold G(z) and the position-form PI of eq. (3), u(n) = Kp e(n) + Ki sum_{i<n} e(i), with a delay of d
/// whole samples. Beside it, the continuous delay margin of G(s) with a continuous PI, for the comparison
/// with the DDE (16) of section 5 (which takes Ki = 0.1488 as a continuous gain; eq. (3)'s per-sample
/// sum corresponds to a continuous Ki / T).
#include <vector>

#include "wncs/core/system.hpp"

namespace wncs::loop {

/// Result of sampled_loop_margin.
struct SampledLoopMargin {
  /// Largest d such that the loop is stable for every delay 0..d samples; -1 if unstable without delay.
  int max_stable_delay_samples = -1;
  /// = max_stable_delay_samples * T [s]: a constant round-trip delay td > 0 (not a multiple of T) is
  /// stable in the networked loop iff ceil(td / T) <= max_stable_delay_samples.
  double tau_crit = 0.0;
  /// Evidence: spectral radius (largest |root| in z) of the characteristic polynomial for d = 0..d_max+1.
  std::vector<double> spectral_radius;
  bool limited = false;  ///< true if still stable at the search limit (max_delay_samples)
};

/// Characteristic polynomial in z (ascending coefficients) of the sampled loop with delay d >= 0:
/// (z - 1) A(z) z^d + (Kp (z - 1) + Ki) B(z) = 0 with G(z) = B(z)/A(z) the ZOH plant at T.
std::vector<double> sampled_loop_characteristic(const System& sys, int d);

/// Search d = 0, 1, ... up to max_delay_samples (>= 0). Throws InputError for a plant whose dead time
/// is not a multiple of T (ZOH needs it).
SampledLoopMargin sampled_loop_margin(const System& sys, int max_delay_samples = 2000);

/// Continuous delay margin [s] of L(s) = (kp + ki/s) G(s): min over gain crossovers w of
/// (pi + arg L(jw)) / w, found on a log grid in [1e-4, 1e4] rad/s with bisection. +inf without crossover.
double continuous_delay_margin(const Plant& plant, double kp, double ki);

}  // namespace wncs::loop
