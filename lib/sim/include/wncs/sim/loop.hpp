#pragma once
/// @file loop.hpp
/// The networked loop of Fig. 6 in software. Controller node: the lib/runtime C controller, event-driven
/// (one Algorithm 1 step per feedback arrival, estimator rules at its own ticks every T). Plant node:
/// time-driven every T: applies the last drive received, samples the speed, sends it back tagged with
/// the sequence number of the drive it applied. The plant is the continuous model integrated exactly
/// (discretize::PlantStepper: matrix exponential) between its ticks, the only instants its input changes
/// (plus its own dead time).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "wncs/core/config.hpp"
#include "wncs/core/system.hpp"
#include "wncs/design/design.hpp"
#include "wncs/runtime/adaptor.hpp"
#include "wncs/runtime/controller.h"
#include "wncs/sim/network.hpp"
#include "wncs/sim/step.hpp"

namespace wncs::sim {

// The predictor kinds are part of the design (lib/design); these names keep sim::PredictorKind working.
using design::predictor_from_name;
using design::predictor_name;
using design::PredictorKind;

/// The settings of a design and a run by name, as the [sim] table, a scenario and the flags give them
/// (the series is a name here; make_design resolves it once). Defaults: the paper's fig12 set-up (ASP
/// with DFR).
struct SimOptions {
  PredictorKind predictor = PredictorKind::asp;
  std::string series = "dfr";  ///< delay approximant of the predictor (approx::series_by_name)
  double tm_fixed = 0.06;      ///< s, CSP delay (Figs. 10-11), >= 0
  double tm_min = 0.0;         ///< s, ASP clamp of the estimate, >= 0
  double tm_max = 1.0;         ///< s, ASP clamp, >= tm_min; DSP: also the delay line, ceil(tm_max / T) samples
  bool fractional = false;     ///< DSP: interpolate m(k - t_m/T) linearly instead of rounding ([predictor] fractional)
  double tm_initial = 0.0;     ///< s, estimate before the first measurement (Table 1: 0)
  NetworkOptions network;
  design::Timing timing = design::Timing::per_arrival;  ///< when the controller steps ([sim] timing, --timing)
  double setpoint = 100.0;  ///< r (plant output units); simulate takes it from System unless overridden
  double duration = 20.0;   ///< s, (0, kMaxDuration], at most kMaxPeriods periods
  std::uint64_t seed = 1;
  int runs = 0;                 ///< Monte Carlo runs, [1, 1e6] (--runs); 0: the single run only
  unsigned threads = 0;         ///< Monte Carlo threads (--threads); 0: all cores
  bool record = true;           ///< keep the per-tick traces (off for Monte Carlo)
  bool record_events = false;   ///< keep the controller's send/recv/tick log (for `wncs estimate`)
  double settling_band = 0.02;  ///< step info's settling band, a fraction of the step, (0, 1) (--settling-band)
  double noise = 0.0;           ///< standard deviation of a white measurement noise on the speed the controller sees
  double outage_start = 0.0;  ///< s, --outage START:DURATION: the link carries nothing sent in [START, START+DURATION)
  double outage_duration = 0.0;  ///< s; 0: no outage
  double link_timeout = 0.0;     ///< s, [codegen] link_timeout of the nodes' fail-safe; 0: tm_max + 3 T
  double safe_drive = 0.0;       ///< [codegen] safe_drive: the plant's drive in its fail-safe state
};

/// What a run needs besides the Design.
struct RunOptions {
  double duration = 20.0;  ///< s, (0, kMaxDuration], at most kMaxPeriods periods
  std::uint64_t seed = 1;
  bool record = true;           ///< keep the per-tick traces (off for Monte Carlo)
  bool record_events = false;   ///< keep the controller's send/recv/tick log (for `wncs estimate`)
  double settling_band = 0.02;  ///< step info's settling band (step.hpp), (0, 1)
  /// Standard deviation of a white Gaussian measurement noise added to each sample the plant sends (the
  /// controller sees y + v; the metrics use the true y), >= 0; its own stream of the seed (the delays do not
  /// change with it).
  double noise = 0.0;
  /// A link outage (docs/simulation.md, "Link outage and the fail-safe"): every message sent in
  /// [outage_start, outage_start + outage_duration) is lost, in both directions; duration 0: none.
  double outage_start = 0.0, outage_duration = 0.0;
  /// The nodes' fail-safe, as the generated firmware runs it (docs/protocol.md, "Link loss"): the plant hears no
  /// drive for link_timeout [s] (0: tm_max + 3 T of the design) and applies safe_drive from its next sampling
  /// instant, acknowledging no drive, until the next drive arrives; the controller hears no feedback for
  /// link_timeout and skips the estimator's ticks (t_m frozen) until the next feedback.
  double link_timeout = 0.0;
  double safe_drive = 0.0;
};
RunOptions run_options(const SimOptions& o);

/// What a design takes from its system file besides the settings: the series by name (the user series
/// [approx.series.NAME] beside the built-in ones; empty: approx::series_by_name's built-in names) and
/// where each key is (design::Origin, for messages). make_design sees no Config.
struct DesignSource {
  std::function<approx::Approximant(std::string_view name)> series;
  design::Origin origin;
};
/// The DesignSource of a system file: its series and its key locations.
DesignSource design_source(const Config& cfg);

/// The design these settings describe for `sys`: the one place the recipe lives (the series is
/// resolved here, once, through `src.series`; the design's origin is `src.origin`). Throws InputError
/// for an unknown series.
design::Design make_design(const System& sys, const SimOptions& o, const DesignSource& src = {});

/// The design settings of a system file, the one recipe: [controller] setpoint of `sys`, then [sim]
/// over it. A command applies its scenario and flags to the result, then calls make_design.
SimOptions design_settings(const Config& cfg, const System& sys);

/// Read the [sim] table of a system file over `base` (the keys, types and ranges of sim_option_table,
/// options.hpp: predictor, series, tm_fixed, tm_min, tm_max, tm_initial, delay, loss, duplicate, duration,
/// seed) and [predictor] fractional (DSP), then tm_min <= tm_max. Throws InputError naming the key.
SimOptions sim_options_from_config(const Config& cfg, SimOptions base = {});

/// A named scenario of section 6 (RTT range and predictor): "fig10", "fig11", "fig12".
/// fig10: 0.03-0.13 s, ASP (CSP t_m = 0.06 behaves alike); fig11: 0.293-0.389 s, CSP t_m = 0.06 s;
/// fig12: 0.370-0.636 s, ASP with DFR. Throws InputError for another name.
SimOptions scenario(std::string_view name, SimOptions base = {});
std::vector<std::string> scenario_names();

/// Performance and verdicts of one run, computed on the plant's samples y(kT) and the controller's drives.
struct Metrics {
  double iae = 0;                ///< sum |r - y| T
  double ise = 0;                ///< sum (r - y)^2 T
  double overshoot_percent = 0;  ///< max(0, max y - r) / |r| * 100
  double settling_time = 0;      ///< s, last entry into the +-5 % band; = duration if it never stays in
  bool settled = false;
  double steady_state_error = 0;  ///< mean of r - y over the last 20 % of the run
  double duty_min_percent = 0;    ///< over the drives computed, in % of [drive_min, drive_max]
  double duty_max_percent = 0;
  double saturation_percent = 0;  ///< share of controller steps whose drive hit a limit
  double tail_peak_to_peak = 0;   ///< max - min of y over the last 25 % (evidence for the verdicts)
  double prev_peak_to_peak = 0;   ///< the same over the 25 % before it
  int tail_crossings = 0;         ///< crossings between r +- 2 % in the last half (evidence)
  bool oscillating = false;       ///< >= 4 crossings of the +-2 % band in the last half
  bool stable = false;            ///< tail peak-to-peak < 5 % of |r|, or shrinking (< 0.8 of the previous quarter)
  StepMetrics step;               ///< stepinfo of the run (step.hpp), at RunOptions::settling_band
};

/// Counters of one run.
struct Counters {
  std::uint64_t drives_sent = 0, drives_lost = 0, feedback_sent = 0, feedback_lost = 0;
  std::uint64_t drives_duplicated = 0, feedback_duplicated = 0;  ///< extra copies the network delivered
  std::uint64_t controller_steps = 0, ticks = 0;
  std::uint64_t outage_lost = 0;       ///< messages lost because they were sent during the outage
  std::uint64_t failsafe_entries = 0;  ///< times the plant entered its fail-safe (boot not counted)
  std::uint64_t frozen_ticks = 0;      ///< controller ticks skipped while it heard nothing (estimator frozen)
};

/// The bounds of one run: the work (periods, duration / T) and the duration, in s (a week). The memory does not
/// grow with them beyond the trace's kTraceRows rows: the metrics and the step information are running sums
/// and extremes (StepAccumulator), the network holds only the messages in flight. The event log keeps every event
/// (about 3 per period, 24 bytes each): at most kMaxEventPeriods periods.
inline constexpr double kMaxPeriods = 5e6;
inline constexpr double kMaxDuration = 604800;
inline constexpr double kMaxEventPeriods = 5e5;
/// The trace keeps at most this many rows (an hour at T = 20 ms is 180001 periods: every one of them).
inline constexpr std::size_t kTraceRows = 200000;
/// The trace's stride for a run of `periods` samples: ceil(periods / kTraceRows) (1 up to kTraceRows).
std::size_t trace_stride(long periods);

/// Per-tick traces (plant samples and the controller's view at the same instants): the samples k = 0, every,
/// 2 every, ... of the run (every = trace_stride(periods): 1, all of them, up to kTraceRows periods).
struct Trace {
  std::vector<double> t, y, setpoint, drive_percent, rtt, tm;  ///< rtt: last measured RTT [s]; tm [s]
  std::size_t every = 1;                                       ///< the stride: a row every `every` periods
};

/// One controller event for the `wncs estimate` log: t [ms], "send" | "recv" | "tick", seq (-1 = none).
struct LogEvent {
  double t_ms;
  const char* event;
  long seq;
};

struct SimResult {
  Metrics metrics;
  Counters counters;
  Trace trace;
  std::vector<LogEvent> events;
  std::string predictor, series, network;  ///< what ran, for reports
  int runtime_status = 0;                  ///< wncs_ctrl_init's return (0 = configuration accepted)
};

using runtime::tau_table;

/// Simulate one run (deterministic for a given seed). Throws InputError for invalid options.
SimResult simulate(const design::Design& d, const RunOptions& run);

/// Median / p95 of one metric over the runs where it is defined (`count` of them; all NaN if none).
struct Distribution {
  double median = 0, p95 = 0, min = 0, max = 0;
  int count = 0;
};
/// The step information (StepMetrics) over the runs: each quantity over the runs where it is defined
/// (rise_time: the runs that reached 90 %; all: the runs with a step, y_final != 0).
struct StepSummary {
  double settling_band = 0.02;
  Distribution rise_time, settling_time, overshoot_percent, undershoot_percent, peak, peak_time, steady_state_error;
};
struct MonteCarloResult {
  int runs = 0;
  unsigned threads = 1;
  double stable_share = 0, oscillating_share = 0;
  Distribution iae, ise, overshoot_percent, settling_time, steady_state_error, duty_min_percent, duty_max_percent,
      saturation_percent;
  StepSummary step;
  std::vector<Metrics> per_run;  ///< in run order
};

/// `runs` independent runs, run i seeded with mix_seed(run.seed, i), spread over `threads` std::threads
/// (0 = hardware concurrency). The result does not depend on the thread count. runs in [1, 1e6].
/// `progress` (may be empty) is called with (runs done, runs) on the calling thread only, after each run
/// that thread completes (the caller shows it; libraries never print).
using ProgressFn = std::function<void(int done, int total)>;
MonteCarloResult monte_carlo(const design::Design& d, const RunOptions& run, int runs, unsigned threads = 0,
                             const ProgressFn& progress = {});

/// Nearest-rank percentile p in [0, 100] of a sample (sorted copy); NaN for an empty sample.
double percentile(std::vector<double> v, double p);

}  // namespace wncs::sim
