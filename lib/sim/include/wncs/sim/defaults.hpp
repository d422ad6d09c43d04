#pragma once
/// @file defaults.hpp
/// The settings a user's system file leaves open, from the user's loop rather than the paper's motor: the
/// simulated time from the loop's own time scale (a plant with a 40 s time constant had not settled in the
/// paper's 20 s while the verdict said stable) and the CSP's fixed model delay from the file's network (not the
/// paper's 0.06 s). The built-in paper system keeps the paper's values.
#include "wncs/core/config.hpp"
#include "wncs/design/design.hpp"
#include "wncs/sim/loop.hpp"

namespace wncs::sim {

/// The duration and what it came from, for the output's statement of it.
struct DurationBasis {
  double seconds = 0;              ///< the duration [s], in [100 T, min(3600, 1e6 T)]
  double tau_cl = 0;               ///< s, slowest closed-loop time constant (see default_duration)
  bool closed_loop_stable = true;  ///< false: tau_cl is the plant's slowest time constant (or 10 T) instead
  double largest_delay = 0;        ///< s, the network's largest round trip plus the plant's dead time
};

/// 10 tau_cl + 10 x the largest delay, rounded up to two significant digits and bounded to [100 T, min(3600 s,
/// 1e6 T)]. tau_cl = 1 / min |Re p| over the roots p of s den(s) + (Kp s + Ki/T) num(s): the continuous loop as
/// built (the PI of eq. (3), Kp + (Ki/T)/s) without delay; when a root has Re p >= 0 (the loop is unstable
/// without delay) the plant's slowest time constant, at least 10 T. The largest round trip: rtt_max (uniform,
/// constant), burst_max (bursty), the largest forward + backward (trace).
DurationBasis default_duration(const System& sys, const design::NetworkOptions& network);

/// The largest round trip of a network [s]: rtt_max (uniform), the RTT (constant), max(rtt_max, burst_max)
/// (bursty), the largest forward + backward (trace).
double largest_round_trip(const design::NetworkOptions& network);

/// The mean round trip of a network [s]: (rtt_min + rtt_max) / 2 (uniform, bursty's good state), the RTT
/// (constant), the mean forward + backward (trace).
double mean_round_trip(const design::NetworkOptions& network);

/// Which settings the system file left open (the key absent from [sim]). Every one false for the built-in
/// paper system, whose open settings are the paper's (20 s runs, t_m = 0.06 s, the fig10 link).
struct OpenSettings {
  bool duration = false;  ///< [sim] duration
  bool tm_fixed = false;  ///< [sim] tm_fixed
  bool delay = false;     ///< [sim] delay (the network is the default link, uniform:0.03:0.13 s)
};
/// The open settings of a system file; `user_file` false (the built-in paper system): none.
OpenSettings open_settings(const Config& cfg, bool user_file);

/// Fill the open settings from the loop, after the file, a scenario and the flags (a command clears what a flag
/// or a scenario gave): duration = default_duration(sys, o.network).seconds, tm_fixed = mean_round_trip(o.network).
/// Returns the duration's basis (seconds 0 when the duration was not open).
DurationBasis fill_open_settings(SimOptions& o, const System& sys, const OpenSettings& open);

}  // namespace wncs::sim
