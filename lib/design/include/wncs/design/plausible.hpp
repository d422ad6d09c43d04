#pragma once
/// @file plausible.hpp
/// The plausibility checks every caller runs before the work (the CLI's commands and the Python module): a unit
/// mistake (milliseconds typed as seconds) caught before it gives a quiet wrong answer. Each returns a one-line
/// description of the problem, or nullopt when the value is plausible; the caller refuses it or warns.
#include <optional>
#include <string>
#include <string_view>

#include "wncs/core/system.hpp"
#include "wncs/design/network.hpp"

namespace wncs::design {

/// The plant's rightmost pole, whether it integrates or is unstable, and its DC gain G(0) = num(0) / den(0)
/// (nullopt when it integrates): what the commands that design or run a loop on it say about it.
struct PlantCharacter {
  double rightmost = 0;           ///< the largest real part of a pole [1/s]
  bool unstable = false;          ///< a pole with a positive real part
  bool integrating = false;       ///< a pole at s = 0 (den(0) = 0)
  std::optional<double> dc_gain;  ///< G(0)
  /// "unstable (a pole at Re s = 0.5 1/s), DC gain G(0) = -2": for messages.
  std::string describe() const;
};
PlantCharacter plant_character(const System& sys);

/// The plant's slowest time constant 1/|p| over its nonzero poles [s] (0: none).
double slowest_time_constant(const System& sys);
/// T [s] more than 20 times the plant's slowest time constant (the sampled loop sees a settled plant each
/// period): `what` names the value ("sampling.T").
std::optional<std::string> implausible_sampling(const System& sys, double T, std::string_view what);
/// The delays of a run of `duration` s (simulate, Monte Carlo, analyze loop --delay): implausible_delays
/// against T and the plant's slowest time constant; delays not shorter than the run are left to the run's own
/// check (sim::validate), except a trace's.
std::optional<std::string> implausible_run_delays(const NetworkOptions& net, const System& sys, double duration);

}  // namespace wncs::design
