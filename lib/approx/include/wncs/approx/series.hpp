#pragma once
/// @file series.hpp
/// Rational approximations of the delay e^{-s tau} (paper section 4.1.1, Table 2).
/// Every approximant is written in the scaled variable x = s tau: G_dm(s) = num(s tau) / den(s tau),
/// so the tau-scaling is exact by construction and one coefficient table serves every delay.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "wncs/core/config.hpp"
#include "wncs/core/poly.hpp"

namespace wncs::approx {

/// The named families (data: one table below, not code paths).
enum class SeriesId { pade, marshall, product, laguerre, paynter, dfr, pade_mn, user, fitted };

/// One approximant of e^{-x}, x = s tau: num(x)/den(x), coefficients ascending in x.
struct Approximant {
  std::string name;  ///< "pade", "dfr", "pade(3,3)", a user name, "ise2"
  SeriesId id = SeriesId::user;
  Poly num;  ///< in x = s tau, ascending; num(0) == den(0) (unit DC gain)
  Poly den;
  /// G_dm(s) for a given delay: coefficients scaled by tau^k.
  Poly num_s(double tau) const { return num.scaled_argument(tau); }
  Poly den_s(double tau) const { return den.scaled_argument(tau); }
};

/// Table 2 of the paper, exactly as printed (Pade's 0.0833 is the paper's rounding of 1/12).
const std::vector<Approximant>& table2();

/// Pade approximant of order (m, n) (numerator degree m, denominator degree n) from the Taylor
/// series of e^{-x}; m, n in [0, 20], m + n >= 1. Exact closed-form coefficients.
Approximant pade(int m, int n);

/// Look up a series by name: a Table 2 name ("pade", "marshall", "product", "laguerre", "paynter",
/// "dfr"), "pade(m,n)" / "pade:m:n", a minimum-ISE fit ("ise2" = the all-pass second-order form,
/// "ise(m,n)", "ise_allpass(n)"; fitted with NLopt on first use, then cached: fit.hpp), or a user series from the
/// config's [approx.series.NAME] tables (keys num, den, ascending in x = s tau). Throws InputError for an unknown name
/// or a malformed series (zero denominator, den(0) == 0, non-finite coefficient), listing the known names.
Approximant series_by_name(std::string_view name, const Config* cfg = nullptr);

/// Every name series_by_name accepts for this config (Table 2 first, then user series).
std::vector<std::string> series_names(const Config* cfg = nullptr);

}  // namespace wncs::approx
