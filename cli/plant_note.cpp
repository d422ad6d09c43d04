#include "plant_note.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace wncs::cli {

PlantCharacter plant_character(const System& sys) {
  PlantCharacter c;
  const auto& tf = sys.plant.tf;
  const auto poles = tf.den.roots();
  double scale = 0;
  for (const auto& p : poles) scale = std::max(scale, std::abs(p));
  c.rightmost = poles.empty() ? -std::numeric_limits<double>::infinity() : poles.front().real();
  for (const auto& p : poles) c.rightmost = std::max(c.rightmost, p.real());
  const double den0 = tf.den(0.0);
  c.integrating = den0 == 0.0;
  c.unstable = c.rightmost > 1e-12 * std::max(1.0, scale);
  if (!c.integrating) c.dc_gain = tf.num(0.0) / den0;
  return c;
}

std::string PlantCharacter::describe() const {
  std::string s = unstable      ? fmt::format("unstable (a pole at Re s = {:.4g} 1/s)", rightmost)
                  : integrating ? std::string("integrating (a pole at s = 0)")
                                : std::string("stable");
  if (dc_gain) s += fmt::format(", DC gain G(0) = {:.4g}", *dc_gain);
  return s;
}

}  // namespace wncs::cli
