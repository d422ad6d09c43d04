#pragma once
/// @file request.hpp
/// What a caller asks of the PI design (`wncs design pi`'s flags, wncs.design.tune_pi's keywords), checked once
/// here for both: the system file's [sim] (the keys simulate reads), a scenario, then the overrides with their
/// ranges and cross-checks; the plant refused when no PI with positive gains can hold its set-point; and the
/// simulate check of both gain pairs with the same seeds. Messages name the argument as the caller spells it
/// (loop::ArgName: "--cost-weights", "cost_weights").
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "wncs/core/config.hpp"
#include "wncs/core/system.hpp"
#include "wncs/design/plausible.hpp"
#include "wncs/loop/request.hpp"
#include "wncs/sim/defaults.hpp"
#include "wncs/sim/loop.hpp"
#include "wncs/tune/pi.hpp"

namespace wncs::tune {

/// Overrides; unset: the file's settings and TuneOptions' defaults.
struct PiRequest {
  std::optional<std::string> objective, scenario, predictor, series, delay;
  std::optional<double> tm, tm_max, setpoint, cost_weights, cost_slack, max_overshoot, tau;  ///< tm, tm_max, tau: s
  std::optional<std::pair<double, double>> kp_range, ki_range;
  std::optional<int> starts, max_evals, iae_runs, runs;
  std::optional<std::uint64_t> seed;
  std::optional<double> loss;   ///< loss probability per message and direction, [0, 1]
  bool no_drive_bound = false;  ///< lift Kp |r| <= drive_max (TuneOptions::drive_bound)
  /// A user's system file (not the built-in paper system): what it leaves open comes from its loop
  /// (sim/defaults.hpp: the runs' duration, csp's t_m) and the abscissa sits at the delay's largest round trip.
  bool user_file = false;
};

struct PiSettings {
  sim::SimOptions sim;      ///< the runs' settings (predictor, network, set-point, seed, duration)
  bool have_delay = false;  ///< a random round trip was given (file, scenario or request)
  TuneOptions tune;         ///< its `loop.config` points into the Config given
  int runs = 200;           ///< of the simulate check, per gain pair
  design::PlantCharacter plant;
  sim::OpenSettings open;       ///< what the file left open (none for the built-in paper system or a scenario)
  sim::DurationBasis duration;  ///< the runs' duration from the loop's time scale (seconds 0: not open)
  bool tau_given = false, loss_given = false;
  std::string tau_from;  ///< where the abscissa's tau came from, for the report
};

/// The settings asked for, over the file's (`file`: sim::design_settings of `cfg`). Throws InputError for a
/// setting out of range or that does not apply (the CLI's usage errors). `cfg` must outlive the result.
PiSettings pi_settings(const Config& cfg, sim::SimOptions file, const PiRequest& req,
                       const loop::ArgName& name = loop::flag_name);
/// Then what the settings mean for this plant: the plant refused when no PI with Kp, Ki > 0 holds its set-point
/// (refuse_unreachable, `plant`), the random round trip's distribution (`tune.delay`: InputError for a link
/// the jump-linear model does not take), the design simulated (`tune.sim`).
void complete(PiSettings& s, const Config& cfg, const System& sys);

/// What a PI with Kp, Ki > 0 cannot do: a stable plant with a negative DC gain (positive feedback), or a set-point
/// whose holding drive u_ss = r / G(0) lies outside the drive range: InputError saying so. An unstable plant whose
/// set-point is reachable is designed (the searches keep only stabilising gains): plant.unstable says so.
design::PlantCharacter refuse_unreachable(const System& sys, double r);

/// Why no gains were found (TuneResult::feasible false; the CLI's exit 3): "no gains in Kp [a, b], Ki [c, d] meet
/// the cost requirements (mean-square stable under the delay; 120 evaluations)".
std::string infeasible_message(const TuneOptions& t, const TuneResult& r);

/// The simulate check of one gain pair: `runs` runs of the design with (kp, ki), the seeds of `run`.
sim::MonteCarloResult check_gains(design::Design d, double kp, double ki, const sim::RunOptions& run, int runs);

/// The check's run settings: the design's duration and seed, no traces.
sim::RunOptions check_run_options(const PiSettings& s);

}  // namespace wncs::tune
