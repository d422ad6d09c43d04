#pragma once
/// @file pi_loop.hpp
/// The loop without predictor and its margins, as `wncs analyze margins` and wncs.freq.margins report them:
/// continuous L(s) = (Kp + Ki_c/s) G(s) e^{-theta s} (Ki_c per PiModel: the PI the boards run, Ki/T per second,
/// or DDE (16) as printed) and sampled L(z) = (Kp + Ki/(z - 1)) G(z) (ZOH G(z), the PI of eq. (3)), with the
/// closed loop's stability without extra delay.
#include <optional>

#include "wncs/core/pi_model.hpp"
#include "wncs/core/system.hpp"
#include "wncs/discretize/plant.hpp"
#include "wncs/freq/margins.hpp"

namespace wncs::freq {

struct PiLoopMargins {
  System sys;
  PiModel model = PiModel::as_built;
  double ki_c = 0.0;  ///< the continuous loop's integral gain per second
  TransferFunction Lc;
  Margins mc;
  discretize::DiscreteTf g, Ld;  ///< the ZOH plant and the sampled loop
  Margins md;
  std::optional<bool> stable_c;  ///< nullopt with a dead time
  bool stable_d = false;
};

/// Both loops and their margins. Throws InputError as pi_loop and discretize_plant do.
PiLoopMargins pi_loop_margins(const System& sys, PiModel model);

/// Closed-loop stability of 1 + L = 0 without extra delay: the roots of den + num in the open left half-plane
/// (nullopt with a dead time: a DDE, lib/tds decides it), or in z inside the unit circle.
std::optional<bool> closed_loop_stable(const TransferFunction& L, double dead_time);
bool closed_loop_stable(const discretize::DiscreteTf& L);

}  // namespace wncs::freq
