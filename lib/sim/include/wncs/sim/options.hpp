#pragma once
/// @file options.hpp
/// The settings of `wncs simulate` and `wncs estimate` as option tables (lib/core options.hpp): the
/// [sim] keys, [predictor] fractional and the run's flags, each with its flag, type, range, help and docs text. It
/// drives sim_options_from_config, simulate's flags and --help, the range check of every value (file: exit 1 naming
/// file:line; flag: exit 2 naming the flag) and docs/simulation.md's key tables.
#include <optional>
#include <span>

#include "wncs/core/options.hpp"
#include "wncs/sim/estimate.hpp"
#include "wncs/sim/loop.hpp"

namespace wncs::sim {

/// The rows, in --help order.
std::span<const OptionRow<SimOptions>> sim_option_table();

/// The settings of `wncs estimate` (the replay of an event log through the estimator).
struct ReplayOptions {
  double T = 0.02;               ///< s, (0, 60]; the command starts from [sampling] T
  double tm_initial = 0.0;       ///< s, [0, 3600], t_m before the first measurement (Table 1: 0)
  std::optional<TimeUnit> unit;  ///< of a bare `t` column (nullopt: seconds)
};
/// Its option table (flags only: the log's settings are not in the system file), in --help order.
std::span<const OptionRow<ReplayOptions>> replay_option_table();

}  // namespace wncs::sim
