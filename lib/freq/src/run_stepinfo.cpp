#include "wncs/freq/run_stepinfo.hpp"

#include <cmath>

#include "wncs/core/error.hpp"

namespace wncs::freq {

std::optional<StepInfo> run_step_info(const sim::SimResult& run, const StepInfoOptions& opt) {
  if (run.trace.every > 1) {
    const sim::StepMetrics& m = run.metrics.step;
    if (!m.valid) return std::nullopt;
    StepInfo si;
    if (std::isfinite(m.rise_time)) si.rise_time = m.rise_time;
    si.settling_time = m.settling_time;
    si.overshoot = m.overshoot_percent;
    si.undershoot = m.undershoot_percent;
    si.peak = m.peak;
    si.peak_time = m.peak_time;
    si.steady_state_value = m.y_final;
    si.steady_state_error = m.steady_state_error;
    return si;
  }
  try {
    return step_info(run.trace.t, run.trace.y, opt);
  } catch (const InputError&) {
    return std::nullopt;
  }
}

}  // namespace wncs::freq
