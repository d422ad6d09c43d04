/* Toolchain proof for Cortex-M3 under qemu: soft-float arithmetic, semihosting output, exit code,
 * and the SysTick counter the instruction-count measurement uses. */
#include <stdint.h>

#include "semihost.h"

#define SYST_CSR (*(volatile uint32_t*)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t*)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t*)0xE000E018u)

static volatile float a = 1.5f, b = 2.25f;

int main(void) {
  SYST_RVR = 0xFFFFFFu;
  SYST_CVR = 0;
  SYST_CSR = 5u; /* enable, processor clock */
  uint32_t t0 = SYST_CVR;
  float c = a * b + 0.125f; /* 3.5 exactly */
  uint32_t t1 = SYST_CVR;
  char buf[64];
  unsigned pos = 0;
  semihost_fmt_str(buf, &pos, "cm3 ok ");
  union {
    float f;
    uint32_t u;
  } bits = {c};
  semihost_fmt_hex32(buf, &pos, bits.u);
  semihost_fmt_str(buf, &pos, " ticks ");
  semihost_fmt_u32(buf, &pos, (t0 - t1) & 0xFFFFFFu);
  semihost_fmt_str(buf, &pos, "\n");
  semihost_puts(buf);
  return c == 3.5f ? 0 : 1;
}
