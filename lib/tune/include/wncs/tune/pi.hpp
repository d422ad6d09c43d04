#pragma once
/// @file pi.hpp
/// PI tuning of the loop of Fig. 6: Kp and Ki of eq. (3) chosen by NLopt (derivative-free
/// SBPLX in log-gain coordinates, the paper's gains and seeded random points as starts) for one of
///  - delay_margin: the largest stable constant round trip of the sampled loop with its predictor
///    (lib/loop's first instability), made continuous as D + 1 / rho(D + 1) (D the largest stable delay in
///    samples, rho the spectral radius one sample beyond), subject to a nominal step cost (constant
///    round trip 0) no larger than the reference gains' times (1 + cost_slack): without that constraint
///    the margin grows without bound as the gains go to zero;
///  - cost: the expected step cost J of the jump-linear loop under the random delay (lib/loop's
///    analyze_jump), subject to mean-square stability;
///  - iae: the median IAE of `runs` Monte Carlo runs of the full nonlinear loop (lib/sim: clamps and
///    estimator included), common random numbers (the same seeds for every candidate);
///  - abscissa: the spectral abscissa of DDE (15)-(16) at the delay `tau` (the loop without predictor, eq. 14;
///    abscissa.hpp), as TDS-CONTROL and HIFOO design: nonsmooth where the rightmost root changes, which
///    SBPLX (derivative-free) with restarts copes with; feasible when the designed DDE is stable.
/// Gain bounds, the drive range (the first drive of the step, Kp r, must fit in [drive_min, drive_max]; an option,
/// TuneOptions::drive_bound) and
/// the integral clamp (Ki i_thres must reach the drive u_ss = r / G(0) that holds the set-point) bound the
/// search. Deterministic for a given seed.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "wncs/core/system.hpp"
#include "wncs/design/design.hpp"
#include "wncs/loop/closed_loop.hpp"
#include "wncs/loop/jump.hpp"
#include "wncs/tune/abscissa.hpp"

namespace wncs::tune {

enum class Objective { delay_margin, cost, iae, abscissa };
/// "delay-margin", "cost", "iae", "abscissa"; throws InputError naming `what`.
Objective objective_from_name(const std::string& name, const std::string& what = "--objective");
std::string objective_name(Objective o);

struct TuneOptions {
  Objective objective = Objective::cost;
  loop::LoopOptions loop;             ///< predictor, series, t_m settings (lib/loop's model)
  std::optional<design::Design> sim;  ///< the design simulated (iae objective and the check): its gains are replaced
  std::optional<loop::RoundTripDistribution> delay;  ///< cost: the random round trip (required)
  double tm_initial = 0.0;  ///< cost: the estimator's t_m before the first measurement (the jump model's start-up)
  double rho = 0.0;         ///< cost weight of the drive deviation
  double setpoint = 100.0;  ///< step size r
  double kp_min = 0.01, kp_max = 10.0, ki_min = 1e-4, ki_max = 2.0;  ///< gain bounds (> 0)
  /// The drive range's hard bound on Kp: the step's first drive Kp |r| <= drive_max (the linear figures then hold
  /// from the first step). false: no bound (a saturated start; the simulations keep the drive clamp).
  bool drive_bound = true;
  double cost_slack = 0.25;  ///< delay_margin: nominal cost <= reference (1 + slack)
  int search_max = 0;        ///< samples searched for the first instability (0: 3 x the reference
                             ///< gains' margin + 10, so that tiny gains do not scan far)
  int starts = 3;            ///< NLopt starts (the reference gains first)
  int max_evals = 40;        ///< per start
  std::uint64_t seed = 1;    ///< random starts; the iae objective's runs
  int runs = 40;             ///< iae: Monte Carlo runs per evaluation
  double duration = 20.0;    ///< iae: s per run
  /// When > 0: the median overshoot [%] of `runs` simulations (the iae objective's runs, the same seeds)
  /// must not exceed it, for any objective (needs `sim`).
  double max_overshoot = 0.0;
  double tau =
      0.2;  ///< abscissa (objective and figure): the network delay of DDE (15)-(16) [s], plus the plant's dead time
  /// Called after every evaluation with (evaluations so far, the budget starts x max_evals, best objective so far).
  std::function<void(int, int, double)> progress;
};

/// Every figure of one pair of gains.
struct Figures {
  double kp = 0, ki = 0;
  int margin_samples = -1;        ///< largest stable constant round trip [samples] (-1: unstable at 0)
  double margin = 0;              ///< = margin_samples T [s]
  bool margin_limited = false;    ///< stable up to search_max
  double nominal_cost = 0;        ///< step cost of the delay-free loop (round trip 0, no predictor; E sum e^2 T)
  bool has_delay = false;         ///< the random-delay figures below are set
  double ms_spectral_radius = 0;  ///< under the random delay
  bool ms_stable = false;
  double cost = 0;            ///< expected step cost J under the random delay (NaN if not ms stable)
  bool has_abscissa = false;  ///< the abscissa below is set (the loop DDE exists: not a neutral plant)
  AbscissaFigure abscissa;    ///< of DDE (15)-(16) at TuneOptions::tau
  double objective = 0;       ///< the value minimised (for reports)
};

struct TuneResult {
  Figures reference, designed;
  int evaluations = 0;
  std::string algorithm, termination;
  double kp_max_drive = 0;      ///< the drive range's bound on Kp, drive_max / |r| (a bound only with drive_bound)
  double kp_hi = 0, ki_lo = 0;  ///< the search box's effective upper Kp and lower Ki (after the bounds above)
  double ki_min_integral = 0;   ///< the integral clamp's bound on Ki, u_ss / i_thres (0: none)
  bool feasible = false;
};

/// The figures of (kp, ki) for the options' loop (no Monte Carlo).
Figures evaluate(const System& sys, const TuneOptions& opt, double kp, double ki);

/// Tune from the reference gains sys.pi. `feasible` is false when no candidate met the requirements in the
/// bounds (mean-square stable for cost, stable at round trip 0 and within the nominal cost for
/// delay_margin, stable in every run for iae, a stable DDE for abscissa): the command's exit 3. Throws InputError for
/// bad options.
TuneResult tune_pi(const System& sys, const TuneOptions& opt);

/// The system file text with [controller] kp and ki replaced (other lines, comments and sections kept;
/// the replaced lines carry `comment`). Throws InputError when the text has no [controller] kp/ki keys.
std::string replace_gains(const std::string& toml_text, double kp, double ki, const std::string& comment);

}  // namespace wncs::tune
