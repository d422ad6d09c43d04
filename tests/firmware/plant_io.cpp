// The generated UNO plant node of a user's plant (examples/heater-plant-node.toml: a heater, drive 0..100 %, the
// temperature from an analog sensor on A2, y = -10 + 20 degC per volt) in libsimavr. Checks the plant I/O of
// docs/codegen.md ("The plant node's actuator and sensor"):
// - the drive on the wire is round(drive x 10) (drive_scale's default for a range of 100: 255 steps or more);
//   drive_max (1000 on the wire) gives duty 255: OC2A disconnected and the pin driven high (100 %); 40 % gives
//   OCR2A 102 = 0.4 x 255; drive_min and below give OC2A disconnected and the pin low (0 %); beyond drive_max
//   stays fully on; the pin's level, sampled in simavr, is high for (OCR2A + 1) / 256 of the time in between;
// - the analog input becomes the plant's output: simavr converts floor(mV x 1023 / 5000) (its avr_adc.c; the
//   ATmega328P's is x 1024, datasheet 24.7), so at 1.5 V the ADC reads 306 and the firmware's y = -10 + 20 x ADC x
//   5 / 1024 = -10 + 20 x 306 x 5 / 1024 = 19.8828125 degC, on the wire round(y x 100) = 1988; at 0.2 V: ADC 40,
//   y = -6.09375, wire -609 (rounded half away from zero). Both within two ADC steps (one of quantisation, one of
//   simavr's 1023) of the physical -10 + 20 V.
// usage: fw_plant_io PLANT.elf
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "avr_sim.hpp"
#include "wncs/capture/frames.hpp"

namespace {
constexpr std::uint64_t kHz = 16000000;
constexpr std::uint16_t kTCCR2A = 0xB0, kADMUX = 0x7C, kPINB = 0x23;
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
  std::vector<double> frame_ms;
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
  bool connected() const { return (sim.reg(kTCCR2A) & 0x80) != 0; }  // COM2A1: OC2A driven by the timer
  // The speed ('Y') frame values sent in [from, to) ms.
  std::vector<int> outputs(double from, double to) const {
    std::vector<int> v;
    for (std::size_t i = 0; i < frames.size(); ++i)
      if (frames[i].type == wncs::capture::kSpeed && frame_ms[i] >= from && frame_ms[i] < to)
        v.push_back(frames[i].value);
    return v;
  }
};

bool all_equal(const std::vector<int>& v, int x) {
  if (v.empty()) return false;
  for (int e : v)
    if (e != x) return false;
  return true;
}
std::string list(const std::vector<int>& v) {
  std::string s;
  for (int e : v) s += (s.empty() ? "" : " ") + std::to_string(e);
  return s;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s PLANT.elf\n", argv[0]);
    return 2;
  }
  Plant p(argv[1]);
  p.sim.analog(2, 1.5);
  p.run_to(50);
  check((p.sim.reg(kADMUX) & 0x0F) == 2 && (p.sim.reg(kADMUX) & 0xC0) == 0x40, "ADC on A2 against AVcc");
  check(p.pwm() == 0 && !p.connected(), "boot: fail-safe drive 0 %: OC2A disconnected, the pin low");

  // Drives on the wire are drive x 10: 100 % = 1000.
  struct Case {
    std::int16_t wire;
    std::uint8_t duty;
    bool on;
    const char* what;
  };
  const Case cases[] = {{1000, 255, false, "drive_max 100 % (wire 1000): duty 255, OC2A disconnected, the pin high"},
                        {400, 102, true, "drive 40 % (wire 400): OCR2A 102 = 0.4 x 255"},
                        {5, 1, true, "drive 0.5 % (wire 5): OCR2A round(1.275) = 1"},
                        {0, 0, false, "drive_min 0 % (wire 0): OC2A disconnected, the pin low: 0 % duty"},
                        {1200, 255, false, "drive 120 % (beyond drive_max): stays fully on"},
                        {-50, 0, false, "drive -5 % (below drive_min): off"}};
  double t = 100;
  std::uint16_t seq = 1;
  for (const Case& c : cases) {
    p.drive(seq++, c.wire);
    p.run_to(t + 3);
    // The pin itself (PINB bit 3, simavr's ioport driven by the timer or PORTB) sampled every 16 cycles over four
    // PWM periods (4 x 256 x 64 cycles): exactly all or none of the time at 255 / 0; in fast PWM (duty + 1) / 256
    // of it, within 5 timer ticks (simavr places the timer's edges that closely: 0.419 for 103 / 256 = 0.402).
    int high = 0, n = 0;
    for (std::uint64_t k = 0; k < 4096; ++k, ++n) {
      p.sim.run_until(p.sim.cycle() + 16);
      high += (p.sim.reg(kPINB) >> 3) & 1;
    }
    const double measured = static_cast<double>(high) / n;
    const double expected = c.duty == 0 ? 0.0 : c.duty == 255 ? 1.0 : (c.duty + 1) / 256.0;
    std::printf("     pin 11 high %.4f of the time (expected %.4f)\n", measured, expected);
    const double tolerance = c.duty == 0 || c.duty == 255 ? 0.0 : 5.0 / 256;
    check(p.pwm() == c.duty && p.connected() == c.on && std::fabs(measured - expected) <= tolerance,
          std::string(c.what) + " (OCR2A = " + std::to_string(p.pwm()) + ")");
    t += 20;
    p.run_to(t);
  }

  // The analog input: 1.5 V since boot; the speed frames of T = 0.5 s at 500, 1000 ms carry 1998.
  p.drive(seq++, 500);
  p.run_to(1100);
  const auto at15 = p.outputs(400, 1100);
  check(all_equal(at15, 1988), "1.5 V at A2 (ADC 306): y = 19.88 degC, wire 1988 (got " + list(at15) + ")");
  p.sim.analog(2, 0.2);
  p.run_to(2100);
  const auto at02 = p.outputs(1600, 2100);
  check(all_equal(at02, -609), "0.2 V at A2 (ADC 40): y = -6.09 degC, wire -609 (got " + list(at02) + ")");
  // Against the physical value: y = -10 + 20 V within two ADC steps (20 x 5 / 1024 = 0.098 degC each).
  const double step = 20.0 * 5.0 / 1024.0;
  check(!at15.empty() && std::fabs(at15[0] / 100.0 - 20.0) <= 2 * step && !at02.empty() &&
            std::fabs(at02[0] / 100.0 - (-6.0)) <= 2 * step,
        "both within two ADC steps of -10 + 20 V (20 and -6 degC)");
  std::printf("%s (%.1f s simulated)\n", failures == 0 ? "PASS" : "FAIL", static_cast<double>(p.sim.cycle()) / kHz);
  return failures == 0 ? 0 : 1;
}
