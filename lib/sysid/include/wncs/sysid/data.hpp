#pragma once
/// @file data.hpp
/// Logged input/output data for identification: a CSV with a header line, comments (# ...) and blank
/// lines allowed, sampling possibly irregular. The input is taken as held between samples (ZOH):
/// u(t) = u_i for t_i <= t < t_{i+1}.
#include <cstddef>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace wncs::sysid {

/// Samples (t_i, u_i, y_i), times strictly increasing, every value finite.
struct IoData {
  std::vector<double> t;  ///< time [s], strictly increasing
  std::vector<double> u;  ///< input, held from t_i until t_{i+1}
  std::vector<double> y;  ///< measured output at t_i
  std::vector<int> line;  ///< source line of each sample (1-based), for messages
  std::string source;     ///< file name, for messages
  std::size_t size() const { return t.size(); }
};

/// Column names to read (header names, case-sensitive, surrounding spaces ignored).
struct CsvColumns {
  std::string time = "t";
  std::string input = "u";
  std::string output = "y";
};

/// Parse CSV text. Throws InputError naming `source:line` for: no header, a missing column, a field
/// that is not a number, NaN/inf, a time not after the previous one (non-monotone or duplicate),
/// fewer than 2 samples. Extra columns are ignored.
IoData read_csv(std::istream& in, const std::string& source, const CsvColumns& cols = {});
/// Read a CSV file (throws InputError when it cannot be opened).
IoData read_csv_file(const std::string& path, const CsvColumns& cols = {});

/// The plausibility check of the time column against the sampling period T [s] the model is for:
/// a median sampling interval 100 or more times T is a time column in ms read as seconds
/// (20 "seconds" between samples of a plant with a 0.26 s time constant fits G = 0.00416/(s + 0.00389)
/// at "98.8 %"). Returns a one-line description, or nullopt when plausible.
std::optional<std::string> check_sampling_interval(const IoData& d, double T);

/// A time window [start, stop] (inclusive); an empty window means "all samples".
struct Window {
  double start = -1e308;
  double stop = 1e308;
};

/// The window [start, stop] [s], checked: finite, stop > start (InputError naming `what`: the CLI's "--estimate",
/// Python's "estimate").
Window make_window(double start, double stop, std::string_view what);
/// "START:STOP" in seconds (durations with a unit accepted), as make_window checks it.
Window parse_window(const std::string& s, std::string_view what);

/// Index range [first, last) of the samples with start <= t <= stop.
struct IndexRange {
  std::size_t first = 0, last = 0;
  std::size_t size() const { return last - first; }
};
IndexRange select(const IoData& d, const Window& w);

}  // namespace wncs::sysid
