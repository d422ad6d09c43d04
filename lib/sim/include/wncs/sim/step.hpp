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
#include <cstddef>
#include <vector>

namespace wncs::sim {

struct StepMetrics {
  bool valid = false;    ///< false: y_final = 0 or not finite (no step to characterise); the rest is NaN
  double rise_time;      ///< s; NaN if z never reaches 0.9
  double settling_time;  ///< s; NaN if never valid
  double overshoot_percent, undershoot_percent;
  double peak, peak_time;     ///< peak_time in s
  double steady_state_error;  ///< r - y_final
  double y_final;             ///< the last sample
  StepMetrics();
};

/// `y`: samples at t_k = k T; `band` in (0, 1) (the caller validates it).
StepMetrics step_metrics(const std::vector<double>& y, double T, double setpoint, double band);

/// The same step information from the samples one at a time, without the trace: the result equals
/// step_metrics on the same samples bit for bit. Every quantity is relative to y_final, the last sample, known
/// only at the end, so it keeps the samples that may still decide one: the strict records of the running
/// maximum and minimum (the first passages of 10 % and 90 % are among them), and the samples above (below)
/// every later one (the last one outside the settling band is among them), each with its neighbour for the
/// interpolation. A run that settles with any noise keeps a handful of them; a monotone run keeps every sample.
class StepAccumulator {
 public:
  StepAccumulator(double T, double setpoint, double band) : T_(T), setpoint_(setpoint), band_(band) {}
  void add(double y);
  StepMetrics finish() const;
  std::size_t kept() const { return rise_max_.size() + rise_min_.size() + above_.size() + below_.size(); }

 private:
  struct Sample {
    std::size_t k;
    double y, neighbour;  ///< records: y[k - 1]; suffix extremes: y[k + 1]
  };
  double T_, setpoint_, band_;
  std::size_t n_ = 0, ipeak_ = 0;
  bool finite_ = true;
  double last_ = 0, ymax_ = 0, ymin_ = 0, peak_ = 0;
  std::vector<Sample> rise_max_, rise_min_;  ///< strict records of the running max / min, in time order
  std::vector<Sample> above_, below_;        ///< samples strictly above / below every later sample, in time order
};

}  // namespace wncs::sim
