#pragma once
// The range check of an option table's numeric rows at their edges (lib/core options.hpp), shared by the
// option tests of each command group.
#include <gtest/gtest.h>

#include <cmath>
#include <span>

#include "wncs/core/error.hpp"
#include "wncs/core/options.hpp"

namespace wncs::test {

/// Every numeric row accepts its closed edges, refuses its open ones and a step beyond (the flags' check).
template <class Opts>
int check_edges(std::span<const wncs::OptionRow<Opts>> rows) {
  int checked = 0;
  for (const auto& r : rows) {
    if (r.type == wncs::OptionType::text || r.type == wncs::OptionType::choice || r.type == wncs::OptionType::boolean)
      continue;
    const double step = r.type == wncs::OptionType::integer ? 1.0 : 1e-6;
    for (const bool low : {true, false}) {
      const double edge = low ? r.range.lo : r.range.hi;
      if (std::abs(edge) > 1e300 && std::isfinite(edge)) continue;
      const bool open = low ? r.range.lo_open : r.range.hi_open;
      if (open)
        EXPECT_THROW(wncs::check_option_value(r.type, r.range, edge, "--x"), wncs::InputError) << r.flag << " " << edge;
      else
        EXPECT_NO_THROW(wncs::check_option_value(r.type, r.range, edge, "--x")) << r.flag << " " << edge;
      if (std::isfinite(edge)) {
        EXPECT_THROW(wncs::check_option_value(r.type, r.range, low ? edge - step : edge + step, "--x"),
                     wncs::InputError)
            << r.flag;
      }
      ++checked;
    }
  }
  return checked;
}

}  // namespace wncs::test
