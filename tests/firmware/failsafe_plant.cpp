// The generated UNO plant node (plain-C build) in libsimavr, on a silent link: drives come, stop, come again.
// Checks the fail-safe of docs/protocol.md ("Link loss"): from boot until the first drive and again within
// WNCS_LINK_TIMEOUT_MS of the last one the PWM is safe_drive (0: OC2A disconnected, the pin low), the LED (PB5) is
// on and an 'F' frame reports it (again every timeout while it lasts), the speed frames acknowledge no drive;
// a fresh drive of any seq (a rebooted controller starts again at 0) ends it at once. Then the watchdog: it is on
// (WDTCSR: reset mode, 250 ms), never fires while the node runs, and resets the node when its main loop hangs
// (the harness sends it into avr-libc's endless `__stop_program` loop with interrupts off).
// usage: fw_failsafe_plant PLANT.elf TIMEOUT_MS STOP_PROGRAM_BYTE_ADDRESS
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "avr_sim.hpp"
#include "wncs/capture/frames.hpp"

namespace {
constexpr std::uint64_t kHz = 16000000;
constexpr std::uint16_t kPORTB = 0x25, kTCCR2A = 0xB0, kWDTCSR = 0x60;
constexpr std::uint8_t kSafeFrame = 0x46;
int failures = 0;
void check(bool ok, const std::string& what) {
  std::printf("%s: %s\n", ok ? "ok  " : "FAIL", what.c_str());
  if (!ok) ++failures;
}
std::uint64_t ms(double m) { return static_cast<std::uint64_t>(m * kHz / 1000.0); }

struct Plant {
  fwtest::AvrSim sim;
  wncs::capture::Decoder dec;
  std::vector<wncs::capture::Frame> frames;
  std::vector<double> frame_ms;  // when each decoded frame was complete
  std::size_t fed = 0;
  explicit Plant(const std::string& elf) : sim(elf) {}
  void run_to(double t_ms) {
    sim.run_until(ms(t_ms));
    for (; fed < sim.uart_out.size(); ++fed) {
      const std::uint8_t b = sim.uart_out[fed];
      const std::size_t before = frames.size();
      dec.feed(std::span<const std::uint8_t>(&b, 1), frames);
      for (std::size_t i = before; i < frames.size(); ++i)
        frame_ms.push_back(static_cast<double>(sim.uart_out_cycle[fed]) * 1000.0 / kHz);
    }
  }
  void drive(std::uint16_t seq, std::int16_t value) {
    const auto w = wncs::capture::encode({wncs::capture::kDrive, seq, wncs::capture::kNoAck, value});
    sim.send(std::vector<std::uint8_t>(w.begin(), w.end()));
  }
  std::uint8_t pwm() const { return sim.reg(fwtest::kOCR2A); }
  bool oc2a_connected() const { return (sim.reg(kTCCR2A) & 0x80) != 0; }  // COM2A1
  bool led() const { return (sim.reg(kPORTB) & 0x20) != 0; }              // PB5, pin 13
  // 'F' frames in [from, to) ms
  std::vector<std::size_t> safe_frames(double from, double to) const {
    std::vector<std::size_t> v;
    for (std::size_t i = 0; i < frames.size(); ++i)
      if (frames[i].type == kSafeFrame && frame_ms[i] >= from && frame_ms[i] < to) v.push_back(i);
    return v;
  }
  int readies() const {
    int n = 0;
    for (const auto& m : sim.markers) n += m.value == 0xA0;
    return n;
  }
};
}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s PLANT.elf TIMEOUT_MS STOP_PROGRAM_BYTE_ADDRESS\n", argv[0]);
    return 2;
  }
  const double timeout = std::atof(argv[2]);
  const auto stop_program = static_cast<std::uint32_t>(std::strtoul(argv[3], nullptr, 0));
  Plant p(argv[1]);

  // 1. Boot: no drive yet, so the fail-safe: PWM fully off, LED on.
  p.run_to(50);
  check(p.pwm() == 0 && !p.oc2a_connected() && p.led(), "boot: safe drive 0 (OC2A disconnected), LED on");
  const std::uint8_t wdt = p.sim.reg(kWDTCSR);
  check((wdt & 0x08) && !(wdt & 0x40) && (wdt & 0x27) == 0x04,
        "watchdog on in reset mode, 250 ms (WDTCSR = " + std::to_string(wdt) + ")");

  // 2. Drives of 200 every 20 ms from 100 ms, seq 100..144.
  double t = 100;
  std::uint16_t seq = 100;
  for (; seq < 145; ++seq, t += 20) {
    p.run_to(t);
    p.drive(seq, 200);
  }
  const double last = t - 20;  // the last drive was queued then (9 bytes at 115200 baud: 0.78 ms)
  p.run_to(last + 5);
  check(p.pwm() == 200 && p.oc2a_connected() && !p.led(), "drives applied: PWM 200, LED off");

  // 3. Silence: the drive holds until the timeout, then the fail-safe within 2 ms of it.
  p.run_to(last + timeout - 5);
  check(p.pwm() == 200 && p.safe_frames(last, last + timeout).empty(), "silent for timeout - 5 ms: still PWM 200");
  p.run_to(last + timeout + 5);
  const auto f1 = p.safe_frames(last, last + timeout + 5);
  check(p.pwm() == 0 && !p.oc2a_connected() && p.led(), "silent for timeout + 5 ms: safe drive 0, LED on");
  check(f1.size() == 1, "one 'F' frame reports it");
  if (f1.size() == 1) {
    const auto& f = p.frames[f1[0]];
    const double at = p.frame_ms[f1[0]] - last;
    std::printf("     'F' frame %.2f ms after the last drive (timeout %.0f ms): ack %u, value %d\n", at, timeout,
                static_cast<unsigned>(f.ack), static_cast<int>(f.value));
    check(at >= timeout - 1 && at <= timeout + 3 && f.ack == 144 && f.value == 0,
          "'F' frame at the timeout, acknowledging the last drive (144), value = safe drive");
  }
  // Speed frames: between the last drive and the 'F' frame they acknowledge 144, after it none (0xFFFF).
  std::size_t before_ack = 0, after_noack = 0, after_other = 0;
  p.run_to(last + 2 * timeout + 40);
  const double f_at = f1.empty() ? last + timeout : p.frame_ms[f1[0]];
  for (std::size_t i = 0; i < p.frames.size(); ++i) {
    if (p.frames[i].type != wncs::capture::kSpeed) continue;
    if (p.frame_ms[i] > last + 2 && p.frame_ms[i] < f_at) before_ack += p.frames[i].ack == 144;
    if (p.frame_ms[i] > f_at) (p.frames[i].ack == wncs::capture::kNoAck ? after_noack : after_other)++;
  }
  check(before_ack >= timeout / 20 - 2 && after_noack >= timeout / 20 - 2 && after_other == 0,
        "speed frames acknowledge 144 until the fail-safe, none after it (" + std::to_string(before_ack) + ", " +
            std::to_string(after_noack) + ")");
  check(p.safe_frames(last + timeout + 5, last + 2 * timeout + 40).size() == 1 && p.pwm() == 0,
        "the fail-safe reported again one timeout later, PWM still 0");

  // 4. A fresh drive of a lower seq (a controller that rebooted) ends it at once.
  t = last + 2 * timeout + 50;
  p.run_to(t);
  p.drive(3, 150);
  p.run_to(t + 2);
  check(p.pwm() == 150 && p.oc2a_connected() && !p.led(),
        "drive seq 3 after the fail-safe: PWM 150 within 2 ms, LED off");
  p.drive(2, 90);  // older than 3 now: stale again
  p.run_to(t + 4);
  check(p.pwm() == 150, "then seq 2 is stale again (newest wins)");
  check(p.readies() == 1, "no reset while the node ran (one READY marker)");

  // 5. A hung main loop: the watchdog resets the node within its 250 ms (simavr's 128 kHz oscillator: 256 ms),
  // which boots into the fail-safe.
  const double hang = t + 10;
  p.run_to(hang);
  p.sim.jump(stop_program);
  p.run_to(hang + 200);
  check(p.readies() == 1 && p.pwm() == 150, "hung for 200 ms: not yet reset, PWM still 150");
  p.run_to(hang + 300);
  double ready_at = 0;
  for (const auto& m : p.sim.markers)
    if (m.value == 0xA0) ready_at = static_cast<double>(m.cycle) * 1000.0 / kHz;
  std::printf("     watchdog reset: the node booted again %.1f ms after it hung\n", ready_at - hang);
  check(p.readies() == 2 && p.pwm() == 0 && !p.oc2a_connected() && p.led(),
        "hung for 300 ms: reset by the watchdog, booted into the fail-safe (PWM 0, LED on)");
  p.run_to(hang + 700);
  check(p.readies() == 2, "and the watchdog is fed again after the reset");
  std::printf("%s (%.1f s simulated)\n", failures == 0 ? "PASS" : "FAIL", static_cast<double>(p.sim.cycle()) / kHz);
  return failures == 0 ? 0 : 1;
}
