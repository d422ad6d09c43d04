#include "wncs/discretize/predictor.hpp"

#include <fmt/format.h>

#include <cmath>
#include <regex>

#include "wncs/core/error.hpp"

namespace wncs::discretize {

namespace {

// Pade (m, n) of e^{-x} in exact rationals:
// num_k = (m+n-k)! m! / ((m+n)! k! (m-k)!) (-1)^k, den_k the same with n in place of m and no sign.
RPoly pade_exact(int m, int n, bool numerator) {
  const int deg = numerator ? m : n;
  std::vector<Rational> c;
  Rational v = 1;
  for (int k = 0; k <= deg; ++k) {
    Rational term = v;
    if (numerator && k % 2) term = -term;
    c.push_back(term);
    if (k < deg) v *= Rational(deg - k, (m + n - k) * (k + 1));
  }
  return RPoly(std::move(c));
}

bool pade_order(const approx::Approximant& a, int& m, int& n) {
  if (a.id != approx::SeriesId::pade_mn) return false;
  static const std::regex re(R"(pade[(:]\s*(\d+)\s*[,:]\s*(\d+)\s*\)?)");
  std::smatch mt;
  if (!std::regex_match(a.name, mt, re)) return false;
  m = std::stoi(mt[1]);
  n = std::stoi(mt[2]);
  return true;
}

// Divide num and den by the lowest nonzero tau-coefficient of den's z^0 coefficient.
void normalise(QRational& g) {
  const RPoly& d0 = g.den.at(0);
  Rational lead = 0;
  for (const auto& v : d0.c)
    if (v != 0) {
      lead = v;
      break;
    }
  if (lead == 0) return;
  const RPoly k = RPoly::constant(Rational(1) / lead);
  g.num = k * g.num;
  g.den = k * g.den;
}

std::vector<Poly> to_double(const QPoly& p) {
  std::vector<Poly> out;
  for (const auto& c : p.c) out.push_back(c.to_double());
  return out;
}

}  // namespace

RPoly exact_series_num(const approx::Approximant& a) {
  int m = 0, n = 0;
  return pade_order(a, m, n) ? pade_exact(m, n, true) : RPoly::from_decimal(a.num);
}

RPoly exact_series_den(const approx::Approximant& a) {
  int m = 0, n = 0;
  return pade_order(a, m, n) ? pade_exact(m, n, false) : RPoly::from_decimal(a.den);
}

ExactPredictor derive_predictor(const approx::Approximant& series, const QRational& ghat, double T,
                                const PredictorOptions& opt) {
  if (!std::isfinite(T) || !(T > 0)) throw InputError(fmt::format("sample time T must be > 0, got {}", T));
  if (opt.series_method != Method::tustin && opt.series_method != Method::euler &&
      opt.series_method != Method::backward_diff)
    throw InputError(
        fmt::format("series method must be tustin, euler or backward_diff (the {} of G_dm is not "
                    "rational in tau)",
                    method_name(opt.series_method) == "zoh" ? "ZOH" : method_name(opt.series_method)));
  ExactPredictor p;
  p.series = series.name;
  p.T = exact_decimal(T);
  p.T_value = T;
  p.series_method = method_name(opt.series_method);
  p.plant_method = "given";
  p.series_num = exact_series_num(series);
  p.series_den = exact_series_den(series);
  if (p.series_den.is_zero()) throw InputError(fmt::format("series '{}': denominator must not be zero", series.name));
  if (p.series_den.at(0) == 0)
    throw InputError(
        fmt::format("series '{}': denominator must have a non-zero constant term (den(0) != 0)", series.name));
  if (p.series_num.degree() > p.series_den.degree())
    throw InputError(fmt::format("series '{}': numerator degree must not exceed the denominator's", series.name));
  if (ghat.den.at(0).is_zero()) throw InputError("discrete plant G_hat(z) is not causal (den[0] == 0)");
  // G_dm(s) = num(s tau)/den(s tau): coefficient of s^k is num_k tau^k.
  std::vector<RPoly> ns, ds;
  for (int k = 0; k <= p.series_num.degree(); ++k) ns.push_back(RPoly::monomial(p.series_num.at(k), k));
  for (int k = 0; k <= p.series_den.degree(); ++k) ds.push_back(RPoly::monomial(p.series_den.at(k), k));
  p.gdm = substitute(ns, ds, opt.series_method, p.T);
  if (p.gdm.den.at(0).is_zero())
    throw InputError(fmt::format("series '{}' discretized by {} is not causal (den[0] == 0 for every tau)", series.name,
                                 p.series_method));
  normalise(p.gdm);
  p.ghat = ghat;
  // (1 - N/D) (Nh/Dh) = (D - N) Nh / (D Dh).
  p.sp.num = (p.gdm.den - p.gdm.num) * ghat.num;
  p.sp.den = p.gdm.den * ghat.den;
  normalise(p.sp);
  p.num_at_dc = p.sp.num.at_z_one();
  return p;
}

ExactPredictor derive_predictor(const approx::Approximant& series, const Plant& plant, double T,
                                const PredictorOptions& opt) {
  if (!std::isfinite(T) || !(T > 0)) throw InputError(fmt::format("sample time T must be > 0, got {}", T));
  auto p = derive_predictor(series, exact_plant(plant, T, opt.plant_method), T, opt);
  p.plant_method = method_name(opt.plant_method);
  return p;
}

TauRationalFilter to_filter(const ExactPredictor& p) {
  return {to_double(p.sp.num), to_double(p.sp.den), p.T_value, p.series, p.series_method, p.plant_method};
}

TauRationalFilter gdm_filter(const ExactPredictor& p) {
  return {to_double(p.gdm.num), to_double(p.gdm.den), p.T_value, p.series, p.series_method, "none"};
}

TauRationalFilter predictor_filter(const approx::Approximant& series, const Plant& plant, double T) {
  return to_filter(derive_predictor(series, plant, T));
}

Coefficients evaluate(const TauRationalFilter& f, double tau) {
  if (!std::isfinite(tau) || tau < 0) throw InputError(fmt::format("tau must be >= 0, got {}", tau));
  if (f.den.empty()) throw InputError("filter has no denominator");
  const Poly& d0p = f.den[0];
  double scale = 0, x = 1;
  for (double c : d0p.c) {
    scale += std::abs(c * x);
    x *= tau;
  }
  const double d0 = d0p(tau);
  if (!(std::abs(d0) > 1e-12 * scale))
    throw InputError(
        fmt::format("the common denominator den[0](tau) of the '{}' predictor vanishes at tau = {}", f.series, tau));
  Coefficients c;
  const double inv = 1.0 / d0;
  for (const auto& p : f.num) c.num.push_back(p(tau) * inv);
  for (const auto& p : f.den) c.den.push_back(p(tau) * inv);
  c.den[0] = 1.0;
  return c;
}

}  // namespace wncs::discretize
