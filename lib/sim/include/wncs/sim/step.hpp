#pragma once
/// @file step.hpp
/// Step information of one simulated run, on the plant's samples y(kT) (k = 0..n-1, the set-point step
/// applied at t = 0 from y = 0), with the definitions of MATLAB's stepinfo (and of lib/freq's step_info,
/// which the tests use as the independent check): z = y / y_final with y_final the last sample,
/// - rise_time: from the first z >= 0.1 to the first z >= 0.9 (crossings interpolated between samples);
/// - settling_time: from 0 to the (interpolated) re-entry after the last sample with |z - 1| > band;
/// - overshoot_percent 100 max(0, max z - 1), undershoot_percent 100 max(0, -min z);
/// - peak = max |y| and peak_time its (first) time; steady_state_error = r - y_final.
/// Computed for every run, so the Monte Carlo summaries carry it too (lib/sim/loop.hpp).
#include <vector>

namespace wncs::sim {

struct StepMetrics {
  bool valid = false;    ///< false: y_final = 0 or not finite (no step to characterise); the rest is NaN
  double rise_time;      ///< s; NaN if z never reaches 0.9
  double settling_time;  ///< s; NaN if never valid
  double overshoot_percent, undershoot_percent;
  double peak, peak_time;     ///< peak_time in s
  double steady_state_error;  ///< r - y_final
  StepMetrics();
};

/// `y`: samples at t_k = k T; `band` in (0, 1) (the caller validates it).
StepMetrics step_metrics(const std::vector<double>& y, double T, double setpoint, double band);

}  // namespace wncs::sim
