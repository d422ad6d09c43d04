#pragma once
/// @file ise.hpp
/// Exact error figures of a rational delay approximant (paper section 4.1.1, Table 3):
/// poles and zeros, stability, DC gain, phase error over frequency, and the integral squared error
///   ISE = integral_0^h (y(t) - H(t - tau))^2 dt,  h = inf or a finite horizon,
/// of the unit-step response y of G_dm(s) = num(s tau)/den(s tau) against the exact delayed step,
/// computed in closed form from a state-space realisation (no sampling):
///  - over [0, min(tau, h)] the integral of y^2 is a Van Loan block matrix exponential;
///  - for t > tau the error C e^{A (t - tau)} (x(tau) - x_ss) is a Lyapunov quadratic form
///    (A^T P + P A + C^T C = 0), or a second Van Loan exponential over [tau, h] for a finite horizon.
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "wncs/approx/series.hpp"
#include "wncs/core/transfer_function.hpp"

namespace wncs::approx {

/// Stability of an approximant's poles (roots of den(x), x = s tau).
enum class Stability {
  stable,    ///< every pole has Re < 0: the step error decays, the infinite-horizon ISE exists
  marginal,  ///< poles on the imaginary axis, none in the right half-plane (Marshall): ISE grows with h
  unstable   ///< a pole with Re > 0
};
const char* to_string(Stability s);

/// A state-space realisation x' = A x + B u, y = C x + D u (controllable canonical form).
/// Stored dense, row-major; n = states.
struct StateSpace {
  int n = 0;
  std::vector<double> A;  ///< n x n, row-major
  std::vector<double> B;  ///< n
  std::vector<double> C;  ///< n
  double D = 0.0;
};

/// Realise a proper rational G(s) = num(s)/den(s) (deg num <= deg den, den != 0).
/// Throws InputError for an improper or zero-denominator function.
StateSpace realise(const TransferFunction& g);

/// Realise G_dm(s) = num(s tau)/den(s tau) for tau > 0 without forming tau^k coefficients:
/// the tau = 1 realisation (A1, B1, C1, D1) gives A = A1/tau, B = B1/tau (exact time scaling).
StateSpace realise(const Approximant& a, double tau);

/// Options of the exact ISE. Defaults: infinite horizon; a marginally stable series then gets its
/// finite-horizon value at fallback_horizon = 20 s (about the horizon that reproduces the paper's
/// Marshall figures, whose error oscillates with mean square 2 forever).
struct IseOptions {
  std::optional<double> horizon;   ///< h [s] > 0; nullopt = infinity
  double fallback_horizon = 20.0;  ///< h [s] > 0 used when the infinite-horizon ISE does not exist
};

/// The exact ISE with its evidence.
struct IseResult {
  std::optional<double> value;         ///< ISE over the requested horizon; nullopt when it does not exist
  double horizon = 0.0;                ///< the horizon of `value` [s] (inf for the infinite horizon)
  std::string reason;                  ///< why value is nullopt ("" when it exists)
  std::optional<double> finite_value;  ///< when value is nullopt: the ISE over fallback_horizon
  double finite_horizon = 0.0;         ///< the horizon of finite_value [s]
  double head = 0.0;                   ///< integral over [0, min(tau, h)] of y^2 (the part before the delay ends)
  double lyapunov_residual = 0.0;      ///< ||A^T P + P A + C^T C||_F / ||C^T C||_F of the tail solve (0 if unused)
  Stability stability = Stability::stable;
};

/// Exact ISE of the unit-step response of the approximant at delay tau >= 0 (tau = 0: the
/// approximant is exact, ISE = 0). Throws InputError for tau < 0, non-finite tau or a bad horizon.
IseResult ise(const Approximant& a, double tau, const IseOptions& opt = {});

/// Exact ISE of the unit-step response of any proper rational G(s) against H(t - tau).
/// Used by the tests with coefficients formed directly in s (an independent route to the same number).
IseResult ise(const TransferFunction& g, double tau, const IseOptions& opt = {});

/// Poles, zeros, stability and DC gain of an approximant, in x = s tau (divide by tau for s).
struct Analysis {
  std::vector<std::complex<double>> poles;  ///< roots of den(x)
  std::vector<std::complex<double>> zeros;  ///< roots of num(x)
  Stability stability = Stability::stable;
  double dc_gain = 1.0;   ///< num(0)/den(0)
  bool all_pass = false;  ///< num(x) == den(-x): |G(j w)| == 1 at every frequency
};
Analysis analyse(const Approximant& a);

/// Stability of a polynomial's roots with a relative tolerance for "on the imaginary axis".
Stability classify(const std::vector<std::complex<double>>& poles);

/// Phase error of the approximant against the exact delay at normalised frequencies w tau >= 0:
/// arg G_dm(j w) - (-w tau) [rad], continuous in w (unwrapped from w = 0; a pole or zero on the
/// imaginary axis gives a jump of pi there), plus the gain |G_dm(j w)| (1 for the exact delay).
struct FrequencyError {
  std::vector<double> wtau;       ///< the grid, w tau
  std::vector<double> phase_err;  ///< [rad]
  std::vector<double> gain;       ///< |G_dm(j w)|
};
FrequencyError frequency_error(const Approximant& a, const std::vector<double>& wtau);

/// Phase bandwidth: the smallest w tau in (0, 50] at which |phase error| (frequency_error) reaches
/// tol_rad > 0 (e.g. 5 degrees), located to 1e-12 by bisection after a scan in steps of 0.01; nullopt if
/// the error stays below tol_rad up to w tau = 50.
std::optional<double> phase_bandwidth(const Approximant& a, double tol_rad);

/// The unit-step response y(t) of G_dm at delay tau > 0, exact (matrix exponential), at times t >= 0.
std::vector<double> step_response(const Approximant& a, double tau, const std::vector<double>& t);

}  // namespace wncs::approx
