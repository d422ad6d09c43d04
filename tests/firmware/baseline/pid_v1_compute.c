/* Baseline for docs/benchmarks.md: the arithmetic of Arduino PID_v1's Compute() (Brett Beauregard,
 * v1.2: P_ON_E, float, output and integral clamped to [0, 255]) on the ATmega328P, 500 calls with
 * varying input, each bracketed by GPIOR0 markers 1/2 for the simavr cycle counter. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

static volatile float input = 0.0f, setpoint = 100.0f;
static float output, output_sum, last_input;
static const float kp = 1.69f, ki = 0.1488f, kd = 0.0f;

static void compute(void) {
  float in = input;
  float error = setpoint - in;
  float d_input = in - last_input;
  output_sum += ki * error;
  if (output_sum > 255.0f)
    output_sum = 255.0f;
  else if (output_sum < 0.0f)
    output_sum = 0.0f;
  float out = kp * error;
  out += output_sum - kd * d_input;
  if (out > 255.0f)
    out = 255.0f;
  else if (out < 0.0f)
    out = 0.0f;
  output = out;
  last_input = in;
}

int main(void) {
  unsigned i;
  float y = 0.0f;
  for (i = 0; i < 500u; ++i) {
    input = y;
    GPIOR0 = 1;
    compute();
    GPIOR0 = 2;
    y = y + 0.0831f * output - 0.08f * y; /* a plant, so the inputs vary like a real run */
  }
  GPIOR0 = 0xFF;
  cli();
  sleep_enable();
  sleep_cpu();
  return 0;
}
