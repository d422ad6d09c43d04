#pragma once
// The flags of an option table (lib/core options.hpp): each row with a flag becomes a Boost.Program_options
// option with the row's help, and apply_flags stores the given values with the row's type and range. A value
// the table or the library refuses (not a number, out of range, an unknown choice, a malformed delay spec, an
// unknown series) is a usage error, exit 2, naming the flag; the same value in the system file is an input
// error, exit 1, with its file and line. A text row's setter may throw UsageError itself (--general M,N).
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>

#include "common.hpp"
#include "wncs/core/options.hpp"

namespace wncs::cli {

/// The table's range check of one flag value typed outside a table (a command not yet table-driven): a value
/// out of `range` is a usage error (exit 2) naming the flag, worded as check_option_value words it.
inline void check_flag_value(OptionType type, const Range& range, double v, std::string_view flag) {
  try {
    check_option_value(type, range, v, flag);
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
}

/// A row of an option table as a flag of `desc` (nothing for a file key only).
template <class Opts>
void add_flag(po::options_description& desc, const OptionRow<Opts>& r) {
  if (!r.flag) return;
  if (r.type == OptionType::boolean) {
    desc.add_options()(r.flag, r.help);
  } else if (r.type == OptionType::integer && r.flag_default) {
    desc.add_options()(
        r.flag,
        po::value<long long>()->default_value(std::stoll(r.flag_default), r.flag_default)->value_name(r.value_name),
        r.help);
  } else if (r.type == OptionType::integer) {
    desc.add_options()(r.flag, po::value<long long>()->value_name(r.value_name), r.help);
  } else if (r.flag_default) {
    desc.add_options()(r.flag, po::value<std::string>()->default_value(r.flag_default)->value_name(r.value_name),
                       r.help);
  } else {
    desc.add_options()(r.flag, po::value<std::string>()->value_name(r.value_name), r.help);
  }
}

/// The flags of the rows from the one with flag `first` to the one with flag `last` (long names), in order.
template <class Opts>
void add_flags(po::options_description& desc, std::span<const OptionRow<Opts>> rows, std::string_view first,
               std::string_view last) {
  bool on = false;
  for (const auto& r : rows) {
    const std::string name = option_flag_name(r.flag);
    if (name == first) on = true;
    if (on) add_flag(desc, r);
    if (on && name == last) return;
  }
}

/// Store the value of every row's flag given in `vm` into `o`, in table order.
template <class Opts>
void apply_flags(const po::variables_map& vm, std::span<const OptionRow<Opts>> rows, Opts& o) {
  for (const auto& r : rows) {
    const std::string name = option_flag_name(r.flag);
    if (name.empty() || !vm.count(name)) continue;
    const std::string what = "--" + name;
    OptionValue v;
    try {
      switch (r.type) {
        case OptionType::boolean: v.boolean = r.flag_sets; break;
        case OptionType::integer:
          v.integer = vm[name].as<long long>();
          check_option_value(r.type, r.range, static_cast<double>(v.integer), what);
          break;
        case OptionType::number:
        case OptionType::duration: {
          const std::string& s = vm[name].as<std::string>();
          if (s == "inf" && std::isinf(r.range.hi) && !r.range.hi_open)  // "inf" where the range ends at infinity
            v.number = r.range.hi;
          else
            v.number = r.type == OptionType::number ? parse_number(s, what) : parse_duration(s, what);
          check_option_value(r.type, r.range, v.number, what);
          break;
        }
        case OptionType::duration_list:
        case OptionType::duration_grid: {
          const std::string& s = vm[name].as<std::string>();
          v.list = r.type == OptionType::duration_list ? parse_duration_list(s, what) : parse_duration_range(s, what);
          for (double x : v.list) check_option_value(r.type, r.range, x, what);
          break;
        }
        case OptionType::number_list:
          v.list = parse_number_list(vm[name].as<std::string>(), what);
          for (double x : v.list) check_option_value(r.type, r.range, x, what);
          break;
        case OptionType::choice:
        case OptionType::text: v.text = vm[name].as<std::string>(); break;
      }
      r.set(o, v, what);
    } catch (const InputError& e) {
      // The table or the library refused the flag's value (out of range, a malformed delay spec, an unknown
      // series): a usage error naming the flag, exit 2, as every bad flag value.
      throw UsageError(e.what());
    }
  }
}

/// --help's "Effective defaults" lines (common.hpp, HelpDefaults): each row whose key `cfg` sets and whose flag
/// `desc` has (and is not in `skip`), as "  --tm-max 8: [sim] tm_max (in heater.toml:14)"; `values` holds the
/// file's values.
template <class Opts>
std::string file_defaults_help(const Config& cfg, std::span<const OptionRow<Opts>> rows, const Opts& values,
                               const po::options_description& desc, std::initializer_list<std::string_view> skip = {}) {
  std::string out;
  for (const auto& r : rows) {
    if (!r.key || !r.flag || !r.show || !cfg.has(r.key)) continue;
    const std::string name = option_flag_name(r.flag);
    if (!desc.find_nothrow(name, false) || std::find(skip.begin(), skip.end(), name) != skip.end()) continue;
    std::string v = r.show(values);
    v.erase(std::remove(v.begin(), v.end(), '`'), v.end());
    const std::string key = r.key;
    const auto dot = key.find('.');
    out += "  --" + name + " " + v + ": [" + key.substr(0, dot) + "] " + key.substr(dot + 1) + cfg.where(key) + "\n";
  }
  return out;
}

}  // namespace wncs::cli
