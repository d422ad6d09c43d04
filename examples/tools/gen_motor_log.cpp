// Writes examples/motor-step.csv (or, with --delay, examples/motor-delay.csv) to stdout: synthetic
// logs of the paper's DC motor (see motor_log.hpp for the model, input, sampling and noise). Usage:
//   cmake --build build --target wncs_gen_motor_log
//   build/lib/sysid/wncs_gen_motor_log > examples/motor-step.csv
//   build/lib/sysid/wncs_gen_motor_log --delay > examples/motor-delay.csv
#include <cstdio>
#include <cstring>

#include "motor_log.hpp"

int main(int argc, char** argv) {
  const bool delay = argc == 2 && std::strcmp(argv[1], "--delay") == 0;
  if (argc > 2 || (argc == 2 && !delay)) {
    std::fprintf(stderr, "usage: %s [--delay] > FILE.csv\n", argv[0]);
    return 2;
  }
  const std::string csv = delay ? wncs_examples::motor_delay_log_csv() : wncs_examples::motor_log_csv();
  return std::fwrite(csv.data(), 1, csv.size(), stdout) == csv.size() ? 0 : 1;
}
