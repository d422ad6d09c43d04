#pragma once
/// @file plant.hpp
/// Discretization of continuous transfer functions at sample time T (paper eq. (1) -> eq. (2)):
/// the exact substitutions for s (Tustin, forward and backward Euler) on polynomials whose coefficients
/// are polynomials in tau, and the numeric zero-order hold of a plant.
#include <string>
#include <string_view>
#include <vector>

#include "wncs/core/system.hpp"
#include "wncs/discretize/exact.hpp"

namespace wncs::discretize {

/// Discretization methods, with the field's spellings.
/// Names and conventions of python-control's c2d and scipy's cont2discrete (docs/discretization.md).
enum class Method {
  zoh,            ///< zero-order hold: G(z) = (1 - z^-1) Z{G(s)/s}; numeric (matrix exponential)
  tustin,         ///< bilinear: s = (2/T) (1 - z^-1)/(1 + z^-1); with prewarp w: s = (w/tan(wT/2)) (..)
  euler,          ///< forward Euler: s = (z - 1)/T = (1 - z^-1)/(T z^-1)
  backward_diff,  ///< backward Euler: s = (1 - z^-1)/T
  foh,            ///< first-order (triangle, non-causal) hold: G(z) = (z - 1)^2/(T z) Z{G(s)/s^2}; numeric
  impulse,        ///< impulse invariance scaled by T (MATLAB, scipy): G(z) = T sum_k g(kT) z^-k; numeric
  matched,        ///< pole-zero matching: s-plane roots r -> e^{rT}, DC (or low-frequency) gain kept; numeric
  gbt,  ///< generalized bilinear: s = (z - 1)/(T (alpha z + 1 - alpha)); alpha 0, 1/2, 1 = euler, tustin, backward
};

/// "zoh", "foh", "tustin" (alias "bilinear"), "euler" (aliases "forward_euler", "forward_diff"),
/// "backward_diff" (alias "backward_euler"), "impulse", "matched", "gbt". Throws InputError naming
/// `what` and the known names.
Method method_from_name(std::string_view name, std::string_view what = "method");
std::string method_name(Method m);

/// Parameters of the methods that take one (python-control's c2d prewarp_frequency and alpha).
struct C2dOptions {
  double prewarp = 0.0;  ///< tustin: match the response at this frequency [rad/s], 0 < w < pi/T; 0: none
  double alpha = 0.5;    ///< gbt: in [0, 1]
};

/// A rational function of q = z^-1 with tau-polynomial coefficients: num(q; tau)/den(q; tau).
struct QRational {
  QPoly num, den;
  /// Value at complex z and delay tau (double).
  std::complex<double> eval(std::complex<double> z, double tau) const { return num.eval(z, tau) / den.eval(z, tau); }
};

/// Substitute s in num(s)/den(s) (coefficient k of s^k is a polynomial in tau) by the rule of method m
/// at sample time T > 0, clearing the denominators (1 + q)^n, q^n of the substitution with
/// n = max(deg num, deg den). Exact. m must be tustin, euler or backward_diff (throws InputError for zoh).
QRational substitute(const std::vector<RPoly>& num_s, const std::vector<RPoly>& den_s, Method m, const Rational& T);

/// A discrete transfer function in negative powers of z: H(z) = sum num[k] z^-k / sum den[k] z^-k,
/// den[0] == 1 (the JSON convention of `wncs discretize plant`).
struct DiscreteTf {
  Method method = Method::euler;
  double T = 0.0;
  std::vector<double> num, den;
  /// H(z) in complex double.
  std::complex<double> operator()(std::complex<double> z) const;
  /// Poles (roots in z of the denominator written in positive powers).
  std::vector<std::complex<double>> poles() const;
  /// H(1); infinite when the denominator vanishes at z = 1.
  double dc_gain() const;
};

/// The plant G(s) e^{-theta s} (proper: a biproper plant has a direct feed-through) discretized at T > 0
/// by method m. A dead time theta = d T becomes z^-d; with zoh any theta >= 0 is exact: theta = d T + delta,
/// 0 < delta < T, by the modified z-transform (the input held over the sample is split at T - delta: one
/// more numerator term and one more pole at z = 0). Tustin/Euler/backward/gbt are computed exactly from
/// the decimal coefficients (and the prewarp constant's decimal) and converted; zoh, foh, impulse from the
/// matrix exponential of a state-space realisation; matched from the roots.
/// Throws InputError for T <= 0, an improper plant, a dead time not a multiple of T (other than zoh), a
/// bad option (prewarp outside (0, pi/T), alpha outside [0, 1]), impulse of a biproper plant (its D
/// delta(t) has no sampled image), or a plant whose discretization is not causal (Tustin with a pole at
/// s = 2/T, backward with a pole at s = 1/T).
DiscreteTf discretize_plant(const Plant& plant, double T, Method m, const C2dOptions& opt = {});

/// The same as an exact rational function of q (tau-free). For the numeric methods (zoh, foh, impulse,
/// matched) the coefficients are taken as their shortest round-trip decimals (17 significant digits),
/// the only inexact step.
QRational exact_plant(const Plant& plant, double T, Method m, const C2dOptions& opt = {});

/// A discrete plant given directly in positive powers of z (descending, as printed in the paper:
/// 0.0831/(z - 0.92) is num {0.0831}, den {1, -0.92}), taken as exact decimals.
QRational exact_discrete_tf(const std::vector<double>& num_desc_z, const std::vector<double>& den_desc_z);

}  // namespace wncs::discretize
