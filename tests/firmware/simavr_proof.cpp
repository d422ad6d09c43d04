// Toolchain proof: run proof/avr_proof.c in libsimavr, send "abc" then 'q' over the UART, expect the
// echo "bcd", the PWM register OCR2A = 0x5A, and the firmware to stop by itself. Prints the cycles.
#include <cstdio>
#include <string>

#include "avr_sim.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s FIRMWARE.elf\n", argv[0]);
    return 2;
  }
  fwtest::AvrSim sim(argv[1]);
  sim.run_until(16000);  // 1 ms: init done
  sim.send({'a', 'b', 'c'});
  sim.run_until(16000 * 5);
  sim.send({'q'});
  bool still_running = sim.run_until(16000 * 20);
  std::string echo(sim.uart_out.begin(), sim.uart_out.end());
  unsigned ocr = sim.reg(fwtest::kOCR2A);
  uint64_t step = 0;
  for (size_t i = 1; i < sim.markers.size(); ++i)
    if (sim.markers[i].value == 2 && sim.markers[i - 1].value == 1)
      step = sim.markers[i].cycle - sim.markers[i - 1].cycle;
  std::printf("echo=\"%s\" OCR2A=0x%02X stopped=%d cycles=%llu last_echo_cycles=%llu\n", echo.c_str(), ocr,
              !still_running, static_cast<unsigned long long>(sim.cycle()), static_cast<unsigned long long>(step));
  bool ok = echo == "bcd" && ocr == 0x5A && !still_running && step > 0;
  std::printf("%s\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}
