#pragma once
// What the plant is, for the commands that design or run a loop on it (design pi, simulate).
#include <optional>
#include <string>

#include "wncs/core/system.hpp"

namespace wncs::cli {

/// The plant's rightmost pole, whether it integrates or is unstable, and its DC gain G(0) = num(0) / den(0)
/// (nullopt when it integrates).
struct PlantCharacter {
  double rightmost = 0;           ///< the largest real part of a pole [1/s]
  bool unstable = false;          ///< a pole with a positive real part
  bool integrating = false;       ///< a pole at s = 0 (den(0) = 0)
  std::optional<double> dc_gain;  ///< G(0)
  /// "unstable (a pole at Re s = 0.5 1/s), DC gain G(0) = -2": for messages.
  std::string describe() const;
};
PlantCharacter plant_character(const System& sys);

}  // namespace wncs::cli
