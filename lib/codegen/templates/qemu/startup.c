/* Minimal Cortex-M3 startup for qemu-system-arm -M mps2-an385: vector table, .data copy, .bss
 * zero, main(), then semihosting exit with main's return value. */
#include <stdint.h>

#include "semihost.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
int main(void);

void Reset_Handler(void);
static void Fault_Handler(void) { semihost_puts("fault\n"); semihost_exit(99); }

__attribute__((section(".isr_vector"), used)) const void* const vectors[16] = {
    &_estack, (void*)Reset_Handler, (void*)Fault_Handler, (void*)Fault_Handler, (void*)Fault_Handler,
    (void*)Fault_Handler, (void*)Fault_Handler, 0, 0, 0, 0, 0, 0, 0, 0, 0};

void Reset_Handler(void) {
  uint32_t* src = &_sidata;
  for (uint32_t* dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  semihost_exit(main());
}
