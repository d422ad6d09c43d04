#include "wncs/core/pi_model.hpp"

namespace wncs {

double continuous_ki(const System& sys, PiModel model) {
  return model == PiModel::as_built ? sys.pi.ki / sys.T : sys.pi.ki;
}

const char* pi_model_name(PiModel model) { return model == PiModel::as_built ? "as-built" : "dde16-as-printed"; }

std::optional<PiModel> pi_model_from_name(std::string_view name) {
  if (name == "as-built") return PiModel::as_built;
  if (name == "dde16-as-printed") return PiModel::dde16_as_printed;
  return std::nullopt;
}

}  // namespace wncs
