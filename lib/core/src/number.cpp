#include "wncs/core/number.hpp"

#include <cmath>
#include <stdexcept>

namespace wncs {

std::optional<double> parse_finite(const std::string& s) {
  std::size_t pos = 0;
  double v = 0;
  try {
    v = std::stod(s, &pos);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (pos == 0 || pos != s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace wncs
