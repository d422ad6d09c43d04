#pragma once
// analyze loop --delay bounded:MIN:MAX (and bounded:MIN:auto): the worst case over every round-trip sequence
// (lib/loop switched.hpp), called from cmd_analyze_loop.cpp.
#include <string>

#include "common.hpp"
#include "wncs/core/system.hpp"
#include "wncs/loop/closed_loop.hpp"

namespace wncs::cli {

/// True when a --delay value is a bounded:MIN:MAX range.
bool is_bounded_delay(const std::string& spec);
int run_switched(const Parsed& parsed, const System& sys, const loop::LoopModel& model, const loop::LoopOptions& lo);

}  // namespace wncs::cli
