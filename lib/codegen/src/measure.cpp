// The control step's cost on simulated hardware, for `wncs codegen --report`.
#include <fmt/format.h>

#include <cmath>

#include "hil_internal.hpp"
#include "wncs/codegen/hil.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/system.hpp"
#include "wncs/sim/loop.hpp"

namespace wncs::codegen::detail {

namespace {

/// What generate() configured the controller with (same system file, same series).
wncs_ctrl_config controller_config(const Firmware& fw, const Config& cfg, const System& sys) {
  sim::SimOptions so = sim::sim_options_from_config(cfg);
  so.setpoint = sys.pi.setpoint;
  so.config = &cfg;
  if (!fw.series.empty()) so.series = fw.series;
  if (!fw.predictor.empty()) so.predictor = sim::predictor_from_name(fw.predictor);
  return sim::runtime_config(sys, so);
}

}  // namespace

hil::LoopOptions fig12_options(const Config& cfg) {
  sim::SimOptions so = sim::scenario("fig12", sim::sim_options_from_config(cfg));
  hil::LoopOptions lo;
  lo.network = so.network;
  lo.seed = so.seed;
  lo.duration = so.duration;
  return lo;
}

void measure_steps(const Firmware& fw, const Config& cfg, const BuiltFirmware& b, const std::filesystem::path& dir,
                   Report& r) {
  System sys = system_from_config(cfg);
  wncs_ctrl_config cc = controller_config(fw, cfg, sys);
  hil::LoopOptions lo = fig12_options(cfg);
  auto opts = options_from_config(cfg);
  lo.speed_scale = opts.speed_scale;
  lo.baud = static_cast<std::uint32_t>(opts.baud);
  hil::LoopResult host = hil::run_host(sys, cc, lo);
  if (fw.target == Target::uno) {
    hil::LoopResult avr = hil::run_avr(b.elf, sys, lo);
    if (!avr.firmware_error.empty()) throw InputError(fmt::format("simavr run failed: {}", avr.firmware_error));
    std::vector<std::uint64_t> periods;  // control periods with work in them (the first has none)
    for (auto c : avr.period_cycles)
      if (c > 0) periods.push_back(c);
    r.per_step = hil::stats(periods);
    r.tick = hil::stats(avr.tick_cycles);
    r.feedback = hil::stats(avr.feedback_cycles);
    r.steps = static_cast<long>(periods.size());
    std::size_t n = std::min(host.steps.size(), avr.steps.size());
    r.drives_compared = static_cast<long>(n);
    for (std::size_t i = 0; i < n; ++i)
      if (host.steps[i].drive != avr.steps[i].drive || host.steps[i].t_ms != avr.steps[i].t_ms) ++r.drive_mismatches;
    r.drive_mismatches += static_cast<long>(std::max(host.steps.size(), avr.steps.size()) - n);
    r.method = fmt::format(
        "{}; cycles: simavr ATmega328P at 16 MHz, GPIOR0 markers around wncs_ctrl_on_tick and "
        "wncs_ctrl_on_feedback, summed per control period T, closed loop with the network ({}) and motor for {} s "
        "(fig12, seed {})",
        r.method, sim::describe(lo.network), lo.duration, lo.seed);
  } else {
    measure_due(fw, b, host, dir, r);
  }
}

}  // namespace wncs::codegen::detail
