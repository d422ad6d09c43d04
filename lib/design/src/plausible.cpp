#include "wncs/design/plausible.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace wncs::design {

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

double slowest_time_constant(const System& sys) {
  double slowest = 0;
  for (const auto& p : sys.plant.tf.den.roots())
    if (std::abs(p) > 0) slowest = std::max(slowest, 1.0 / std::abs(p));
  return slowest;
}

std::optional<std::string> implausible_sampling(const System& sys, double T, std::string_view what) {
  const double slowest = slowest_time_constant(sys);
  if (!(slowest > 0 && T > 20 * slowest)) return std::nullopt;
  return fmt::format(
      "{} = {:g} s is more than 20 times the plant's slowest time constant ({:.3g} s): the sampled loop "
      "cannot follow the plant; durations are in seconds (write 20ms for 20 milliseconds)",
      what, T, slowest);
}

std::optional<std::string> implausible_run_delays(const NetworkOptions& net, const System& sys, double duration) {
  if (net.model != DelayModel::trace && !(net.rtt_min < duration)) return std::nullopt;
  return implausible_delays(net, sys.T, slowest_time_constant(sys));
}

}  // namespace wncs::design
