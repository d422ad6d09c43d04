#pragma once
/// @file stepinfo.hpp
/// Step-response characteristics as MATLAB's stepinfo (R2021b, with yinit) and python-control's step_info
/// define them, from samples y(t_k) of a response to a step applied at t_0 from the value y_init:
/// with span = y_final - y_init and z = (y - y_init)/span (the response normalised to rise from 0 to 1),
/// - RiseTime: from the first z >= 0.1 to the first z >= 0.9 (RiseTimeLimits 10-90 %);
/// - SettlingTime: from t_0 to the last time |z - 1| > band (SettlingTimeThreshold, default 2 %);
/// - SettlingMin / SettlingMax: min / max of y from the rise time's upper end on;
/// - Overshoot: 100 max(0, max z - 1) [%]; Undershoot: 100 max(0, -min z) [%];
/// - Peak: max |y|, PeakTime: its time (from t_0);
/// - SteadyStateValue: y_final; SteadyStateError: target - y_final (when a target, e.g. the set-point, is given).
/// Times are relative to t_0. `interpolate` (a continuous signal sampled) places the 10 %, 90 % and band
/// crossings by linear interpolation between samples; without it (a discrete-time signal, held between
/// samples, as stepinfo does for a discrete model) they are sample times.
#include <optional>
#include <vector>

namespace wncs::freq {

struct StepInfoOptions {
  double settling_band = 0.02;             ///< in (0, 1)
  double rise_low = 0.1, rise_high = 0.9;  ///< 0 <= low < high <= 1
  std::optional<double> y_final;           ///< default: the last sample
  double y_init = 0.0;                     ///< the value before the step (MATLAB's yinit, default 0)
  std::optional<double> target;            ///< for SteadyStateError (e.g. the set-point)
  bool interpolate = true;
};

struct StepInfo {
  std::optional<double> rise_time;      ///< nullopt: the response never reaches the 90 % level
  std::optional<double> settling_time;  ///< nullopt: still outside the band at the last sample
  std::optional<double> settling_min, settling_max;
  double overshoot = 0.0, undershoot = 0.0;  ///< [%]
  double peak = 0.0, peak_time = 0.0;
  double steady_state_value = 0.0;
  std::optional<double> steady_state_error;
};

/// Throws InputError for fewer than 2 samples, sizes that differ, times not increasing, non-finite
/// values, a bad option, or y_final == y_init (no step to characterise).
StepInfo step_info(const std::vector<double>& t, const std::vector<double>& y, const StepInfoOptions& opt = {});

}  // namespace wncs::freq
