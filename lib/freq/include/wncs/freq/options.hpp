#pragma once
/// @file options.hpp
/// The settings of `wncs analyze margins` as an option table (lib/core options.hpp): flags
/// only (the loop comes from [plant], [sampling], [controller]). It drives the flags, their --help and
/// docs/analysis.md's flag table.
#include <optional>
#include <span>
#include <string>

#include "wncs/core/options.hpp"
#include "wncs/core/pi_model.hpp"

namespace wncs::freq {

/// What `analyze margins` is asked besides the system.
struct MarginsSettings {
  bool allow_implausible = false;     ///< T much longer than the plant: a warning, not an error
  std::optional<std::string> plot;    ///< the Bode diagram's file
  PiModel model = PiModel::as_built;  ///< how the continuous loop reads Ki
};
/// Its rows, in --help order.
std::span<const OptionRow<MarginsSettings>> margins_option_table();

}  // namespace wncs::freq
