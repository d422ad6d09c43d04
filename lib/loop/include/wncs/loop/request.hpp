#pragma once
/// @file request.hpp
/// What a caller asks of the loop's analyses (`wncs analyze loop`'s flags, wncs.loop's keywords), checked once
/// here for both: the predictor settings of the system file's [sim] (the keys simulate and design pi read), then
/// the caller's overrides with their cross-checks (--series applies to csp or asp, ...), the constant round
/// trips of a delay spec, and the jump-linear analysis' options. Messages name the argument as the caller
/// spells it (`ArgName`: the CLI's "--tm-error", Python's "tm_error").
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "wncs/core/config.hpp"
#include "wncs/core/system.hpp"
#include "wncs/loop/closed_loop.hpp"
#include "wncs/loop/jump.hpp"
#include "wncs/sim/loop.hpp"

namespace wncs::loop {

/// An argument's name in messages, given its flag's name without dashes ("tm-error").
using ArgName = std::function<std::string(std::string_view)>;
/// "--tm-error": the CLI's flags.
std::string flag_name(std::string_view arg);

/// The loop's predictor settings from a design's settings (sim::design_settings of the file, a scenario):
/// predictor, series, t_m clamps, fractional.
LoopOptions loop_options(const sim::SimOptions& o, const Config* cfg);

/// Overrides of the file's settings; unset: the file's.
struct LoopRequest {
  std::optional<std::string> predictor, series, model;
  std::optional<double> tm, tm_error, tm_max;  ///< s
  bool fractional = false;
};
struct LoopSettings {
  LoopOptions options;
  double tm_error = 0.0;  ///< s, asp/dsp: the model delay is the true round trip plus this
};
/// The file's settings: [sim] of the system file (sim::design_settings; without a [sim] predictor key the loop
/// has none). Throws InputError naming file:line for a bad [sim] value. `cfg` must outlive the result.
LoopOptions file_loop_options(const Config& cfg, const System& sys);
/// Then the request. Throws InputError for a setting that does not apply to the predictor or is out of range
/// (the CLI's usage errors).
LoopSettings loop_settings(LoopOptions file, const LoopRequest& req, const ArgName& name = flag_name);

/// Constant round trips [samples]: D (= 0:D), A:B or A:B:STEP; durations in seconds (0:0.6, 0:600ms:20ms: a
/// duration acts as d samples when it lies in ((d-1)T, dT]), or samples when the spec ends in "samples"
/// (0:30samples). Throws InputError naming `what`.
std::vector<int> parse_delays(std::string spec, double T, std::string_view what = "--delays");
/// Checks a list of round trips [samples] as parse_delays' results are: non-empty, each in [0, 100000].
void check_delays(const std::vector<int>& d, std::string_view what);

/// How far the first instability is searched [samples]: `given` (checked: [0, 5000]), else max(250, the last
/// round trip asked).
int search_max(const std::vector<int>& delays, std::optional<int> given, const ArgName& name = flag_name);
/// The model delays [s] of the (d, t_m) map: `given` (ascending from >= 0, at most 2000), else 0 to twice the
/// largest round trip (at least 4 T) in steps of T/2; at most 400000 (d, t_m) points. Throws InputError.
std::vector<double> map_grid(const std::vector<int>& delays, double T, const std::optional<std::vector<double>>& given,
                             const ArgName& name = flag_name);

/// The jump-linear analysis' options; unset: JumpOptions' defaults, the set-point the system's.
struct JumpRequest {
  std::optional<double> noise, cost_weights, setpoint, tm_initial;
  bool no_startup = false;
};
JumpOptions jump_options(const System& sys, const JumpRequest& req, const ArgName& name = flag_name);

/// The mean start-up wait E[D0] [samples] of a distribution with `start` (0 without).
double mean_start_wait(const RoundTripDistribution& dist);

/// "bounded:..." (the worst case over every sequence, switched.hpp), not a distribution.
bool is_bounded_delay(std::string_view spec);

}  // namespace wncs::loop
