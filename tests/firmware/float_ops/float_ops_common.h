/* Shared by the AVR program and the host check: the operand generator (C99 and C++). */
#ifndef FLOAT_OPS_COMMON_H
#define FLOAT_OPS_COMMON_H
#include <stdint.h>
#include <string.h>

#define FO_SEED 12345u
#define FO_PAIRS 3000u
#define FO_OPS 6u

static inline uint32_t fo_next(uint32_t* s) {
  *s = *s * 1664525u + 1013904223u;
  return *s;
}
/* A float with a random sign, a normal exponent (1..253) and a random mantissa. */
static inline float fo_float(uint32_t* s) {
  uint32_t r = fo_next(s);
  uint32_t e = 1u + ((r >> 24) % 253u);
  uint32_t m = fo_next(s) & 0x7FFFFFu;
  uint32_t bits = ((r & 1u) << 31) | (e << 23) | m;
  float f;
  memcpy(&f, &bits, 4);
  return f;
}
#endif
