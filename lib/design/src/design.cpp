// Predictor kinds of a design and their names.
#include "wncs/design/design.hpp"

#include <fmt/format.h>

#include "wncs/core/error.hpp"

namespace wncs::design {

PredictorKind predictor_from_name(std::string_view name, std::string_view what) {
  if (name == "none") return PredictorKind::none;
  if (name == "csp") return PredictorKind::csp;
  if (name == "asp") return PredictorKind::asp;
  if (name == "dsp") return PredictorKind::dsp;
  throw InputError(fmt::format("{} must be one of none, csp, asp, dsp; got '{}'", what, name));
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

}  // namespace wncs::design
