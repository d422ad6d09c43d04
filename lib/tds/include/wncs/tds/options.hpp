#pragma once
/// @file options.hpp
/// The settings of `wncs analyze roots` and `wncs analyze tcrit` as option tables (lib/core options.hpp):
/// flags only (the system file's [dde] holds matrices, read by dde_from_config), each row with its flag,
/// type, range, --help and docs text. The tables drive the flags, their --help, the one range check (a flag value
/// out of range: exit 2 naming the flag) and docs/analysis.md's flag tables.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "wncs/core/options.hpp"
#include "wncs/tds/crossing.hpp"
#include "wncs/tds/roots.hpp"

namespace wncs::tds {

/// What `analyze roots` is asked: one delay or a grid, the root search, the sweep's threads, the plot.
struct RootsSettings {
  RootsOptions roots;                        ///< count, order, path (the flags set these three)
  std::optional<double> tau;                 ///< s, >= 0: one delay (nullopt: the [dde] delays, or 0.2 s)
  std::optional<std::vector<double>> sweep;  ///< s, each >= 0: a delay grid
  int threads = 2;                           ///< a sweep's worker threads, [1, 64]
  bool quiet = false;                        ///< no progress line
  std::optional<std::string> plot;
};
/// Its rows, in --help order.
std::span<const OptionRow<RootsSettings>> roots_option_table();

/// What `analyze tcrit` is asked: the crossings' bound and the design requirement.
struct TcritSettings {
  double max_tau = 2.0;                 ///< s, (0, 1e6]: crossings listed for delays in [0, max_tau]
  std::optional<double> require_tcrit;  ///< s, > 0: exit 3 when t_crit is below it
};
/// Its rows, in --help order.
std::span<const OptionRow<TcritSettings>> tcrit_option_table();

}  // namespace wncs::tds
