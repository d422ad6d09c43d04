#pragma once
/// @file status.hpp
/// How a local optimisation ended, as an enum (numerical outcomes as status enums, not bool +
/// string). The values are NLopt's `nlopt_result` codes (nlopt.h), so a library that calls NLopt converts
/// with a cast; lib/core itself does not depend on NLopt. Names are NLopt's (nlopt_result_to_string).
#include <string>
#include <string_view>

namespace wncs {

enum class Termination : int {
  failure = -1,
  invalid_args = -2,
  out_of_memory = -3,
  roundoff_limited = -4,
  forced_stop = -5,
  success = 1,
  stopval_reached = 2,
  ftol_reached = 3,
  xtol_reached = 4,
  maxeval_reached = 5,
  maxtime_reached = 6,
};

/// NLopt's name: "XTOL_REACHED", "ROUNDOFF_LIMITED", ...; an unknown code "NLOPT_RESULT_<n>".
inline std::string termination_name(Termination t) {
  switch (t) {
    case Termination::success: return "SUCCESS";
    case Termination::stopval_reached: return "STOPVAL_REACHED";
    case Termination::ftol_reached: return "FTOL_REACHED";
    case Termination::xtol_reached: return "XTOL_REACHED";
    case Termination::maxeval_reached: return "MAXEVAL_REACHED";
    case Termination::maxtime_reached: return "MAXTIME_REACHED";
    case Termination::failure: return "FAILURE";
    case Termination::invalid_args: return "INVALID_ARGS";
    case Termination::out_of_memory: return "OUT_OF_MEMORY";
    case Termination::roundoff_limited: return "ROUNDOFF_LIMITED";
    case Termination::forced_stop: return "FORCED_STOP";
  }
  return "NLOPT_RESULT_" + std::to_string(static_cast<int>(t));
}

/// A stop NLopt counts as success (a positive code).
inline bool reached(Termination t) { return static_cast<int>(t) > 0; }

}  // namespace wncs
