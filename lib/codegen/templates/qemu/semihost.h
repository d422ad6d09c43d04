/* ARM semihosting (bkpt 0xAB) for the Cortex-M3 tests under qemu-system-arm -semihosting. */
#ifndef WNCS_SEMIHOST_H
#define WNCS_SEMIHOST_H
#include <stdint.h>

static inline int semihost_call(int op, const void* arg) {
  register int r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}
/** Write a NUL-terminated string to the host's stdout (SYS_WRITE0). */
static inline void semihost_puts(const char* s) { semihost_call(0x04, s); }
/** End the emulation with an exit code (SYS_EXIT_EXTENDED, ADP_Stopped_ApplicationExit). */
static inline void semihost_exit(int code) {
  uint32_t block[2] = {0x20026u, (uint32_t)code};
  semihost_call(0x20, block);
  for (;;) {
  }
}
/** Append the decimal text of v to buf at *pos (no printf on the target). */
static inline void semihost_fmt_u32(char* buf, unsigned* pos, uint32_t v) {
  char tmp[10];
  unsigned n = 0;
  do {
    tmp[n++] = (char)('0' + v % 10u);
    v /= 10u;
  } while (v);
  while (n) buf[(*pos)++] = tmp[--n];
  buf[*pos] = 0;
}
static inline void semihost_fmt_hex32(char* buf, unsigned* pos, uint32_t v) {
  for (int i = 7; i >= 0; --i) buf[(*pos)++] = "0123456789abcdef"[(v >> (4 * i)) & 15u];
  buf[*pos] = 0;
}
static inline void semihost_fmt_str(char* buf, unsigned* pos, const char* s) {
  while (*s) buf[(*pos)++] = *s++;
  buf[*pos] = 0;
}
#endif
