#pragma once
/// @file system.hpp
/// The shared description of a networked loop: plant, sampling, PI controller and actuator
/// (paper sections 2 and 7). Module-specific sections ([network], [dde], [approx], [sim] ...)
/// are read by their modules from the same Config.
#include <string>

#include "wncs/core/config.hpp"
#include "wncs/core/transfer_function.hpp"

namespace wncs {

/// The plant model: G(s) e^{-theta s}. Paper eq. (1): G(s) = 4.159/(s + 3.888), theta = 0.
struct Plant {
  TransferFunction tf;     ///< strictly proper, den(0) != 0 not required (integrators allowed)
  double dead_time = 0.0;  ///< theta >= 0 [s], the plant's own dead time (not the network's)
};

/// The PI controller of eq. (3) and Algorithm 1:
/// u(n) = Kp e(n) + Ki sum_{i<n} e(i), integral sum clamped at +-i_thres, drive clamped to [drive_min, drive_max].
/// For the continuous analysis of section 5 the paper uses Gc(s) = Kp + Ki/s with the same numbers (eq. 15).
struct PiController {
  double kp = 1.69;
  double ki = 0.1488;
  double i_thres = 1714.0;  ///< clamp of the integral sum (Algorithm 1, line 13)
  double drive_min = 0.0;   ///< 8-bit PWM range (Algorithm 1, line 12)
  double drive_max = 255.0;
  double setpoint = 100.0;  ///< r, in the plant output's units
};

struct System {
  Plant plant;
  double T = 0.02;  ///< sampling period [s], > 0
  PiController pi;
  std::string source;  ///< where it came from, for messages
};

/// Read [plant], [sampling] and [controller] from a config, validating every value.
/// Keys: plant.num, plant.den (descending powers of s), plant.dead_time; sampling.T;
/// controller.kp, ki, i_thres, drive_min, drive_max, setpoint. Instead of num/den the plant may be
/// given as SISO state space plant.A (rows), B, C (vectors), D (number, default 0), converted exactly
/// (wncs/core/state_space.hpp). The plant must be strictly proper unless allow_biproper (then proper:
/// `discretize plant` accepts a direct feed-through, the loop analyses do not).
System system_from_config(const Config& cfg, bool allow_biproper = false);

}  // namespace wncs
