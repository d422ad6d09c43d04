#pragma once
/// @file exact.hpp
/// Exact arithmetic for the symbolic discretization: rational numbers
/// (boost::multiprecision::cpp_rational), polynomials in one variable with rational coefficients
/// (RPoly, used for polynomials in tau and in s), and polynomials in q = z^-1 whose coefficients are
/// polynomials in tau (QPoly). Everything is exact; conversion to double happens only on evaluation.
#include <boost/multiprecision/cpp_int.hpp>
#include <string>
#include <vector>

#include "wncs/core/poly.hpp"

namespace wncs::discretize {

using Rational = boost::multiprecision::cpp_rational;

/// The exact decimal rational of the shortest decimal that round-trips to v ("4.159" -> 4159/1000),
/// so coefficients written as decimals in a system file are taken as the decimals written.
/// Throws InputError for a non-finite v.
Rational exact_decimal(double v);

/// Parse a decimal literal ("-4.159", "1e-3", "3/4") exactly. Throws InputError if malformed.
Rational parse_rational(const std::string& s);

/// A polynomial with rational coefficients, ascending powers: p(x) = c[0] + c[1] x + ...
/// The zero polynomial has no coefficients (trim() keeps it so).
struct RPoly {
  std::vector<Rational> c;

  RPoly() = default;
  explicit RPoly(std::vector<Rational> coeffs) : c(std::move(coeffs)) { trim(); }
  /// The constant polynomial k.
  static RPoly constant(const Rational& k) { return RPoly(std::vector<Rational>{k}); }
  /// k x^n.
  static RPoly monomial(const Rational& k, int n);
  /// Exact decimal image of a double polynomial (exact_decimal of every coefficient).
  static RPoly from_decimal(const Poly& p);

  int degree() const { return static_cast<int>(c.size()) - 1; }
  bool is_zero() const { return c.empty(); }
  /// c[k], or 0 beyond the degree.
  Rational at(int k) const;
  void trim();

  /// Exact evaluation at a rational point.
  Rational operator()(const Rational& x) const;
  /// Floating evaluation (Horner in double after converting each coefficient).
  double eval(double x) const;
  /// The same polynomial with double coefficients.
  Poly to_double() const;

  friend RPoly operator+(const RPoly& a, const RPoly& b);
  friend RPoly operator-(const RPoly& a, const RPoly& b);
  friend RPoly operator*(const RPoly& a, const RPoly& b);
  friend RPoly operator*(const Rational& k, const RPoly& a);
  friend bool operator==(const RPoly& a, const RPoly& b) { return a.c == b.c; }
};

/// A polynomial in q = z^-1 whose coefficients are polynomials in tau: P(q; tau) = sum_k c[k](tau) q^k.
struct QPoly {
  std::vector<RPoly> c;  ///< c[k] multiplies z^-k

  QPoly() = default;
  explicit QPoly(std::vector<RPoly> coeffs) : c(std::move(coeffs)) { trim(); }
  int degree() const { return static_cast<int>(c.size()) - 1; }
  RPoly at(int k) const;
  void trim();
  /// Largest tau-degree of any coefficient (-1 for zero).
  int tau_degree() const;
  /// Value at z (q = 1/z) and tau, in complex double.
  std::complex<double> eval(std::complex<double> z, double tau) const;
  /// Exact value at q = 1 (the DC point z = 1), a polynomial in tau.
  RPoly at_z_one() const;

  friend QPoly operator+(const QPoly& a, const QPoly& b);
  friend QPoly operator-(const QPoly& a, const QPoly& b);
  friend QPoly operator*(const QPoly& a, const QPoly& b);
  friend QPoly operator*(const RPoly& k, const QPoly& a);
};

/// Rational as text: an integer, a terminating decimal when the denominator is 2^a 5^b ("8.15164"),
/// otherwise "p/q".
std::string to_string(const Rational& r);
/// Polynomial in `var` as text, highest power first ("954 tau^2 + 49 tau + 1"); "0" for zero.
std::string to_string(const RPoly& p, const std::string& var = "tau");
double to_double(const Rational& r);
/// r^k for any integer k (r != 0 when k < 0).
Rational rpow(const Rational& r, int k);

}  // namespace wncs::discretize
