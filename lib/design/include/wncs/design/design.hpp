#pragma once
/// @file design.hpp
/// One networked control design, built once at the edge (the CLI, from the system file and the flags)
/// and passed down to every library that needs it: simulation (lib/sim), the runtime's configuration
/// (lib/runtime's adaptor), firmware generation (lib/codegen) and its measurement (lib/firmware).
/// Libraries below the CLI take a Design, never the raw Config.
///
/// A new predictor kind is added here (PredictorKind, kPredictors) and in the runtime adaptor's switch
/// (wncs/runtime/adaptor.hpp); a new design setting is a field here.
#include <functional>
#include <string>
#include <string_view>

#include "wncs/approx/series.hpp"
#include "wncs/core/system.hpp"
#include "wncs/design/network.hpp"

namespace wncs::design {

/// The Smith predictor of the controller node (Algorithm 1): none, the classical one with a fixed
/// delay t_m (CSP, Figs. 10-11) or the adaptive one whose coefficients follow the estimated t_m (ASP,
/// eqs. (9)-(12), Fig. 12), or the digital one: the plant's ZOH model and a delay line of
/// its outputs, G_sp(z) = G_zoh(z) (1 - z^-round(t_m/T)), no series.
enum class PredictorKind { none, csp, asp, dsp };
/// "none", "csp", "asp", "dsp"; throws InputError naming `what`.
PredictorKind predictor_from_name(std::string_view name, std::string_view what = "--predictor");
std::string predictor_name(PredictorKind k);

/// When the controller node steps (lib/runtime controller.h). periodic: once per sampling period on the
/// newest sample, the plant applying the newest drive it received, the DSP reading its line at the
/// sample's echoed round trip (the predictor keeps the plant's clock under loss and duplicates; the loop
/// is a Markov jump-linear system, docs/analysis.md). per_arrival: Algorithm 1 as printed, one step per
/// feedback arrival, the plant applying the last drive that arrived (the reproduction of Figs. 10-12).
enum class Timing { periodic, per_arrival };
/// "periodic", "per-arrival"; throws InputError naming `what`.
Timing timing_from_name(std::string_view name, std::string_view what = "--timing");
std::string timing_name(Timing t);

/// The predictor: its kind, the delay approximant (resolved once) and the t_m limits.
struct PredictorDesign {
  PredictorKind kind = PredictorKind::asp;
  std::string series_name = "dfr";  ///< as the user named it (reports, generated comments)
  approx::Approximant series;       ///< the approximant of series_name; unset (empty) when kind == none
  double tm_fixed = 0.06;           ///< s, CSP delay (Figs. 10-11), >= 0
  double tm_min = 0.0;              ///< s, ASP clamp of the estimate, >= 0
  double tm_max = 1.0;              ///< s, ASP/DSP clamp, >= tm_min; DSP: line of ceil(tm_max / T) samples
  bool fractional = false;          ///< DSP: linear interpolation of the line at t_m / T ([predictor] fractional)
  double tm_initial = 0.0;          ///< s, estimate before the first measurement (Table 1: 0)
};

/// Where the design's values came from, for messages: the system file's name and, per key, the
/// " (in FILE:LINE)" suffix of Config::where ("" when the key was not in a file).
struct Origin {
  std::string source;
  std::function<std::string(std::string_view key)> where;
  std::string at(std::string_view key) const { return where ? where(key) : std::string(); }
};

/// Plant, sampling and PI (System), the predictor, the set-point and the network the loop runs over.
struct Design {
  System system;
  PredictorDesign predictor;
  double setpoint = 100.0;  ///< r (plant output units)
  NetworkOptions network;
  Timing timing = Timing::per_arrival;  ///< when the controller steps ([sim] timing)
  Origin origin;
};

/// Throws InputError naming the key unless every value the runtime receives in float (PI gains and
/// limits, set-point, t_m settings) is 0 or a finite, normal binary32 number (kp = 1e39 became inf,
/// i_thres = 1e-50 became 0). simulate and codegen both run it.
void validate_binary32(const Design& d);

}  // namespace wncs::design
