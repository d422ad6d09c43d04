#pragma once
/// @file sampling.hpp
/// The sampling period's one range, for the system file's sampling.T and every --T flag.
#include "wncs/core/config.hpp"

namespace wncs {

/// Longest sampling period [s]: the boards count it in whole milliseconds and the loop analyses assume many
/// periods per settling time; a longer period is nearly always milliseconds typed as seconds.
inline constexpr double kMaxSamplingPeriod = 60.0;
/// (0, kMaxSamplingPeriod] s, worded "must be in (0, 60]" in messages.
inline Range sampling_period_range() { return Range{0.0, kMaxSamplingPeriod, true, false}; }

}  // namespace wncs
