#include "wncs/discretize/emit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <regex>

#include "wncs/core/error.hpp"

namespace wncs::discretize {

namespace {

std::string coeff_name(bool num, int k) { return fmt::format("{}{}", num ? "b" : "a", k); }

// G_hat(z) or any tau-free QPoly as "c0 + c1 z^-1 + ...".
std::string qpoly_text(const QPoly& p, const std::string& var_tau = "tau") {
  std::string out;
  for (int k = 0; k <= p.degree(); ++k) {
    const RPoly& c = p.at(k);
    if (c.is_zero()) continue;
    const bool neg = c.degree() == 0 && c.at(0) < 0;
    std::string t = c.degree() > 0 ? "(" + to_string(c, var_tau) + ")" : to_string(neg ? Rational(-c.at(0)) : c.at(0));
    if (k > 0) t += fmt::format(" z^-{}", k);
    if (out.empty())
      out = (neg ? "-" : "") + t;
    else
      out += (neg ? " - " : " + ") + t;
  }
  return out.empty() ? "0" : out;
}

std::string latex_rational(std::string s) {
  // "p/q" -> \tfrac{p}{q}
  static const std::regex frac(R"((\d+)/(\d+))");
  return std::regex_replace(s, frac, R"(\tfrac{$1}{$2})");
}

std::string latex_poly(const RPoly& p) {
  std::string s = to_string(p, "t_m");
  s = std::regex_replace(s, std::regex(R"(\^(\d+))"), "^{$1}");
  return latex_rational(s);
}

// A C double literal that round-trips.
std::string c_double(const Rational& r) {
  const double v = to_double(r);
  std::string s = fmt::format("{:.17g}", v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// Horner form of p(tau) in C: c0 + tau * (c1 + tau * (c2)).
std::string c_horner(const RPoly& p) {
  if (p.is_zero()) return "0.0";
  std::string s = c_double(p.at(p.degree()));
  for (int k = p.degree() - 1; k >= 0; --k) {
    const Rational c = p.at(k);
    s = (c == 0 ? "" : c_double(c) + " + ") + "tau * (" + s + ")";
  }
  return s;
}

std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char ch) { return static_cast<char>(std::toupper(ch)); });
  return s;
}

std::string c_function(const std::string& name, const std::string& len_num, const std::string& len_den,
                       const QRational& g, const std::string& what, int n_num, int n_den) {
  std::string out;
  out += fmt::format(
      "/* {} at delay tau >= 0 [s]: num[k], den[k] multiply z^-k; den[0] == 1.\n"
      "   Returns 0, or -1 (arrays untouched) for tau < 0, NaN or a vanishing denominator. */\n",
      what);
  out += fmt::format("int {}(double tau, double num[{}], double den[{}])\n{{\n", name, len_num, len_den);
  out += "  double d0, r;\n";
  out += "  if (!(tau >= 0.0)) return -1;\n";
  out += fmt::format("  d0 = {};\n", c_horner(g.den.at(0)));
  out += "  if (!(d0 > 1e-300 || d0 < -1e-300)) return -1;\n";
  out += "  r = 1.0 / d0;\n";
  for (int k = 0; k < n_num; ++k)
    out += fmt::format("  num[{}] = {};\n", k, g.num.at(k).is_zero() ? "0.0" : "(" + c_horner(g.num.at(k)) + ") * r");
  out += "  den[0] = 1.0;\n";
  for (int k = 1; k < n_den; ++k)
    out += fmt::format("  den[{}] = {};\n", k, g.den.at(k).is_zero() ? "0.0" : "(" + c_horner(g.den.at(k)) + ") * r");
  out += "  return 0;\n}\n";
  return out;
}

std::string series_text(const ExactPredictor& p) {
  return fmt::format("({})/({}), x = s tau", to_string(p.series_num, "x"), to_string(p.series_den, "x"));
}

}  // namespace

std::string emit_text(const ExactPredictor& p) {
  std::string o;
  o += fmt::format("Adaptive Smith predictor G_sp(z) = (1 - G_dm(z)) G_hat(z), paper eqs. (9)-(12)\n");
  o += fmt::format("series {}: G_dm(s) = {}\n", p.series, series_text(p));
  o +=
      fmt::format("T = {} s; G_dm discretized by {}, G_hat by {}\n\n", to_string(p.T), p.series_method, p.plant_method);
  o += fmt::format("G_dm(z) (eq. 10) = sum num[k] z^-k / sum den[k] z^-k, coefficients exact in tau:\n");
  for (int k = 0; k <= p.gdm.num.degree(); ++k) o += fmt::format("  num[{}] = {}\n", k, to_string(p.gdm.num.at(k)));
  for (int k = 0; k <= p.gdm.den.degree(); ++k) o += fmt::format("  den[{}] = {}\n", k, to_string(p.gdm.den.at(k)));
  o += fmt::format("\nG_hat(z) (eq. 2) = ({}) / ({})\n\n", qpoly_text(p.ghat.num), qpoly_text(p.ghat.den));
  o += "G_sp(z) (eq. 11) = sum_k b_k z^-k / (1 + sum_k a_k z^-k), b_k = num[k]/D, a_k = den[k]/D:\n";
  o += fmt::format("  D(tau) = {}\n", to_string(p.sp.den.at(0)));
  for (int k = 0; k <= p.sp.num.degree(); ++k) o += fmt::format("  num[{}] = {}\n", k, to_string(p.sp.num.at(k)));
  for (int k = 1; k <= p.sp.den.degree(); ++k) o += fmt::format("  den[{}] = {}\n", k, to_string(p.sp.den.at(k)));
  o += fmt::format("\nnumerator at z = 1: {}{}\n", to_string(p.num_at_dc),
                   p.num_at_dc.is_zero() ? " (vanishes: the predictor's steady-state output is 0)"
                                         : " (does NOT vanish: the series does not have unit DC gain)");
  std::string eq = "y[n] =";
  bool first = true;
  for (int k = 0; k <= p.sp.num.degree(); ++k) {
    if (p.sp.num.at(k).is_zero()) continue;
    eq += fmt::format("{} {} x[n-{}]", first ? "" : " +", coeff_name(true, k), k);
    first = false;
  }
  for (int k = 1; k <= p.sp.den.degree(); ++k)
    if (!p.sp.den.at(k).is_zero()) eq += fmt::format(" - {} y[n-{}]", coeff_name(false, k), k);
  o += fmt::format("difference equation (eq. 12): {}\n", first ? "y[n] = 0" : eq);
  return o;
}

