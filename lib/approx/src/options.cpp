#include "wncs/approx/options.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>

#include "wncs/core/text.hpp"

namespace wncs::approx {
namespace {

using T = OptionType;
using CRow = OptionRow<CompareSettings>;
using FRow = OptionRow<FitSettings>;

std::string list_text(const std::vector<double>& v) {
  std::string s;
  for (double x : v) {
    if (!s.empty()) s += ',';
    s += fmt::format("{}", x);
  }
  return s;
}
std::string num(double v) { return fmt::format("{}", v); }

/// An order of --general M,N: a whole number in [lo, hi] (a malformed flag value: a usage error).
int order(const std::string& w, std::string_view what, int lo, int hi) {
  int v = 0;
  const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
  if (ec != std::errc() || end != w.data() + w.size() || v < lo || v > hi)
    throw UsageError(fmt::format("{} must be an integer in [{}, {}], got '{}'", what, lo, hi, echo(w)));
  return v;
}

const Range kDelays = Range::closed(0, 3600);  // s: as every other duration (an hour)
const Range kUpToInf{0, std::numeric_limits<double>::infinity(), true, false};
constexpr const char* kPlotHelp =
    "plot (.svg, .png or .pdf): top panel step responses at --plot-tau vs H(t - tau); bottom panel phase error vs w "
    "tau";

const CRow kCompareRows[] = {
    {nullptr, "tau", T::duration_list, "LIST", kDelays, nullptr,
     "delays [s] of the columns, comma-separated, each >= 0 (Table 3's: 0.04,0.24,1; with a system file's [sim] "
     "delay: its smallest, mean and largest round trip)",
     "delays of the columns (with a system file's `[sim] delay`: its smallest, mean and largest round trip)",
     [](CompareSettings& o, const OptionValue& v, std::string_view) { o.compare.taus = v.list; },
     [](const CompareSettings& o) { return list_text(o.compare.taus); }, true, "0.04,0.24,1"},
    {nullptr,
     "series",
     T::text,
     "LIST",
     {},
     "series names, comma-separated",
     "series to compare (default: the six of Table 2: pade,marshall,product,laguerre,paynter,dfr); also\n"
     "pade(m,n), ise2, ise(m,n), and [approx.series.NAME] of the --config file",
     "series to compare; default: the six of Table 2; also pade(m,n), ise2, ise(m,n) and `[approx.series.NAME]`",
     [](CompareSettings& o, const OptionValue& v, std::string_view what) {
       o.compare.series = split_series_list(v.text);
       if (o.compare.series.empty()) throw UsageError(fmt::format("{} must name at least one series", what));
     },
     [](const CompareSettings&) { return std::string("Table 2"); }},
    {nullptr, "horizon", T::duration, "SECONDS|inf", kUpToInf, "> 0 s, or inf",
     "ISE horizon h: integral over [0, h] (inf: the exact infinite-horizon ISE)",
     "ISE horizon h: the integral over [0, h]",
     [](CompareSettings& o, const OptionValue& v, std::string_view) {
       o.compare.ise.horizon = std::isinf(v.number) ? std::nullopt : std::optional<double>(v.number);
     },
     [](const CompareSettings& o) { return o.compare.ise.horizon ? num(*o.compare.ise.horizon) : "inf"; }, true, "inf"},
    {nullptr, "fallback-horizon", T::duration, "SECONDS", Range::positive(), nullptr,
     "finite horizon reported when the infinite-horizon ISE does not exist (marginally stable Marshall)",
     "finite horizon reported when the infinite-horizon ISE does not exist",
     [](CompareSettings& o, const OptionValue& v, std::string_view) { o.compare.ise.fallback_horizon = v.number; },
     [](const CompareSettings& o) { return num(o.compare.ise.fallback_horizon); }, true, "20"},
    {nullptr, "average-over", T::duration_grid, "START:STOP:STEP", kDelays, nullptr,
     "delay grid of the average column (default: the --tau list)", "delay grid of the average column",
     [](CompareSettings& o, const OptionValue& v, std::string_view) { o.compare.average_taus = v.list; },
     [](const CompareSettings&) { return std::string("the `--tau` list"); }},
    {nullptr,
     "plot",
     T::text,
     "FILE",
     {},
     "a file name",
     kPlotHelp,
     "plot file: step responses and phase error",
     [](CompareSettings& o, const OptionValue& v, std::string_view) { o.plot = v.text; },
     [](const CompareSettings&) { return std::string("none"); }},
    {nullptr, "plot-tau", T::duration, "SECONDS", Range::positive(), nullptr, "delay of the step-response panel, > 0",
     "delay of the plot's step-response panel",
     [](CompareSettings& o, const OptionValue& v, std::string_view) { o.plot_tau = v.number; },
     [](const CompareSettings& o) { return num(o.plot_tau); }, true, "1"},
};

const FRow kFitRows[] = {
    {nullptr, "order", T::integer, "N", Range::closed(1, 6), nullptr,
     "all-pass order n in [1, 6]: (1 - a1 x + a2 x^2 - ...)/(1 + a1 x + a2 x^2 + ...), x = s tau",
     "all-pass order n: (1 - a1 x + a2 x^2 - ...)/(1 + a1 x + a2 x^2 + ...), x = s tau",
     [](FitSettings& o, const OptionValue& v, std::string_view) {
       o.fit.all_pass = true;
       o.fit.n = o.fit.m = static_cast<int>(v.integer);
     },
     [](const FitSettings& o) { return fmt::format("{}", o.fit.n); }, true, "2"},
    {nullptr,
     "general",
     T::text,
     "M,N",
     {},
     "0 <= M <= N <= 6",
     "fit the general form (1 + p1 x + .. + pm x^m)/(1 + q1 x + .. + qn x^n) instead, 0 <= m <= n <= 6",
     "fit the general form (1 + p1 x + .. + pm x^m)/(1 + q1 x + .. + qn x^n) instead",
     [](FitSettings& o, const OptionValue& v, std::string_view what) {
       const auto comma = v.text.find(',');
       if (comma == std::string::npos || v.text.find(',', comma + 1) != std::string::npos)
         throw UsageError(fmt::format("{} must be M,N, got '{}'", what, echo(v.text)));
       auto trim = [](std::string w) {
         while (!w.empty() && std::isspace(static_cast<unsigned char>(w.front()))) w.erase(w.begin());
         while (!w.empty() && std::isspace(static_cast<unsigned char>(w.back()))) w.pop_back();
         return w;
       };
       o.fit.all_pass = false;
       o.fit.n = order(trim(v.text.substr(comma + 1)), fmt::format("{} N", what), 1, 6);
       o.fit.m = order(trim(v.text.substr(0, comma)), fmt::format("{} M", what), 0, o.fit.n);
     },
     [](const FitSettings&) { return std::string("none"); }},
    {nullptr, "tau", T::duration_list, "LIST", kDelays, nullptr,
     "delays [s] at which the comparison table is shown (ISE(tau) = tau ISE(1))",
     "delays of the comparison table's columns",
     [](FitSettings& o, const OptionValue& v, std::string_view) { o.taus = v.list; },
     [](const FitSettings& o) { return list_text(o.taus); }, true, "0.04,0.24,1"},
    {nullptr,
     "plot",
     T::text,
     "FILE",
     {},
     "a file name",
     "plot (.svg, .png or .pdf): step responses at --plot-tau and phase error vs w tau, fit vs Table 2",
     "plot file: step responses and phase error, the fit against Table 2",
     [](FitSettings& o, const OptionValue& v, std::string_view) { o.plot = v.text; },
     [](const FitSettings&) { return std::string("none"); }},
    {nullptr, "plot-tau", T::duration, "SECONDS", Range::positive(), nullptr, "delay of the step-response panel, > 0",
     "delay of the plot's step-response panel",
     [](FitSettings& o, const OptionValue& v, std::string_view) { o.plot_tau = v.number; },
     [](const FitSettings& o) { return num(o.plot_tau); }, true, "1"},
};

}  // namespace

std::vector<std::string> split_series_list(std::string_view text) {
  auto trim = [](std::string_view w) {
    while (!w.empty() && std::isspace(static_cast<unsigned char>(w.front()))) w.remove_prefix(1);
    while (!w.empty() && std::isspace(static_cast<unsigned char>(w.back()))) w.remove_suffix(1);
    return std::string(w);
  };
  auto open = [](const std::string& w) {  // more '(' than ')': the word goes on after the next comma
    return std::count(w.begin(), w.end(), '(') > std::count(w.begin(), w.end(), ')');
  };
  std::vector<std::string> joined;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find(',', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string w = trim(text.substr(start, end - start));
    start = end + 1;
    if (w.empty()) continue;
    if (!joined.empty() && open(joined.back()))
      joined.back() += "," + w;
    else
      joined.push_back(w);
  }
  return joined;
}

std::span<const OptionRow<CompareSettings>> compare_option_table() { return kCompareRows; }
std::span<const OptionRow<FitSettings>> fit_option_table() { return kFitRows; }

}  // namespace wncs::approx
