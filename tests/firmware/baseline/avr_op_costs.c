/* What one arithmetic operation costs on the ATmega328P with avr-gcc -Os and avr-libc (the cycle
 * budget, docs/codegen.md "Cost on the boards"). Each operation sits between GPIOR0 markers
 * 0x10 + i and 0x02; operands are volatile so nothing is folded; block 0 is empty (the marker and
 * volatile-load overhead, subtracted by the harness avr_op_costs.cpp). Ends with cli + sleep. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <stdint.h>

static volatile float fa = 1.2345f, fb = 98.765f, fr;
static volatile int32_t ia = 123456789, ib = -98765432, ir;
static volatile int64_t lr;
static volatile int16_t sa = 12345, sb = -321;

#define OP(i, expr)     \
  GPIOR0 = 0x10u + (i); \
  expr;                 \
  GPIOR0 = 0x02u;

int main(void) {
  uint8_t rep;
  for (rep = 0; rep < 8; ++rep) {
    OP(0, ir = ia)
    OP(1, fr = fa * fb)
    OP(2, fr = fa + fb)
    OP(3, fr = fa / fb)
    OP(4, fr = fa < fb ? fa : fb)
    OP(5, fr = (float)ia)
    OP(6, ir = (int32_t)sa * sb)
    OP(7, ir = ia * ib)
    OP(8, lr = (int64_t)ia * ib)
    OP(9, ir = (int32_t)(((int64_t)ia * ib) >> 32))
    OP(10, ir = ia / ib)
  }
  cli();
  sleep_enable();
  sleep_cpu();
  return 0;
}
