#include "wncs/discretize/exact.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <complex>

#include "wncs/core/error.hpp"

namespace wncs::discretize {

namespace mp = boost::multiprecision;

Rational parse_rational(const std::string& s) {
  auto bad = [&] { return InputError(fmt::format("'{}' is not a decimal or p/q number", s)); };
  if (auto slash = s.find('/'); slash != std::string::npos) {
    Rational p = parse_rational(s.substr(0, slash));
    Rational q = parse_rational(s.substr(slash + 1));
    if (q == 0) throw InputError(fmt::format("'{}' has a zero denominator", s));
    return p / q;
  }
  std::size_t i = 0;
  bool neg = false;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) neg = s[i++] == '-';
  mp::cpp_int mant = 0;
  long exp10 = 0;
  int digits = 0;
  for (; i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])); ++i, ++digits) mant = mant * 10 + (s[i] - '0');
  if (i < s.size() && s[i] == '.') {
    ++i;
    for (; i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])); ++i, ++digits) {
      mant = mant * 10 + (s[i] - '0');
      --exp10;
    }
  }
  if (digits == 0) throw bad();
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    bool eneg = false;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) eneg = s[i++] == '-';
    long e = 0;
    int ed = 0;
    for (; i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])); ++i, ++ed) {
      e = e * 10 + (s[i] - '0');
      if (e > 100000) throw bad();
    }
    if (ed == 0) throw bad();
    exp10 += eneg ? -e : e;
  }
  if (i != s.size()) throw bad();
  Rational r(mant);
  if (exp10 > 0) r *= Rational(mp::pow(mp::cpp_int(10), static_cast<unsigned>(exp10)));
  if (exp10 < 0) r /= Rational(mp::pow(mp::cpp_int(10), static_cast<unsigned>(-exp10)));
  return neg ? Rational(-r) : r;
}

Rational exact_decimal(double v) {
  if (!std::isfinite(v)) throw InputError(fmt::format("coefficient must be finite, got {}", v));
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  return parse_rational(std::string(buf, res.ptr));
}

double to_double(const Rational& r) { return r.convert_to<double>(); }

Rational rpow(const Rational& r, int k) {
  Rational acc = 1;
  for (int i = 0; i < (k < 0 ? -k : k); ++i) acc *= r;
  return k < 0 ? Rational(1) / acc : acc;
}

std::string to_string(const Rational& r) {
  mp::cpp_int p = mp::numerator(r), q = mp::denominator(r);
  if (q == 1) return p.str();
  mp::cpp_int d = q;
  int twos = 0, fives = 0;
  while (d % 2 == 0) d /= 2, ++twos;
  while (d % 5 == 0) d /= 5, ++fives;
  const int digits = std::max(twos, fives);
  if (d != 1 || digits > 40) return p.str() + "/" + q.str();
  mp::cpp_int scaled = p * mp::pow(mp::cpp_int(10), static_cast<unsigned>(digits)) / q;  // exact
  const bool neg = scaled < 0;
  std::string s = (neg ? mp::cpp_int(-scaled) : scaled).str();
  if (static_cast<int>(s.size()) <= digits) s.insert(0, static_cast<std::size_t>(digits) + 1 - s.size(), '0');
  s.insert(s.size() - static_cast<std::size_t>(digits), ".");
  return (neg ? "-" : "") + s;
}

// ---- RPoly ----
RPoly RPoly::monomial(const Rational& k, int n) {
  std::vector<Rational> c(static_cast<std::size_t>(n) + 1, Rational(0));
  c.back() = k;
  return RPoly(std::move(c));
}

RPoly RPoly::from_decimal(const Poly& p) {
  std::vector<Rational> c;
  for (double v : p.c) c.push_back(exact_decimal(v));
  return RPoly(std::move(c));
}

Rational RPoly::at(int k) const {
  return (k >= 0 && k < static_cast<int>(c.size())) ? c[static_cast<std::size_t>(k)] : Rational(0);
}

void RPoly::trim() {
  while (!c.empty() && c.back() == 0) c.pop_back();
}

Rational RPoly::operator()(const Rational& x) const {
  Rational acc = 0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) acc = acc * x + *it;
  return acc;
}

