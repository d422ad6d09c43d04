// Cycles per arithmetic operation on the ATmega328P (baseline/avr_op_costs.c in simavr), the block
// overhead subtracted: the unit in which docs/codegen.md explains the controller's cycle budget.
// Prints one line per operation and "ops 10"; fails if a block is missing or costs nothing.
// usage: fw_run_avr_op_costs avr_op_costs.elf
#include <algorithm>
#include <cstdio>
#include <vector>

#include "avr_sim.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  fwtest::AvrSim sim(argv[1]);
  sim.run_until(16000000ull);  // stops by itself long before
  const char* names[] = {"(empty block)",
                         "float a * b",
                         "float a + b",
                         "float a / b",
                         "float min(a, b)",
                         "(float) int32",
                         "int16 * int16 -> int32",
                         "int32 * int32 -> int32",
                         "int32 * int32 -> int64",
                         "(int32 * int32 -> int64) >> 32",
                         "int32 / int32"};
  constexpr int kOps = 11;
  std::vector<std::vector<double>> c(kOps);
  for (std::size_t i = 1; i < sim.markers.size(); ++i) {
    unsigned b = sim.markers[i - 1].value;
    if (sim.markers[i].value == 0x02 && b >= 0x10 && b < 0x10 + kOps)
      c[b - 0x10].push_back(static_cast<double>(sim.markers[i].cycle - sim.markers[i - 1].cycle));
  }
  for (auto& v : c) {
    if (v.empty()) return 1;
    std::sort(v.begin(), v.end());
  }
  double base = c[0][c[0].size() / 2];
  int ok = 0;
  for (int k = 1; k < kOps; ++k) {
    double med = c[k][c[k].size() / 2] - base;
    std::printf("%-32s %6.0f cycles\n", names[k], med);
    ok += med > 0 ? 1 : 0;
  }
  std::printf("ops %d\n", ok);
  return ok == kOps - 1 ? 0 : 1;
}
