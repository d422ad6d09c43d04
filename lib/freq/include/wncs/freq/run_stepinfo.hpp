#pragma once
/// @file run_stepinfo.hpp
/// The step information of a simulated run, as `wncs simulate` and wncs.sim.simulate report it (MATLAB's stepinfo
/// definitions: the set-point step from y = 0 at t = 0, final value the last sample, SteadyStateError =
/// r - y_final): from the run's stored trace (step_info), or, when the trace is thinned (a run of more than
/// sim::kTraceRows periods keeps one period in `every`), from the run's own step metrics, computed on every
/// sample as they came (sim::StepAccumulator, the same definitions).
#include <optional>

#include "wncs/freq/stepinfo.hpp"
#include "wncs/sim/loop.hpp"

namespace wncs::freq {

/// nullopt for a run without a step to measure (step_info refuses its trace: y ends at 0, or it diverged).
std::optional<StepInfo> run_step_info(const sim::SimResult& run, const StepInfoOptions& opt);

}  // namespace wncs::freq
