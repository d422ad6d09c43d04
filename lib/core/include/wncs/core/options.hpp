#pragma once
/// @file options.hpp
/// Each option once: a command group's settings as one table of rows, each with its
/// system-file key, command-line flag, type, range or choices, help text and docs text. The table drives
/// the system-file reader (read_options), the flags and their --help (cli/options.hpp), the one range
/// check of a value (check_option_value: the same bounds and wording for the file and the flag) and the
/// docs' key tables (key_table_markdown; tests compare it with the docs). The library that owns the
/// settings owns its table (lib/sim options.hpp for [sim]); the CLI maps the one error type of a bad
/// flag value to its exit code.
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"

namespace wncs {

enum class OptionType {
  number,         ///< a finite number in `range`
  duration,       ///< seconds, or a number with a unit ("20ms"), in `range` [s]
  integer,        ///< a whole number in `range`
  boolean,        ///< file: true/false; the flag (no value) stores `flag_sets`
  choice,         ///< one of the names in `choices`, parsed by `set_text` (a bad name on the command line: exit 2)
  text,           ///< a value parsed by `set_text` (a delay spec, a series name: what it finds is an input error)
  duration_list,  ///< comma-separated durations ("0.04,240ms,1"), each in `range` [s]; a file: an array
  duration_grid,  ///< START:STOP:STEP durations, each grid point in `range` [s]; a file: an array
  number_list,    ///< comma-separated numbers, each in `range`; a file: an array of numbers
};

/// A value read from the file or a flag, in the field of the row's type.
struct OptionValue {
  double number = 0;      ///< number, duration [s]
  long long integer = 0;  ///< integer
  bool boolean = false;
  std::string text;          ///< choice, text
  std::vector<double> list;  ///< duration_list, duration_grid [s], number_list
};

/// One setting of a command group, over the settings struct `Opts`.
template <class Opts>
struct OptionRow {
  const char* key;   ///< dotted system-file key ("sim.loss"); nullptr: a flag only
  const char* flag;  ///< boost spelling of the flag ("loss", "quiet,q"); nullptr: a file key only
  OptionType type;
  const char* value_name;  ///< the flag's value in --help ("P"); nullptr for a boolean
  Range range;             ///< number, duration, integer: the allowed values
  const char* choices;     ///< choice, text: the accepted values in words (docs' range column)
  const char* help;        ///< --help text of the flag
  const char* doc;         ///< the docs' key table's meaning column
  /// Store a checked value (the field of its type); choice, text: parse it (throws InputError naming `what`).
  void (*set)(Opts&, const OptionValue&, std::string_view what);
  std::string (*show)(const Opts&);    ///< the value as the docs' default column writes it (nullptr: a flag only)
  bool flag_sets = true;               ///< boolean: what the flag stores
  const char* flag_default = nullptr;  ///< a flag only: the value when it is absent, shown in --help as (=X)
};

/// The flag's long name ("quiet" of "quiet,q"); empty for a file key only.
std::string option_flag_name(const char* flag);

/// The one range check of a value, as the file reader words it: throws InputError "<what> must be in [0, 1],
/// got 1.5" (a duration: "... [0, 3600] s, got 4000 s"; an integer: also when not whole). A range whose upper
/// end is a closed +infinity (Range{0, inf, true, false}) accepts infinity: the flag's "inf".
void check_option_value(OptionType type, const Range& range, double v, std::string_view what);

/// The docs' range column of a row: "[0, 1]", "(0, 3600] s", "integer >= 0", "true, false", its choices.
std::string option_range_text(OptionType type, const Range& range, const char* choices);

/// The keys of `section` ("sim") in the table, without the section ("loss").
template <class Opts>
std::vector<std::string> option_keys(std::span<const OptionRow<Opts>> rows, std::string_view section) {
  std::vector<std::string> keys;
  for (const auto& r : rows) {
    if (!r.key) continue;
    const std::string_view k = r.key;
    if (k.size() > section.size() && k.substr(0, section.size()) == section && k[section.size()] == '.')
      keys.emplace_back(k.substr(section.size() + 1));
  }
  return keys;
}

/// Read every row's key present in `cfg` into `o`, in table order, with the row's type and range; an error
/// names the key, the file and line (Config's messages). Unknown keys are the caller's check (option_keys).
template <class Opts>
void read_options(const Config& cfg, std::span<const OptionRow<Opts>> rows, Opts& o) {
  for (const auto& r : rows) {
    if (!r.key || !cfg.has(r.key)) continue;
    OptionValue v;
    switch (r.type) {
      case OptionType::number: v.number = *cfg.number_opt(r.key, r.range); break;
      case OptionType::duration: v.number = *cfg.duration_opt(r.key, r.range); break;
      case OptionType::integer: v.integer = cfg.integer(r.key, 0, r.range); break;
      case OptionType::boolean: v.boolean = cfg.boolean(r.key, false); break;
      case OptionType::choice:
      case OptionType::text: v.text = *cfg.string_opt(r.key); break;
      case OptionType::duration_list:
      case OptionType::duration_grid:
      case OptionType::number_list:
        v.list = *cfg.numbers(r.key);
        for (double x : v.list) check_option_value(r.type, r.range, x, std::string(r.key) + cfg.where(r.key));
        break;
    }
    try {
      r.set(o, v, r.key);
    } catch (const InputError& e) {  // a choice or text the setter refused: where it is
      throw InputError(std::string(e.what()) + cfg.where(r.key));
    }
  }
}

/// The docs' key table of `section` (a Markdown table: key | default | range | meaning), the defaults shown
/// from `defaults`. docs/*.md hold it between `<!-- keys:SECTION -->` and `<!-- /keys -->`; a test compares.
template <class Opts>
std::string key_table_markdown(std::span<const OptionRow<Opts>> rows, std::string_view section, const Opts& defaults) {
  std::string s = "| key | default | range | meaning |\n|---|---|---|---|\n";
  for (const auto& r : rows) {
    if (!r.key) continue;
    const std::string_view k = r.key;
    if (!(k.size() > section.size() && k.substr(0, section.size()) == section && k[section.size()] == '.')) continue;
    s += "| `" + std::string(k.substr(section.size() + 1)) + "` | " + r.show(defaults) + " | " +
         option_range_text(r.type, r.range, r.choices) + " | " + r.doc;
    if (r.flag) s += " (`--" + option_flag_name(r.flag) + "`)";
    s += " |\n";
  }
  return s;
}

/// The docs' flag table of a command without system-file keys (a Markdown table: flag | default | range |
/// meaning), the rows with a flag in table order, the defaults from `show(defaults)` (else the row's
/// flag_default, else "-"). docs/*.md hold it between `<!-- flags:NAME -->` and `<!-- /flags -->`.
template <class Opts>
std::string flag_table_markdown(std::span<const OptionRow<Opts>> rows, const Opts& defaults) {
  std::string s = "| flag | default | range | meaning |\n|---|---|---|---|\n";
  for (const auto& r : rows) {
    if (!r.flag) continue;
    std::string flag = "`--" + option_flag_name(r.flag);
    for (const char* c = r.value_name; c && *c; ++c) {  // a '|' of "SECONDS|inf" would end the cell
      if (c == r.value_name) flag += ' ';
      flag += *c == '|' ? std::string("\\|") : std::string(1, *c);
    }
    const std::string def = r.show ? r.show(defaults) : r.flag_default ? r.flag_default : "-";
    const std::string range =
        r.type == OptionType::boolean ? "no value" : option_range_text(r.type, r.range, r.choices);
    s += "| " + flag + "` | " + def + " | " + range + " | " + r.doc + " |\n";
  }
  return s;
}

}  // namespace wncs
