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

/// Discretization methods, with the field's spellings (DESIGN.md example 3).
enum class Method {
  zoh,            ///< zero-order hold: G(z) = (1 - z^-1) Z{G(s)/s}; numeric (matrix exponential)
  tustin,         ///< bilinear: s = (2/T) (1 - z^-1)/(1 + z^-1)
  euler,          ///< forward Euler: s = (z - 1)/T = (1 - z^-1)/(T z^-1)
  backward_diff,  ///< backward Euler: s = (1 - z^-1)/T
};

/// "zoh", "tustin" (alias "bilinear"), "euler" (alias "forward_euler"), "backward_diff" (alias
/// "backward_euler"). Throws InputError naming `what` and the known names.
Method method_from_name(std::string_view name, std::string_view what = "method");
std::string method_name(Method m);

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

/// The plant G(s) e^{-theta s} discretized at T > 0 by method m. The plant's dead time theta must be an
/// integer multiple of T (it becomes z^-theta/T). Tustin/Euler/backward are computed exactly from the
/// decimal coefficients and converted; ZOH from the matrix exponential of a state-space realisation.
/// Throws InputError for T <= 0, an improper plant, a dead time not a multiple of T, or a plant whose
/// discretization is not causal (Tustin with a pole at s = 2/T, backward with a pole at s = 1/T).
DiscreteTf discretize_plant(const Plant& plant, double T, Method m);

/// The same as an exact rational function of q (tau-free). For zoh the numeric coefficients are taken
/// as their shortest round-trip decimals (17 significant digits), the only inexact step.
QRational exact_plant(const Plant& plant, double T, Method m);

/// A discrete plant given directly in positive powers of z (descending, as printed in the paper:
/// 0.0831/(z - 0.92) is num {0.0831}, den {1, -0.92}), taken as exact decimals.
QRational exact_discrete_tf(const std::vector<double>& num_desc_z, const std::vector<double>& den_desc_z);

}  // namespace wncs::discretize
