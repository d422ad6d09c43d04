#include "wncs/approx/series.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <regex>

#include "wncs/approx/fit.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/text.hpp"

namespace wncs::approx {

namespace {
// All-pass second-order form (1 - a x + b x^2)/(1 + a x + b x^2), Table 2.
Approximant allpass2(std::string name, SeriesId id, double a, double b) {
  return {std::move(name), id, Poly{1.0, -a, b}, Poly{1.0, a, b}};
}
}  // namespace

const std::vector<Approximant>& table2() {
  static const std::vector<Approximant> t{
      allpass2("pade", SeriesId::pade, 0.5, 0.0833),
      // Marshall is (1 - 0.0625 x^2)/(1 + 0.0625 x^2): not of the all-pass form (that would give num == den).
      Approximant{"marshall", SeriesId::marshall, Poly{1.0, 0.0, -0.0625}, Poly{1.0, 0.0, 0.0625}},
      allpass2("product", SeriesId::product, 0.5, 0.125),
      allpass2("laguerre", SeriesId::laguerre, 0.5, 0.0625),
      Approximant{"paynter", SeriesId::paynter, Poly{1.0}, Poly{1.0, 1.0, 0.405}},
      allpass2("dfr", SeriesId::dfr, 0.49, 0.0954),
  };
  return t;
}

Approximant pade(int m, int n) {
  if (m < 0 || n < 0 || m > 20 || n > 20 || m + n < 1)
    throw InputError(fmt::format("pade order (m, n) must have 0 <= m, n <= 20 and m + n >= 1, got ({}, {})", m, n));
  // Pade of e^{-x}: num_k = (m+n-k)! m! / ((m+n)! k! (m-k)!) (-1)^k, den_k the same with n and +1.
  auto coeff = [&](int deg, int k) {
    double c = 1.0;
    // (m+n-k)! deg! / ((m+n)! k! (deg-k)!) computed as a product to avoid overflow.
    for (int i = 0; i < k; ++i) c *= static_cast<double>(deg - i) / static_cast<double>((m + n - i) * (i + 1));
    return c;
  };
  std::vector<double> num(static_cast<std::size_t>(m) + 1), den(static_cast<std::size_t>(n) + 1);
  for (int k = 0; k <= m; ++k) num[static_cast<std::size_t>(k)] = coeff(m, k) * ((k % 2) ? -1.0 : 1.0);
  for (int k = 0; k <= n; ++k) den[static_cast<std::size_t>(k)] = coeff(n, k);
  return {fmt::format("pade({},{})", m, n), SeriesId::pade_mn, Poly(num), Poly(den)};
}

namespace {
/// User series names are plain words (letters, digits, '_', '-'; they are also looked up as the
/// key path approx.series.NAME and shown in tables and plots) and must not shadow a built-in name.
void check_user_series(const Config* cfg) {
  if (!cfg) return;
  for (const auto& k : cfg->keys("approx.series")) {
    bool plain = !k.empty() && k.size() <= 40;
    for (char c : k) plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-');
    if (!plain)
      cfg->fail("approx.series", fmt::format("has a series named '{}'; a series name may hold only letters, digits, "
                                             "'_' and '-' (at most 40)",
                                             echo(k, 40)));
    bool builtin = false;
    for (const auto& a : table2()) builtin = builtin || a.name == k;
    if (builtin || k == "ise2")
      cfg->fail("approx.series." + k, fmt::format("clashes with the built-in series '{}'; give it another name", k));
  }
}
}  // namespace

std::vector<std::string> series_names(const Config* cfg) {
  check_user_series(cfg);
  std::vector<std::string> names;
  for (const auto& a : table2()) names.push_back(a.name);
  if (cfg)
    for (const auto& k : cfg->keys("approx.series")) names.push_back(k);
  return names;
}

Approximant series_by_name(std::string_view name, const Config* cfg) {
  check_user_series(cfg);
  for (const auto& a : table2())
    if (a.name == name) return a;
  std::smatch m;
  const std::string s(name);
  static const std::regex pade_re(R"(pade[(:]\s*(\d{1,6})\s*[,:]\s*(\d{1,6})\s*\)?)");
  if (std::regex_match(s, m, pade_re)) return pade(std::stoi(m[1]), std::stoi(m[2]));
  if (auto fitted = fitted_by_name(s)) return *fitted;
  if (cfg && cfg->has(fmt::format("approx.series.{}", s))) {
    const std::string base = fmt::format("approx.series.{}", s);
    cfg->require_known_keys(base, {"num", "den"});
    auto num = cfg->numbers(base + ".num");
    auto den = cfg->numbers(base + ".den");
    if (!num) cfg->fail(base, "needs num = [..] (coefficients ascending in x = s tau)");
    if (!den) cfg->fail(base, "needs den = [..] (coefficients ascending in x = s tau)");
    // As for the plant (system.cpp): coefficients this large overflow the ISE (-1e308 gave ISE nan, ranked first).
    for (const auto& [key, c] : {std::pair{".num", &*num}, std::pair{".den", &*den}})
      for (double v : *c)
        if (std::abs(v) > 1e150)
          cfg->fail(base + key, fmt::format("has a coefficient {:.6g}: so large that the computations overflow; "
                                            "rescale the series (coefficients ascending in x = s tau)",
                                            v));
    Approximant a{s, SeriesId::user, Poly(*num), Poly(*den)};
    if (a.den.is_zero()) cfg->fail(base + ".den", "must not be zero");
    if (a.den(0.0) == 0.0) cfg->fail(base + ".den", "must have a non-zero constant term (den(0) != 0)");
    if (a.num.degree() > a.den.degree())
      cfg->fail(base + ".num", "must not have a higher degree than den (a proper approximant)");
    if (std::abs(a.num(0.0) / a.den(0.0) - 1.0) > 1e-9)
      cfg->fail(base + ".num",
                fmt::format("must give unit DC gain (num[0] == den[0]), got {} / {}", a.num(0.0), a.den(0.0)));
    return a;
  }
  std::string list;
  for (const auto& n : series_names(cfg)) list += (list.empty() ? "" : ", ") + n;
  throw InputError(
      fmt::format("unknown delay series '{}'; known: {}, pade(m,n), ise2, ise(m,n), ise_allpass(n)", echo(s), list));
}

}  // namespace wncs::approx
