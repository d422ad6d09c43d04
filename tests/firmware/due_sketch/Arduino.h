// NOT the Arduino SAM core (Debian does not package it): the part of its API that the generated
// sketches use, declared with the signatures of ArduinoCore-sam (cores/arduino: wiring_digital.h,
// wiring_analog.h, wiring.h, WInterrupts.h, Print.h, UARTClass.h), so that the DUE sketch can be
// compiled and linked with arm-none-eabi-g++ for the Cortex-M3 in CI. Definitions:
// arduino_sam_stub.cpp (they do nothing; the test only builds).
#pragma once
#include <stddef.h>
#include <stdint.h>

#define INPUT 0x0
#define OUTPUT 0x1
#define CHANGE 2
#define FALLING 3
#define RISING 4
#define NUM_DIGITAL_PINS 79
#define digitalPinToInterrupt(p) ((p) < NUM_DIGITAL_PINS ? (p) : -1)
#define interrupts() __asm volatile("cpsie i")
#define noInterrupts() __asm volatile("cpsid i")

void pinMode(uint32_t ulPin, uint32_t ulMode);
void analogWrite(uint32_t ulPin, uint32_t ulValue);
uint32_t millis(void);
void attachInterrupt(uint32_t pin, void (*callback)(void), uint32_t mode);

class Print {
 public:
  virtual size_t write(uint8_t) = 0;
  virtual size_t write(const uint8_t* buffer, size_t size);
};

class UARTClass : public Print {
 public:
  void begin(const uint32_t dwBaudRate);
  int available(void);
  int read(void);
  size_t write(const uint8_t c) override;
  using Print::write;
};

extern UARTClass Serial;

void setup(void);
void loop(void);
