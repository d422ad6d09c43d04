// Runs avr_float_ops.elf in simavr and compares every result with the host's IEEE-754 binary32
// arithmetic (x86-64 SSE, round to nearest even). Passes when every result in the normal range (and
// every zero/inf) is bit-identical; results in the subnormal range are only counted: avr-libc rounds
// those differently, and the runtime never works there (its values are drives, speeds and
// coefficients between 1e-6 and 1e4). usage: fw_run_float_ops_check avr_float_ops.elf
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "avr_sim.hpp"
#include "float_ops/float_ops_common.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  fwtest::AvrSim sim(argv[1]);
  sim.run_until(16000000ull * 120);  // the program stops by itself long before
  std::vector<std::uint32_t> got;
  for (std::size_t i = 0; i + 3 < sim.markers.size(); i += 4) {
    std::uint32_t b = 0;
    for (int k = 0; k < 4; ++k) b |= static_cast<std::uint32_t>(sim.markers[i + k].value) << (8 * k);
    got.push_back(b);
  }
  if (got.size() != FO_PAIRS * FO_OPS) {
    std::printf("FAIL: %zu results, expected %u\n", got.size(), FO_PAIRS * FO_OPS);
    return 1;
  }
  const char* names[FO_OPS] = {"add", "sub", "mul", "div", "i16->float", "u32->float"};
  long bad[FO_OPS] = {}, subnormal_diff[FO_OPS] = {};
  std::uint32_t s = FO_SEED;
  std::size_t idx = 0;
  for (unsigned i = 0; i < FO_PAIRS; ++i) {
    volatile float a = fo_float(&s);
    volatile float b = fo_float(&s);
    volatile auto k = static_cast<std::int16_t>(fo_next(&s));
    std::uint32_t sh = fo_next(&s);
    volatile std::uint32_t u = fo_next(&s) >> (sh & 31u);
    float r[FO_OPS] = {a + b, a - b, a * b, a / b, static_cast<float>(k), static_cast<float>(u)};
    for (unsigned j = 0; j < FO_OPS; ++j, ++idx) {
      std::uint32_t hb;
      std::memcpy(&hb, &r[j], 4);
      if (hb == got[idx]) continue;
      if (std::fpclassify(r[j]) == FP_SUBNORMAL) {
        ++subnormal_diff[j];
        continue;
      }
      float g;
      std::memcpy(&g, &got[idx], 4);
      if (bad[j]++ < 5)
        std::printf("%s(%.9g, %.9g): host %.9g, avr %.9g\n", names[j], static_cast<double>(a), static_cast<double>(b),
                    static_cast<double>(r[j]), static_cast<double>(g));
    }
  }
  long total = 0;
  for (unsigned j = 0; j < FO_OPS; ++j) {
    std::printf("%-10s %u results: %ld differ in the normal range, %ld differ in the subnormal range\n", names[j],
                FO_PAIRS, bad[j], subnormal_diff[j]);
    total += bad[j];
  }
  std::printf("%s\n", total == 0 ? "PASS" : "FAIL");
  return total == 0 ? 0 : 1;
}
