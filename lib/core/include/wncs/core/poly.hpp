#pragma once
/// @file poly.hpp
/// Real polynomials with coefficients in ascending powers: p(x) = c[0] + c[1] x + ... + c[n] x^n.
#include <complex>
#include <initializer_list>
#include <vector>

namespace wncs {

/// A real polynomial, coefficients in ascending powers. The zero polynomial has no coefficients.
struct Poly {
  std::vector<double> c;  ///< c[k] multiplies x^k

  Poly() = default;
  Poly(std::initializer_list<double> coeffs) : c(coeffs) { trim(); }
  explicit Poly(std::vector<double> coeffs) : c(std::move(coeffs)) { trim(); }

  /// Build from coefficients in descending powers (MATLAB / python-control order).
  static Poly from_descending(const std::vector<double>& desc);
  /// Coefficients in descending powers.
  std::vector<double> descending() const;

  /// Degree; -1 for the zero polynomial.
  int degree() const { return static_cast<int>(c.size()) - 1; }
  bool is_zero() const { return c.empty(); }
  double lead() const { return c.empty() ? 0.0 : c.back(); }

  double operator()(double x) const;
  std::complex<double> operator()(std::complex<double> x) const;

  Poly derivative() const;
  /// p(k x): coefficient k scaled by k^j (used for the tau scaling of delay approximants).
  Poly scaled_argument(double k) const;
  /// Roots by the eigenvalues of the companion matrix.
  std::vector<std::complex<double>> roots() const;

  /// Drop trailing zero coefficients (exact zeros only).
  void trim();

  friend Poly operator+(const Poly& a, const Poly& b);
  friend Poly operator-(const Poly& a, const Poly& b);
  friend Poly operator*(const Poly& a, const Poly& b);
  friend Poly operator*(double k, const Poly& a);
  friend bool operator==(const Poly& a, const Poly& b) = default;
};

}  // namespace wncs
