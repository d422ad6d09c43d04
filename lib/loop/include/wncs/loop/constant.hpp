#pragma once
/// @file constant.hpp
/// The loop of closed_loop.hpp under a constant round trip of d whole samples: closed-loop poles and
/// spectral radius per d, the first instability, and the map over (true delay d, model delay t_m).
#include <complex>
#include <optional>
#include <vector>

#include "wncs/loop/closed_loop.hpp"

namespace wncs::loop {

/// One constant delay.
struct DelayPoint {
  int d = 0;                                ///< round trip [samples]
  double tau = 0.0;                         ///< = d T [s]
  double tm = 0.0;                          ///< the model delay the predictor runs with [s] (after the runtime's clamp)
  double spectral_radius = 0.0;             ///< of the loop as it moves (ClosedLoop::at_rest left out)
  bool stable = false;                      ///< spectral_radius < 1
  std::vector<std::complex<double>> poles;  ///< closed-loop eigenvalues, decreasing modulus; then the at_rest ones
  int at_rest = 0;  ///< the last at_rest entries of `poles` start at rest and stay there (not in spectral_radius)
};

/// The model delay the runtime uses at a constant round trip of d samples: the estimator measures d T
/// (ceil(RTT / T) T: the plant's hold is part of the round trip), asp/dsp add `tm_error` [s] (clamped
/// to >= 0, then to [tm_min, tm_max]); csp: tm_fixed; none: 0.
double model_delay(const LoopModel& m, int d, double tm_error = 0.0);

/// Poles and spectral radius at round trip d and model delay tm [s].
DelayPoint analyze_delay(const LoopModel& m, int d, double tm, bool with_poles = true);

/// The first instability: the largest D such that every d in 0..D is stable (t_m from model_delay),
/// searched up to search_max samples; -1 when d = 0 is already unstable.
struct FirstInstability {
  int max_stable_delay_samples = -1;
  double max_stable_delay = 0.0;        ///< = max_stable_delay_samples T [s] (0 when -1)
  bool limited = false;                 ///< still stable at search_max
  std::vector<double> spectral_radius;  ///< for d = 0 .. the first unstable d (evidence)
};
FirstInstability first_instability(const LoopModel& m, double tm_error, int search_max);

/// The stable t_m interval at one d: the connected set of stable model delays containing the true one
/// (t_m = d T), edges refined by bisection between grid points; nullopt bounds when d T itself is unstable.
struct TmInterval {
  int d = 0;
  std::optional<double> tm_min, tm_max;
  bool at_grid_min = false, at_grid_max = false;  ///< the edge is the grid's end (the interval may be wider)
};
struct StabilityMap {
  std::vector<int> d;
  std::vector<double> tm;
  std::vector<std::vector<double>> spectral_radius;  ///< [i over d][j over tm]
  std::vector<TmInterval> intervals;                 ///< one per d
};
/// Requires asp, csp or dsp (the model delay is the map's second axis, taken as the runtime's t_m
/// before its clamp). tm ascending, >= 0.
StabilityMap stability_map(const LoopModel& m, const std::vector<int>& d, const std::vector<double>& tm);

}  // namespace wncs::loop
