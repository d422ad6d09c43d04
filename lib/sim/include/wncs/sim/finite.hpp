#pragma once
/// @file finite.hpp
/// The backstop every caller of a run applies (`wncs simulate`, wncs.sim): a NaN or inf never reaches an
/// answer given as right.
#include "wncs/sim/loop.hpp"

namespace wncs::sim {

/// Throws InputError when a metric of the run or a sample of its output is NaN or inf (an ill-conditioned
/// plant, controller or sampling period, or a loop that diverges beyond double range).
void require_finite(const SimResult& one);

}  // namespace wncs::sim
