#pragma once
/// @file transfer_function.hpp
/// Continuous-time rational transfer functions G(s) = num(s)/den(s).
#include <complex>

#include "wncs/core/poly.hpp"

namespace wncs {

/// G(s) = num(s) / den(s), polynomials in ascending powers of s.
struct TransferFunction {
  Poly num;
  Poly den;

  std::complex<double> operator()(std::complex<double> s) const { return num(s) / den(s); }
  /// G(0); infinite when den(0) == 0.
  double dc_gain() const { return num(0.0) / den(0.0); }
  bool strictly_proper() const { return num.degree() < den.degree(); }
  bool proper() const { return num.degree() <= den.degree(); }
  std::vector<std::complex<double>> poles() const { return den.roots(); }
  std::vector<std::complex<double>> zeros() const { return num.roots(); }
};

}  // namespace wncs
