// Writes examples/motor-step.csv to stdout: a synthetic step-response log of the paper's DC motor
// (see motor_log.hpp for the model, input, sampling and noise). Usage:
//   cmake --build build --target wncs_gen_motor_log
//   build/lib/sysid/wncs_gen_motor_log > examples/motor-step.csv
#include <cstdio>

#include "motor_log.hpp"

int main() {
  const std::string csv = wncs_examples::motor_log_csv();
  return std::fwrite(csv.data(), 1, csv.size(), stdout) == csv.size() ? 0 : 1;
}