double RPoly::eval(double x) const {
  double acc = 0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) acc = acc * x + discretize::to_double(*it);
  return acc;
}

Poly RPoly::to_double() const {
  std::vector<double> d;
  for (const auto& v : c) d.push_back(discretize::to_double(v));
  return Poly(std::move(d));
}

RPoly operator+(const RPoly& a, const RPoly& b) {
  std::vector<Rational> c(std::max(a.c.size(), b.c.size()), Rational(0));
  for (std::size_t i = 0; i < a.c.size(); ++i) c[i] += a.c[i];
  for (std::size_t i = 0; i < b.c.size(); ++i) c[i] += b.c[i];
  return RPoly(std::move(c));
}

RPoly operator-(const RPoly& a, const RPoly& b) { return a + Rational(-1) * b; }

RPoly operator*(const RPoly& a, const RPoly& b) {
  if (a.is_zero() || b.is_zero()) return {};
  std::vector<Rational> c(a.c.size() + b.c.size() - 1, Rational(0));
  for (std::size_t i = 0; i < a.c.size(); ++i)
    for (std::size_t j = 0; j < b.c.size(); ++j) c[i + j] += a.c[i] * b.c[j];
  return RPoly(std::move(c));
}

RPoly operator*(const Rational& k, const RPoly& a) {
  std::vector<Rational> c = a.c;
  for (auto& v : c) v *= k;
  return RPoly(std::move(c));
}

// ---- QPoly ----
RPoly QPoly::at(int k) const {
  return (k >= 0 && k < static_cast<int>(c.size())) ? c[static_cast<std::size_t>(k)] : RPoly{};
}

void QPoly::trim() {
  while (!c.empty() && c.back().is_zero()) c.pop_back();
}

int QPoly::tau_degree() const {
  int d = -1;
  for (const auto& p : c) d = std::max(d, p.degree());
  return d;
}

std::complex<double> QPoly::eval(std::complex<double> z, double tau) const {
  const std::complex<double> q = 1.0 / z;
  std::complex<double> acc = 0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) acc = acc * q + it->eval(tau);
  return acc;
}

RPoly QPoly::at_z_one() const {
  RPoly s;
  for (const auto& p : c) s = s + p;
  return s;
}

QPoly operator+(const QPoly& a, const QPoly& b) {
  std::vector<RPoly> c(std::max(a.c.size(), b.c.size()));
  for (std::size_t i = 0; i < a.c.size(); ++i) c[i] = c[i] + a.c[i];
  for (std::size_t i = 0; i < b.c.size(); ++i) c[i] = c[i] + b.c[i];
  return QPoly(std::move(c));
}

QPoly operator-(const QPoly& a, const QPoly& b) { return a + RPoly::constant(-1) * b; }

QPoly operator*(const QPoly& a, const QPoly& b) {
  if (a.c.empty() || b.c.empty()) return {};
  std::vector<RPoly> c(a.c.size() + b.c.size() - 1);
  for (std::size_t i = 0; i < a.c.size(); ++i)
    for (std::size_t j = 0; j < b.c.size(); ++j) c[i + j] = c[i + j] + a.c[i] * b.c[j];
  return QPoly(std::move(c));
}

QPoly operator*(const RPoly& k, const QPoly& a) {
  std::vector<RPoly> c;
  for (const auto& p : a.c) c.push_back(k * p);
  return QPoly(std::move(c));
}

std::string to_string(const RPoly& p, const std::string& var) {
  if (p.is_zero()) return "0";
  std::string out;
  for (int k = p.degree(); k >= 0; --k) {
    Rational v = p.at(k);
    if (v == 0) continue;
    const bool neg = v < 0;
    Rational a = neg ? Rational(-v) : v;
    std::string mag = (a == 1 && k > 0) ? "" : to_string(a);
    std::string term = mag;
    if (k > 0) term += (mag.empty() ? "" : " ") + var + (k > 1 ? fmt::format("^{}", k) : "");
    if (out.empty())
      out = (neg ? "-" : "") + term;
    else
      out += (neg ? " - " : " + ") + term;
  }
  return out;
}

}  // namespace wncs::discretize
