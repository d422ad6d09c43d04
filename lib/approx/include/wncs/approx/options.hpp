#pragma once
/// @file options.hpp
/// The settings of `wncs approx compare` and `wncs approx fit` as option tables (lib/core options.hpp):
/// flags only (the system file's [approx.series.NAME] are series, not settings), each row with its flag,
/// type, range, --help and docs text. The tables drive the flags, their --help, the one range check (a flag value
/// out of range: exit 2 naming the flag) and docs/approximations.md's flag tables.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "wncs/approx/compare.hpp"
#include "wncs/approx/fit.hpp"
#include "wncs/core/options.hpp"

namespace wncs::approx {

/// What `approx compare` is asked: the comparison and its plot.
struct CompareSettings {
  CompareOptions compare;           ///< delays, series, horizons, the average's grid
  std::optional<std::string> plot;  ///< plot file (.svg, .png, .pdf)
  double plot_tau = 1.0;            ///< s, > 0: the delay of the step-response panel
};
/// Its rows, in --help order.
std::span<const OptionRow<CompareSettings>> compare_option_table();

/// What `approx fit` is asked: the form, the delays of the comparison table and the plot.
struct FitSettings {
  FitOptions fit;                             ///< the form (--order N all-pass, or --general M,N)
  std::vector<double> taus{0.04, 0.24, 1.0};  ///< s, each >= 0: the comparison table's delays
  std::optional<std::string> plot;
  double plot_tau = 1.0;
};
/// Its rows, in --help order.
std::span<const OptionRow<FitSettings>> fit_option_table();

/// "pade(2,2)" contains a comma: the words of a --series list ("dfr, pade(2,2)") split at the commas, blanks
/// trimmed, empty words dropped, and a word re-joined with the next while its parentheses are open.
std::vector<std::string> split_series_list(std::string_view text);

}  // namespace wncs::approx
