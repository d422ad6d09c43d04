/* avr-libc's float arithmetic against IEEE-754 binary32 (the UNO must compute the drives the
 * host computes, bit for bit). Draws operand pairs from a 32-bit LCG over every normal exponent, and
 * writes the bits of a+b, a-b, a*b, a/b, (float)int16 and (float)uint32 to GPIOR0, byte by byte, for
 * the harness (float_ops_check.cpp) to compare with the host. Ends with cli + sleep. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <stdint.h>
#include <string.h>

#include "float_ops_common.h"

static void out(float f) {
  uint32_t b;
  memcpy(&b, &f, 4);
  GPIOR0 = (uint8_t)b;
  GPIOR0 = (uint8_t)(b >> 8);
  GPIOR0 = (uint8_t)(b >> 16);
  GPIOR0 = (uint8_t)(b >> 24);
}

int main(void) {
  uint32_t s = FO_SEED;
  uint16_t i;
  uint32_t sh;
  for (i = 0; i < FO_PAIRS; ++i) {
    volatile float a = fo_float(&s);
    volatile float b = fo_float(&s);
    volatile int16_t k = (int16_t)fo_next(&s);
    sh = fo_next(&s);
    volatile uint32_t u = fo_next(&s) >> (sh & 31u);
    out(a + b);
    out(a - b);
    out(a * b);
    out(a / b);
    out((float)k);
    out((float)u);
  }
  cli();
  sleep_enable();
  sleep_cpu();
  return 0;
}
