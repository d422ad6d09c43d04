#include "wncs/sim/finite.hpp"

#include <cmath>

#include "wncs/core/error.hpp"

namespace wncs::sim {

void require_finite(const SimResult& one) {
  const auto& m = one.metrics;
  bool finite = true;
  for (double v : {m.iae, m.ise, m.overshoot_percent, m.settling_time, m.steady_state_error, m.duty_min_percent,
                   m.duty_max_percent, m.saturation_percent, m.tail_peak_to_peak, m.prev_peak_to_peak})
    finite = finite && std::isfinite(v);
  for (double v : one.trace.y) finite = finite && std::isfinite(v);
  if (!finite)
    throw InputError(
        "simulate: the closed loop produced non-finite values (NaN or inf): the plant, controller or "
        "sampling period is ill-conditioned or the loop diverges beyond double range");
}

}  // namespace wncs::sim
