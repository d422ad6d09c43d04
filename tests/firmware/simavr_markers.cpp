// Cycle counts between GPIOR0 markers 1 and 2 of an AVR program that stops by itself (cli + sleep):
// prints "calls N cycles min/mean/max a/b/c". usage: fw_run_simavr_markers FIRMWARE.elf
#include <algorithm>
#include <cstdio>
#include <vector>

#include "avr_sim.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  fwtest::AvrSim sim(argv[1]);
  sim.run_until(16000000ull * 10);  // stops earlier when the program ends
  std::vector<double> c;
  for (std::size_t i = 1; i < sim.markers.size(); ++i)
    if (sim.markers[i].value == 2 && sim.markers[i - 1].value == 1)
      c.push_back(static_cast<double>(sim.markers[i].cycle - sim.markers[i - 1].cycle));
  if (c.empty()) return 1;
  double sum = 0;
  for (double x : c) sum += x;
  std::printf("calls %zu cycles min/mean/max %.0f/%.1f/%.0f\n", c.size(), *std::min_element(c.begin(), c.end()),
              sum / static_cast<double>(c.size()), *std::max_element(c.begin(), c.end()));
  return 0;
}
