// The control step's cost on simulated hardware, for `wncs codegen --report`.
#include <fmt/format.h>

#include <cmath>

#include "internal.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/system.hpp"
#include "wncs/firmware/hil.hpp"
#include "wncs/runtime/adaptor.hpp"

namespace wncs::firmware::detail {

void measure_steps(const Firmware& fw, const design::Design& d, const FirmwareOptions& opt, const MeasureRun& run,
                   const BuiltFirmware& b, const std::filesystem::path& dir, Report& r) {
  const System& sys = d.system;
  // What generate() configured the controller with: the same design.
  wncs_ctrl_config cc = runtime::make_controller_config(d).config;
  hil::LoopOptions lo;
  lo.network = run.network;
  lo.seed = run.seed;
  lo.duration = run.duration;
  lo.speed_scale = opt.speed_scale;
  lo.drive_scale = codegen::plant_io(d, opt).drive_scale;
  lo.baud = static_cast<std::uint32_t>(opt.baud);
  if (run.progress) lo.on_progress = [&](double t) { run.progress("host run", t); };
  hil::LoopResult host = hil::run_host(sys, cc, lo);
  if (fw.target == Target::uno) {
    if (run.progress) lo.on_progress = [&](double t) { run.progress("simavr", t); };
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
        "({}, seed {})",
        r.method, design::describe(lo.network), lo.duration, run.origin, lo.seed);
  } else {
    if (run.progress) run.progress("qemu", 0.0);
    measure_due(fw, b, host, dir, run.origin, r);
  }
}

}  // namespace wncs::firmware::detail
