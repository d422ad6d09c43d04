// Predictor kinds of a design and their names.
#include "wncs/design/design.hpp"
#include "wncs/core/text.hpp"

#include <cfloat>
#include <cmath>

#include <fmt/format.h>

#include "wncs/core/error.hpp"

namespace wncs::design {

PredictorKind predictor_from_name(std::string_view name, std::string_view what) {
  if (name == "none") return PredictorKind::none;
  if (name == "csp") return PredictorKind::csp;
  if (name == "asp") return PredictorKind::asp;
  if (name == "dsp") return PredictorKind::dsp;
  throw InputError(fmt::format("{} must be one of none, csp, asp, dsp; got '{}'", what, echo(name)));
}

std::string predictor_name(PredictorKind k) {
  switch (k) {
    case PredictorKind::none: return "none";
    case PredictorKind::csp: return "csp";
    case PredictorKind::asp: return "asp";
    case PredictorKind::dsp: return "dsp";
  }
  return "?";
}

Timing timing_from_name(std::string_view name, std::string_view what) {
  if (name == "periodic") return Timing::periodic;
  if (name == "per-arrival") return Timing::per_arrival;
  throw InputError(fmt::format("{} must be one of periodic, per-arrival; got '{}'", what, echo(name)));
}

std::string timing_name(Timing t) { return t == Timing::periodic ? "periodic" : "per-arrival"; }

void validate_binary32(const design::Design& d) {
  // The runtime (and the firmware codegen writes) computes in binary32: every value it gets must be 0
  // or a finite, normal float (kp = 1e39 became inf, i_thres = 1e-50 became 0).
  auto check = [](const char* key, double v) {
    const double a = std::fabs(v);
    if (v == 0.0 || (a >= static_cast<double>(FLT_MIN) && a <= static_cast<double>(FLT_MAX))) return;
    throw InputError(
        fmt::format("{} = {:.6g} is not representable for the runtime, which computes in float "
                    "(binary32): give 0 or a magnitude in [{:.3g}, {:.3g}]",
                    key, v, static_cast<double>(FLT_MIN), static_cast<double>(FLT_MAX)));
  };
  const auto& pi = d.system.pi;
  check("controller.kp", pi.kp);
  check("controller.ki", pi.ki);
  check("controller.i_thres", pi.i_thres);
  check("controller.drive_min", pi.drive_min);
  check("controller.drive_max", pi.drive_max);
  check("controller.setpoint", d.setpoint);
  check("sim.tm_fixed", d.predictor.tm_fixed);
  check("sim.tm_min", d.predictor.tm_min);
  check("sim.tm_max", d.predictor.tm_max);
  check("sim.tm_initial", d.predictor.tm_initial);
}

}  // namespace wncs::design
