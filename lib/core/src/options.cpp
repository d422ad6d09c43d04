#include "wncs/core/options.hpp"

#include <fmt/format.h>

#include <cmath>

namespace wncs {

namespace {
// As Config's messages, but a whole number in full ([1, 1000000], not [1, 1e+06]).
std::string option_num(double v) {
  return std::isfinite(v) && v == std::floor(v) && std::abs(v) < 1e15 ? fmt::format("{:.0f}", v)
                                                                      : fmt::format("{:.6g}", v);
}
/// Range::describe's words with whole numbers in full.
std::string describe(const Range& r) {
  const bool has_lo = r.lo > -1e307, has_hi = r.hi < 1e307;
  if (has_lo && has_hi)
    return fmt::format("must be in {}{}, {}{}", r.lo_open ? "(" : "[", option_num(r.lo), option_num(r.hi),
                       r.hi_open ? ")" : "]");
  if (has_lo) return fmt::format("must be {} {}", r.lo_open ? ">" : ">=", option_num(r.lo));
  if (has_hi) return fmt::format("must be {} {}", r.hi_open ? "<" : "<=", option_num(r.hi));
  return "must be a finite number";
}
}  // namespace

std::string option_flag_name(const char* flag) {
  const std::string f = flag ? flag : "";
  return f.substr(0, f.find(','));
}

void check_option_value(OptionType type, const Range& range, double v, std::string_view what) {
  if (type == OptionType::integer && std::isfinite(v) && v != std::floor(v))
    throw InputError(fmt::format("{} must be an integer, got {}", what, option_num(v)));
  if (range.contains(v)) return;
  const bool inf_ok = std::isinf(range.hi) && range.hi > 0 && !range.hi_open;
  if (inf_ok && std::isinf(v) && v > 0) return;
  const bool seconds =
      type == OptionType::duration || type == OptionType::duration_list || type == OptionType::duration_grid;
  if (seconds)
    throw InputError(fmt::format("{} {} s{}, got {} s", what, describe(range), inf_ok ? " or inf" : "", option_num(v)));
  throw InputError(fmt::format("{} {}, got {}", what, describe(range), option_num(v)));
}

std::string option_range_text(OptionType type, const Range& r, const char* choices) {
  if (choices) return choices;  // a set of values (a choice, a text's form, an integer such as a baud rate)
  switch (type) {
    case OptionType::boolean: return "true, false";
    case OptionType::choice:
    case OptionType::text: return choices ? choices : "";
    default: break;
  }
  const bool has_lo = r.lo > -1e307, has_hi = r.hi < 1e307;
  std::string s;
  if (has_lo && has_hi)
    s = fmt::format("{}{}, {}{}", r.lo_open ? "(" : "[", option_num(r.lo), option_num(r.hi), r.hi_open ? ")" : "]");
  else if (has_lo)
    s = fmt::format("{} {}", r.lo_open ? ">" : ">=", option_num(r.lo));
  else if (has_hi)
    s = fmt::format("{} {}", r.hi_open ? "<" : "<=", option_num(r.hi));
  else
    s = "any finite number";
  if (type == OptionType::integer) return has_lo && has_hi ? "integer in " + s : "integer " + s;
  if (type == OptionType::duration) return s + " s";
  if (type == OptionType::duration_list || type == OptionType::duration_grid) return "each " + s + " s";
  if (type == OptionType::number_list) return s == "any finite number" ? "finite numbers" : "each " + s;
  return s;
}

}  // namespace wncs
