// The plant node firmware in libsimavr against a simulated motor and encoder (plant_run.hpp).
#include "wncs/firmware/plant_run.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "wncs/core/error.hpp"
#include "wncs/discretize/stepper.hpp"

#ifdef WNCS_HAVE_SIMAVR
#include "avr_sim.hpp"
#endif

namespace wncs::firmware::hil {

PlantRunResult run_avr_plant(const std::string& elf, const System& sys, const PlantRunOptions& opt) {
  if (!(opt.duration > 0 && opt.duration <= 600))
    throw InputError(fmt::format("plant run duration must be in (0, 600] s, got {}", opt.duration));
  if (opt.encoder_lines < 1 || opt.encoder_lines > 1000)
    throw InputError(fmt::format("encoder_lines must be in [1, 1000], got {}", opt.encoder_lines));
  if (!(opt.realtime >= 0 && std::isfinite(opt.realtime)))
    throw InputError(fmt::format("realtime factor must be >= 0, got {}", opt.realtime));
#ifdef WNCS_HAVE_SIMAVR
  constexpr std::uint64_t kSub = 400;      // cycles per motor step: 25 us at 16 MHz
  constexpr std::uint64_t kPerMs = 16000;  // cycles per ms
  constexpr double h = 25e-6;
  PlantRunResult res;
  detail::AvrSim sim(elf);
  std::uint64_t c0 = 0;
  bool ready = false;
  sim.on_marker = [&](const detail::Marker& m) {
    if (m.value == 0xA0 && !ready) {
      ready = true;
      c0 = m.cycle;
    }
  };
  while (!ready) {
    if (!sim.run_until(sim.cycle() + 1000) || sim.cycle() > 16000000ull)
      throw InputError(fmt::format("firmware {} did not start its clock within 1 s of simulated time", elf));
  }
  discretize::PlantStepper motor(sys.plant, h);
  double y = motor.output(), angle = 0.0;  // angle in encoder lines
  std::uint64_t emitted = 0;
  bool pin_high = false;
  const auto wall0 = std::chrono::steady_clock::now();
  const auto end_ms = static_cast<std::uint64_t>(std::llround(opt.duration * 1000.0));
  for (std::uint64_t ms = 0; ms < end_ms; ++ms) {
    for (std::uint64_t c = c0 + ms * kPerMs + kSub; c <= c0 + (ms + 1) * kPerMs; c += kSub) {
      if (!sim.run_until(c)) {
        res.firmware_error = fmt::format("firmware stopped (simavr state {}) at cycle {}", sim.state(), sim.cycle());
        break;
      }
      // The duty applied over the last 25 us (the firmware writes OCR2A at its ticks, so it is constant there).
      const double u = sim.reg(detail::kOCR2A);
      motor.step(u);
      const double y1 = motor.output();
      angle += 0.5 * (y + y1) * h * opt.encoder_lines;
      y = y1;
      if (pin_high) {
        sim.pin('D', 2, 0);
        pin_high = false;
      } else if (angle >= 0 && static_cast<std::uint64_t>(angle) > emitted) {
        sim.pin('D', 2, 1);  // rising edge: INT0 counts one pulse
        pin_high = true;
        ++emitted;
      }
    }
    if (!res.firmware_error.empty()) break;
    res.duty.push_back(sim.reg(detail::kOCR2A));
    res.speed.push_back(y);
    std::vector<std::uint8_t> chunk(sim.uart_out.begin(), sim.uart_out.end());
    sim.uart_out.clear();
    res.uart_out.insert(res.uart_out.end(), chunk.begin(), chunk.end());
    if (opt.on_uart) opt.on_uart(chunk.data(), chunk.size());
    if (opt.realtime > 0)
      std::this_thread::sleep_until(wall0 +
                                    std::chrono::duration<double>(static_cast<double>(ms + 1) * 1e-3 / opt.realtime));
  }
  res.pulses = emitted;
  return res;
#else
  (void)elf;
  (void)sys;
  throw InputError("this wncs was built without libsimavr (Debian libsimavr-dev): cannot run AVR firmware");
#endif
}

}  // namespace wncs::firmware::hil
