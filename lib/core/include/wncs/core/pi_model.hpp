#pragma once
/// @file pi_model.hpp
/// How a continuous-time analysis (roots, critical delay, margins, the design's abscissa) reads the PI gains of
/// eq. (3). Ki is a gain per sample: u(n) = Kp e(n) + Ki sum_{i<n} e(i) adds Ki e(i) once every period T, so the
/// continuous-time controller the boards run is Kp + (Ki/T)/s. The paper's section 5 writes Gc(s) = Kp + Ki/s with
/// the same numbers (eq. (15), DDE (16)): a reproduction, never a default.
#include <optional>
#include <string_view>

#include "wncs/core/system.hpp"

namespace wncs {

enum class PiModel {
  as_built,          ///< Gc(s) = Kp + (Ki/T)/s: eq. (3) adds Ki e(i) once per period T, as the boards do
  dde16_as_printed,  ///< Gc(s) = Kp + Ki/s: eq. (15) and DDE (16) as printed (Ki read per second)
};

/// The integral gain per second ki_c of Gc(s) = Kp + ki_c/s under `model`: Ki/T (as built) or Ki (as printed).
double continuous_ki(const System& sys, PiModel model);
/// "as-built", "dde16-as-printed": the names of --model.
const char* pi_model_name(PiModel model);
/// The model named `name` (a --model value); nullopt for any other text.
std::optional<PiModel> pi_model_from_name(std::string_view name);

/// The --model row's texts (analyze roots, tcrit, margins).
inline constexpr const char* kPiModelChoices = "as-built, dde16-as-printed";
inline constexpr const char* kPiModelHelp =
    "continuous model of the PI: as-built = Kp + (Ki/T)/s, the controller the boards run (eq. (3) adds Ki e(i) "
    "every period); dde16-as-printed = Kp + Ki/s, eq. (15)/DDE (16) as the paper prints it (Ki read per second)";
inline constexpr const char* kPiModelDoc =
    "continuous model of the PI: `as-built` Kp + (Ki/T)/s (the boards' eq. (3)); `dde16-as-printed` Kp + Ki/s "
    "(the paper's DDE (16), a reproduction)";

}  // namespace wncs
