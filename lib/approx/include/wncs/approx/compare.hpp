#pragma once
/// @file compare.hpp
/// Table 3 of the paper recomputed with the exact ISE (ise.hpp): every series at every delay, the
/// paper's published value beside each cell, an average over a delay grid, and the ranking
/// (`wncs approx compare`).
#include <optional>
#include <string>
#include <vector>

#include "wncs/approx/ise.hpp"
#include "wncs/approx/series.hpp"

namespace wncs::approx {

/// The paper's Table 3 as published (ISE at tau = 0.04, 0.24, 1 s and the "Average ISE" column).
/// Names are ours ("marshall", "laguerre"); the paper spells them "Marshal", "Laguare".
struct PaperRow {
  std::string name;
  double tau004, tau024, tau1, average;
};
const std::vector<PaperRow>& table3();
/// The published value of `name` at `tau` (within 1e-9), or nullopt.
std::optional<double> paper_ise(std::string_view name, double tau);
/// The published "Average ISE" of `name`, or nullopt.
std::optional<double> paper_average(std::string_view name);

/// Options of the comparison. Defaults: Table 3's delays, the six series of Table 2, infinite horizon,
/// the average taken over the same delays as the columns.
struct CompareOptions {
  std::vector<double> taus{0.04, 0.24, 1.0};  ///< each >= 0 [s], at least one
  std::vector<std::string> series;            ///< names for series_by_name; empty = Table 2
  IseOptions ise;                             ///< horizon (default inf) and the fallback horizon
  std::vector<double> average_taus;           ///< the grid of the average; empty = taus
};

struct CompareCell {
  double tau = 0.0;
  IseResult ise;
  std::optional<double> paper;  ///< Table 3's value at this tau, when there is one
  std::optional<double> ratio;  ///< exact / paper (the finite-horizon value when the infinite one does not exist)
};

struct CompareRow {
  Approximant approximant;
  Analysis analysis;
  std::vector<CompareCell> cells;
  std::optional<double> average;         ///< mean ISE over average_taus; nullopt if any value is missing
  std::optional<double> average_finite;  ///< when average is nullopt: the mean of the fallback-horizon values
  std::optional<double> paper_average;   ///< Table 3's "Average ISE"
  int rank = 0;                          ///< 1 = smallest average; series without an average rank last
  std::optional<int> paper_rank;         ///< rank by the paper's average among the compared series that have one
  std::optional<double> wtau_5deg;       ///< phase bandwidth: w tau where |phase error| reaches 5 degrees
};

struct CompareResult {
  std::vector<double> taus, average_taus;
  std::vector<CompareRow> rows;  ///< in the order asked
  bool ranking_differs = false;  ///< the exact ranking of the paper's series differs from the paper's
};

/// Compute the comparison. Throws InputError for a negative delay, an unknown series, a bad horizon.
CompareResult compare(const CompareOptions& opt, const Config* cfg = nullptr);

}  // namespace wncs::approx
