#pragma once
// --help's "Effective defaults" of the commands that read [sim] (simulate, design pi, analyze loop): the file's keys
// (sim_option_table) and what the file leaves open, from its loop (sim/defaults.hpp).
#include <fmt/format.h>

#include <string>

#include "options.hpp"
#include "render/table.hpp"
#include "wncs/sim/defaults.hpp"
#include "wncs/sim/loop.hpp"
#include "wncs/sim/options.hpp"

namespace wncs::cli {

inline std::string sim_help_defaults(const Config& cfg, const po::options_description& desc,
                                     std::initializer_list<std::string_view> skip = {}) {
  using render::num;
  const System sys = system_from_config(cfg);
  sim::SimOptions o = sim::design_settings(cfg, sys);
  std::string s = file_defaults_help(cfg, sim::sim_option_table(), o, desc, skip);
  auto has = [&](const char* flag) { return desc.find_nothrow(flag, false) != nullptr; };
  if (has("setpoint") && cfg.has("controller.setpoint"))
    s += fmt::format("  --setpoint {}: [controller] setpoint{}\n", num(sys.pi.setpoint),
                     cfg.where("controller.setpoint"));
  const sim::OpenSettings open = sim::open_settings(cfg, true);
  const sim::DurationBasis b = sim::fill_open_settings(o, sys, open);
  if (has("duration") && open.duration)
    s += fmt::format("  --duration {}: the loop's time scale (no [sim] duration)\n", num(b.seconds));
  if (has("tm") && open.tm_fixed)
    s += fmt::format("  --tm {}: the mean round trip of the delay (no [sim] tm_fixed)\n", num(o.tm_fixed));
  return s;
}

}  // namespace wncs::cli
