#pragma once
/// @file plant_output.hpp
/// The plant output's name and unit for reports, plots and CSV headers: [plant] output and unit of the system file
/// ("temperature", "degC"), by default the paper's motor speed in revolutions per second. Kept beside System, not
/// in it: a name changes no computation.
#include <string>

#include "wncs/core/config.hpp"

namespace wncs {

struct PlantOutput {
  std::string name = "speed";
  std::string unit = "rps";
  bool from_file = false;  ///< [plant] output or unit given
  /// "speed [rps]", for axis labels and table rows.
  std::string label() const { return name + " [" + unit + "]"; }
};

/// [plant] output and unit: each 1 to 32 characters, a letter, digit, '_', '-', '/', '%', '.', an inner space or a
/// byte of a non-ASCII UTF-8 character ("degC", "°C"); never a comma, quote or control character (a CSV header
/// holds it). Throws InputError naming the key, file and line.
PlantOutput plant_output_from_config(const Config& cfg);

}  // namespace wncs
