#include "wncs/freq/format.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace wncs::freq {

namespace {
std::string g6(double v) { return fmt::format("{:.6g}", v); }

int nonzero_terms(const std::vector<double>& c) {
  return static_cast<int>(std::count_if(c.begin(), c.end(), [](double v) { return v != 0.0; }));
}

std::string wrap(const std::string& s, const std::vector<double>& c) {
  return nonzero_terms(c) > 1 ? "(" + s + ")" : s;
}
}  // namespace

std::string poly_string(const std::vector<double>& ascending, const std::string& var) {
  std::string s;
  for (int k = static_cast<int>(ascending.size()) - 1; k >= 0; --k) {
    const double v = ascending[static_cast<std::size_t>(k)];
    if (v == 0.0) continue;
    const std::string mag = g6(std::abs(v));
    const std::string x = k == 0 ? "" : (k == 1 ? var : fmt::format("{}^{}", var, k));
    const std::string term = x.empty() ? mag : (mag == "1" ? x : mag + " " + x);
    if (s.empty())
      s = (v < 0 ? "-" : "") + term;
    else
      s += (v < 0 ? " - " : " + ") + term;
  }
  return s.empty() ? "0" : s;
}

std::string continuous_tf_string(const TransferFunction& g, double dead_time) {
  std::string num = poly_string(g.num.c, "s");
  const std::string delay = dead_time != 0.0 ? fmt::format(" e^(-{} s)", g6(dead_time)) : std::string();
  if (g.den.degree() == 0 && g.den.c[0] == 1.0) return num + delay;
  return (delay.empty() ? wrap(num, g.num.c) : wrap(num, g.num.c) + delay) + "/" +
         wrap(poly_string(g.den.c, "s"), g.den.c);
}

std::string discrete_tf_string(const std::vector<double>& num, const std::vector<double>& den, double T) {
  // z^-k coefficients; times z^n (n = the longer length - 1) the coefficient of z^(n-k).
  const std::size_t n = std::max(num.size(), den.size()) - 1;
  std::vector<double> na(n + 1, 0.0), da(n + 1, 0.0);
  for (std::size_t k = 0; k < num.size(); ++k) na[n - k] = num[k];
  for (std::size_t k = 0; k < den.size(); ++k) da[n - k] = den[k];
  // Strip common powers of z (trailing zeros of both in ascending order).
  std::size_t lo = 0;
  while (lo < n && na[lo] == 0.0 && da[lo] == 0.0) ++lo;
  na.erase(na.begin(), na.begin() + static_cast<long>(lo));
  da.erase(da.begin(), da.begin() + static_cast<long>(lo));
  std::string body = poly_string(na, "z");
  if (!(nonzero_terms(da) == 1 && da.back() == 1.0 && da.size() == 1))
    body = wrap(body, na) + " / " + wrap(poly_string(da, "z"), da);
  return fmt::format("{}, T = {} s", body, g6(T));
}

}  // namespace wncs::freq