std::string emit_latex(const ExactPredictor& p) {
  auto sum = [](const QPoly& q, bool numer, bool normalised_den) {
    std::string s;
    for (int k = 0; k <= q.degree(); ++k) {
      if (q.at(k).is_zero()) continue;
      std::string t;
      if (normalised_den && k == 0)
        t = "1";
      else
        t = fmt::format("{}_{{{}}}(t_m)", numer ? "b" : "a", k) + (k > 0 ? fmt::format(" z^{{-{}}}", k) : "");
      s += (s.empty() ? "" : " + ") + t;
    }
    return s.empty() ? std::string("0") : s;
  };
  auto gsum = [](const QPoly& q) {
    std::string s;
    for (int k = 0; k <= q.degree(); ++k) {
      if (q.at(k).is_zero()) continue;
      s += (s.empty() ? "" : " + ") + std::string("\\left(") + latex_poly(q.at(k)) + "\\right)" +
           (k > 0 ? fmt::format(" z^{{-{}}}", k) : "");
    }
    return s.empty() ? std::string("0") : s;
  };
  std::string o;
  o += fmt::format("% wncs discretize predictor: series {}, T = {} s, G_dm by {}, G_hat by {}\n", p.series,
                   to_string(p.T), p.series_method, p.plant_method);
  o += "\\begin{align}\n";
  o += fmt::format("G_{{dm}}(z) &= \\frac{{{}}}{{{}}}, \\\\\n", gsum(p.gdm.num), gsum(p.gdm.den));
  o += fmt::format("G_{{sp}}(z) &= \\frac{{{}}}{{{}}}, \\\\\n", sum(p.sp.num, true, false), sum(p.sp.den, false, true));
  const std::string D = latex_poly(p.sp.den.at(0));
  for (int k = 0; k <= p.sp.num.degree(); ++k)
    if (!p.sp.num.at(k).is_zero())
      o += fmt::format("b_{{{}}}(t_m) &= \\frac{{{}}}{{{}}}, \\\\\n", k, latex_poly(p.sp.num.at(k)), D);
  for (int k = 1; k <= p.sp.den.degree(); ++k)
    if (!p.sp.den.at(k).is_zero())
      o += fmt::format("a_{{{}}}(t_m) &= \\frac{{{}}}{{{}}}, \\\\\n", k, latex_poly(p.sp.den.at(k)), D);
  std::string eq;
  for (int k = 0; k <= p.sp.num.degree(); ++k)
    if (!p.sp.num.at(k).is_zero()) eq += fmt::format("{}b_{{{}}} x[n-{}]", eq.empty() ? "" : " + ", k, k);
  if (eq.empty()) eq = "0";
  for (int k = 1; k <= p.sp.den.degree(); ++k)
    if (!p.sp.den.at(k).is_zero()) eq += fmt::format(" - a_{{{}}} y[n-{}]", k, k);
  o += fmt::format("y[n] &= {}\n", eq);
  o += "\\end{align}\n";
  return o;
}

std::string emit_c(const ExactPredictor& p, const COptions& opt) {
  static const std::regex ident("[A-Za-z_][A-Za-z0-9_]{0,40}");
  if (!std::regex_match(opt.prefix, ident))
    throw InputError(
        fmt::format("C prefix must be a C identifier (letters, digits, _; not starting with a digit; "
                    "at most 41 characters), got '{}'",
                    opt.prefix));
  const std::string P = upper(opt.prefix);
  std::string o;
  o += fmt::format(
      "/* Generated by wncs discretize predictor. Adaptive Smith predictor (paper eqs. (9)-(12)):\n"
      "   G_sp(z) = (1 - G_dm(z)) G_hat(z), series {} (G_dm by {}), G_hat by {}, T = {} s.\n"
      "   Difference equation (12): y[n] = sum_k num[k] x[n-k] - sum_{{k>=1}} den[k] y[n-k].\n"
      "   C99; no headers needed. Coefficients are exact rationals in tau rounded once to double. */\n",
      p.series, p.series_method, p.plant_method, to_string(p.T));
  const int ngdm = std::max(p.gdm.num.degree(), p.gdm.den.degree()) + 1;
  o += fmt::format("#define {}_NUM_LEN {}\n#define {}_DEN_LEN {}\n#define {}_GDM_LEN {}\n", P, p.sp.num.degree() + 1, P,
                   p.sp.den.degree() + 1, P, ngdm);
  o += fmt::format("#define {}_T {}\n\n", P, c_double(p.T));
  o += c_function(opt.prefix + "_coefficients", P + "_NUM_LEN", P + "_DEN_LEN", p.sp, "G_sp(z) of eq. (11)",
                  p.sp.num.degree() + 1, p.sp.den.degree() + 1);
  o += "\n";
  o += c_function(opt.prefix + "_gdm_coefficients", P + "_GDM_LEN", P + "_GDM_LEN", p.gdm, "G_dm(z) of eq. (10)", ngdm,
                  ngdm);
  return o;
}

}  // namespace wncs::discretize
