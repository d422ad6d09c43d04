#pragma once
/// @file fail_safe.hpp
/// The nodes' fail-safe in a simulated run, as the firmware of the same system file runs it: [codegen]
/// link_timeout and safe_drive (codegen_option_table) into the run's settings. `wncs simulate` and wncs.sim
/// both apply it, so a run is the one the boards would make.
#include "wncs/core/config.hpp"
#include "wncs/sim/loop.hpp"

namespace wncs::codegen {

/// Sets o.link_timeout and o.safe_drive from [codegen] of `cfg` (defaults when absent: safe_drive is then the
/// drive of `sys`'s range closest to 0). Throws InputError naming the key for a [codegen] value out of range.
void apply_fail_safe(const Config& cfg, const System& sys, sim::SimOptions& o);

}  // namespace wncs::codegen
