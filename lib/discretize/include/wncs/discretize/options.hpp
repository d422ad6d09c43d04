#pragma once
/// @file options.hpp
/// The settings of `wncs discretize predictor` as one option table (lib/core options.hpp): the
/// [predictor] keys it reads (series, series_method, plant_method, ghat_num, ghat_den, c_prefix) and its flags,
/// each with its type, range or choices, --help and docs text. The table drives the [predictor] reader
/// (predictor_settings_from_config), the flags, their --help, the one range check (file: exit 1 naming file:line;
/// flag: exit 2 naming the flag) and docs/discretization.md's key table.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "wncs/core/config.hpp"
#include "wncs/core/options.hpp"
#include "wncs/discretize/plant.hpp"

namespace wncs::discretize {

/// What `discretize predictor` is asked (the file's [predictor] keys, then the flags).
struct PredictorSettings {
  std::string series = "dfr";             ///< the delay series, a name for approx::series_by_name
  Method series_method = Method::tustin;  ///< how G_dm is discretized (derive_predictor refuses zoh, foh, ...)
  std::string plant_method = "euler";     ///< a Method name (method_from_name) or "given"
  std::optional<std::vector<double>> ghat_num, ghat_den;  ///< plant_method "given": G_hat(z), descending in z
  std::string c_prefix = "wncs_sp";                       ///< --emit c's identifier prefix (emit_c checks it)
  std::optional<double> T;                                ///< s, > 0; nullopt: [sampling] T
  std::optional<std::string> emit;                        ///< text, json, c, latex; nullopt: text
  std::optional<double> tau;                              ///< s, >= 0: the numbers at this delay
  std::optional<std::string> output;                      ///< write the result there instead of stdout
  bool allow_implausible = false;                         ///< T much longer than the plant: a warning
};

/// The rows, in --help order.
std::span<const OptionRow<PredictorSettings>> predictor_option_table();

/// The [predictor] keys of `cfg` over the defaults. [predictor] is shared: `also_known` are the section's keys
/// another reader owns (simulate's `fractional`, lib/sim's table), accepted and ignored here; any other key is
/// an error naming the file and line.
PredictorSettings predictor_settings_from_config(const Config& cfg, const std::vector<std::string>& also_known = {});

}  // namespace wncs::discretize
