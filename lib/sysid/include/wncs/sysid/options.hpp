#pragma once
/// @file options.hpp
/// The settings of `wncs sysid fit` as one option table (lib/core options.hpp: each option
/// once): for every setting its [sysid] key, its command-line flag, type, range or choices, help and docs text.
/// The table drives the [sysid] reader (fit_options_from_config), the flags and their --help
/// (cli/cmd_sysid_fit.cpp, cli/options.hpp), the one range check of each value (check_option_value: file exit 1
/// naming file:line, flag exit 2 naming the flag) and docs/sysid.md's key table (tests/sysid_test.cpp).
#include <span>

#include "wncs/core/options.hpp"
#include "wncs/sysid/fit.hpp"

namespace wncs::sysid {

/// The rows, in --help order.
std::span<const OptionRow<FitOptions>> fit_option_table();

}  // namespace wncs::sysid
