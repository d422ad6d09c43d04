#include "wncs/approx/compare.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "wncs/core/error.hpp"

namespace wncs::approx {

const std::vector<PaperRow>& table3() {
  static const std::vector<PaperRow> t{
      {"pade", 0.0057, 0.0345, 0.1437, 0.0592},    {"marshall", 43.989, 41.139, 41.880, 41.321},
      {"product", 0.0054, 0.0321, 0.1339, 0.0552}, {"laguerre", 0.0068, 0.0406, 0.169, 0.0696},
      {"paynter", 0.0058, 0.0347, 0.1447, 0.0596}, {"dfr", 0.0053, 0.0319, 0.1331, 0.0548},
  };
  return t;
}

std::optional<double> paper_ise(std::string_view name, double tau) {
  for (const auto& r : table3()) {
    if (r.name != name) continue;
    if (std::abs(tau - 0.04) < 1e-9) return r.tau004;
    if (std::abs(tau - 0.24) < 1e-9) return r.tau024;
    if (std::abs(tau - 1.0) < 1e-9) return r.tau1;
  }
  return std::nullopt;
}

std::optional<double> paper_average(std::string_view name) {
  for (const auto& r : table3())
    if (r.name == name) return r.average;
  return std::nullopt;
}

namespace {
// Ranks 1..n by key ascending; rows without a key rank after all rows with one (then by `second`).
std::vector<int> ranks(const std::vector<std::optional<double>>& key,
                       const std::vector<std::optional<double>>& second) {
  std::vector<std::size_t> idx(key.size());
  std::iota(idx.begin(), idx.end(), 0);
  auto k = [&](std::size_t i) {
    return std::make_tuple(!key[i].has_value(), key[i].value_or(0.0), !second[i].has_value(), second[i].value_or(0.0),
                           i);
  };
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return k(a) < k(b); });
  std::vector<int> r(key.size());
  for (std::size_t pos = 0; pos < idx.size(); ++pos) r[idx[pos]] = static_cast<int>(pos) + 1;
  return r;
}
}  // namespace

namespace {
// The ISE, or InputError when it is not a number: an overflow is an error, never a rank.
IseResult checked_ise(const Approximant& a, double tau, const IseOptions& o) {
  IseResult r = ise(a, tau, o);
  for (const auto& v : {r.value, r.finite_value})
    if (v && !std::isfinite(*v))
      throw InputError(fmt::format("the ISE of series '{}' at tau = {} s overflows ({}); rescale its coefficients",
                                   a.name, tau, *v));
  return r;
}
}  // namespace

CompareResult compare(const CompareOptions& opt, const Config* cfg) {
  if (opt.taus.empty()) throw InputError("compare needs at least one delay tau");
  for (double t : opt.taus)
    if (!std::isfinite(t) || t < 0) throw InputError(fmt::format("tau must be a finite delay >= 0 s, got {}", t));
  for (double t : opt.average_taus)
    if (!std::isfinite(t) || t < 0)
      throw InputError(fmt::format("the average's tau must be a finite delay >= 0 s, got {}", t));
  CompareResult res;
  res.taus = opt.taus;
  res.average_taus = opt.average_taus.empty() ? opt.taus : opt.average_taus;
  std::vector<std::string> names = opt.series;
  if (names.empty())
    for (const auto& a : table2()) names.push_back(a.name);
  for (const auto& name : names) {
    CompareRow row;
    row.approximant = series_by_name(name, cfg);
    row.analysis = analyse(row.approximant);
    row.wtau_5deg = phase_bandwidth(row.approximant, 5.0 * std::numbers::pi / 180.0);
    for (double tau : opt.taus) {
      CompareCell c;
      c.tau = tau;
      c.ise = checked_ise(row.approximant, tau, opt.ise);
      if (row.approximant.id != SeriesId::user) c.paper = paper_ise(row.approximant.name, tau);
      const auto v = c.ise.value ? c.ise.value : c.ise.finite_value;
      if (c.paper && v && *c.paper != 0) c.ratio = *v / *c.paper;
      row.cells.push_back(std::move(c));
    }
    double sum = 0, sum_finite = 0;
    bool all = true, all_finite = true;
    for (double tau : res.average_taus) {
      const IseResult r = checked_ise(row.approximant, tau, opt.ise);
      if (r.value) {
        sum += *r.value;
        sum_finite += *r.value;
      } else {
        all = false;
        if (r.finite_value)
          sum_finite += *r.finite_value;
        else
          all_finite = false;
      }
    }
    const double n = static_cast<double>(res.average_taus.size());
    if (all)
      row.average = sum / n;
    else if (all_finite)
      row.average_finite = sum_finite / n;
    if (row.approximant.id != SeriesId::user) row.paper_average = paper_average(row.approximant.name);
    res.rows.push_back(std::move(row));
  }
  std::vector<std::optional<double>> key, second, pkey, none(res.rows.size());
  for (const auto& r : res.rows) {
    key.push_back(r.average);
    second.push_back(r.average_finite);
    pkey.push_back(r.paper_average);
  }
  const auto rk = ranks(key, second);
  const auto pr = ranks(pkey, none);
  // The ranking among the paper's series only: does the exact order differ from the published one?
  std::vector<std::optional<double>> key_p, second_p, pkey_p, none_p;
  for (std::size_t i = 0; i < res.rows.size(); ++i) {
    res.rows[i].rank = rk[i];
    if (res.rows[i].paper_average) {
      res.rows[i].paper_rank = pr[i];
      key_p.push_back(key[i]);
      second_p.push_back(second[i]);
      pkey_p.push_back(pkey[i]);
      none_p.emplace_back();
    }
  }
  res.ranking_differs = ranks(key_p, second_p) != ranks(pkey_p, none_p);
  return res;
}

}  // namespace wncs::approx
