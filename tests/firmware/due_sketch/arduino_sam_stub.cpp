// Empty definitions behind the stub Arduino.h (see there), and the core's main(): setup() once, then
// loop() forever. Only built, never run.
#include "Arduino.h"

extern "C" void __cxa_pure_virtual(void) {
  for (;;) {
  }
}

void pinMode(uint32_t, uint32_t) {}
void digitalWrite(uint32_t, uint32_t) {}
void analogWrite(uint32_t, uint32_t) {}
void analogWriteResolution(int) {}
void analogReadResolution(int) {}
uint32_t analogRead(uint32_t) { return 0; }
void watchdogEnable(uint32_t) {}
void watchdogReset(void) {}
// The core's default (weak), as in ArduinoCore-sam watchdog.cpp: a sketch's own definition replaces it.
__attribute__((weak)) void watchdogSetup(void) {}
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
int UARTClass::availableForWrite(void) { return 128; }
size_t UARTClass::write(const uint8_t) { return 1; }
UARTClass Serial;

int main(void) {
  watchdogSetup();  // the core's init() does this first
  setup();
  for (;;) loop();
}
