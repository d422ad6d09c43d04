// Empty definitions behind the stub Arduino.h (see there), and the core's main(): setup() once, then
// loop() forever. Only built, never run.
#include "Arduino.h"

extern "C" void __cxa_pure_virtual(void) {
  for (;;) {
  }
}

void pinMode(uint32_t, uint32_t) {}
void analogWrite(uint32_t, uint32_t) {}
uint32_t millis(void) { return 0; }
void attachInterrupt(uint32_t, void (*)(void), uint32_t) {}
size_t Print::write(const uint8_t* buffer, size_t size) {
  size_t n = 0;
  while (size--) n += write(*buffer++);
  return n;
}
void UARTClass::begin(const uint32_t) {}
int UARTClass::available(void) { return 0; }
int UARTClass::read(void) { return -1; }
size_t UARTClass::write(const uint8_t) { return 1; }
UARTClass Serial;

int main(void) {
  setup();
  for (;;) loop();
}
