#pragma once
/// @file options.hpp
/// The settings of `wncs sysid fit` as one table (issue 10 item 5: each option once): for every setting
/// its [sysid] key, its command-line flag, type, range or choices, and help text. The table drives the
/// [sysid] reader (fit_options_from_config), the flags and their --help (cli/cmd_sysid_fit.cpp) and the
/// one range check of each value (check_range); docs/sysid.md's key table lists the same rows.
#include <span>
#include <string>

#include "wncs/sysid/fit.hpp"

namespace wncs::sysid {

struct FitOptionSpec {
  enum class Type {
    choice,   ///< a name, parsed by `set`; [sysid] string, flag with a value
    boolean,  ///< [sysid] true/false; the flag (no value) sets the opposite of the default (--no-offset)
    integer,  ///< [sysid] integer, flag with a value, in [lo, hi]
  };
  const char* key;   ///< [sysid] key
  const char* flag;  ///< boost spelling ("model,m"); nullptr: a file key only
  Type type;
  const char* value_name;                        ///< shown in --help ("MODEL"); nullptr for a boolean flag
  const char* choices;                           ///< choice: the names, for messages
  double lo, hi;                                 ///< integer: the range
  const char* help;                              ///< --help text of the flag
  void (*set)(FitOptions&, const std::string&);  ///< choice: parse and store (throws InputError)
  bool FitOptions::*boolean_member;
  int FitOptions::*integer_member;
};

/// The rows, in --help order.
std::span<const FitOptionSpec> fit_option_table();

/// The flag's long name ("model" of "model,m").
std::string flag_name(const FitOptionSpec& s);

/// Throws InputError "<what> must be in [lo, hi], got v" unless v is in the row's range (integer rows).
void check_range(const FitOptionSpec& s, long long v, const std::string& what);

}  // namespace wncs::sysid
