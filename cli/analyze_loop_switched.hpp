#pragma once
// analyze loop --delay bounded:MIN:MAX (and bounded:MIN:auto): the worst case over every round-trip sequence
// (lib/loop switched.hpp), called from cmd_analyze_loop.cpp.
#include <string>

#include "common.hpp"
#include "wncs/core/system.hpp"
#include "wncs/loop/closed_loop.hpp"
#include "wncs/loop/request.hpp"

namespace wncs::cli {

using loop::is_bounded_delay;  ///< a --delay value that is a bounded:MIN:MAX range
int run_switched(const Parsed& parsed, const System& sys, const loop::LoopModel& model, const loop::LoopOptions& lo);

}  // namespace wncs::cli
