// NOT the Arduino SAM core (Debian does not package it): the part of its API that the generated
// sketches use, declared with the signatures of ArduinoCore-sam (cores/arduino: wiring_digital.h,
// wiring_analog.h, variant.h, wiring.h, WInterrupts.h, watchdog.h, Print.h, UARTClass.h), so that the DUE sketch can be
// compiled and linked with arm-none-eabi-g++ for the Cortex-M3 in CI. Definitions:
// arduino_sam_stub.cpp (they do nothing; the test only builds).
#pragma once
#include <stddef.h>
#include <stdint.h>

#define LOW 0x0
#define HIGH 0x1
#define LED_BUILTIN 13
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
void digitalWrite(uint32_t ulPin, uint32_t ulVal);
void analogWrite(uint32_t ulPin, uint32_t ulValue);
void analogWriteResolution(int res);
void analogReadResolution(int res);
uint32_t analogRead(uint32_t ulPin);
// variant.h of the DUE: the analog inputs A0..A11 are pins 54..65, the DAC outputs 66 and 67.
static const uint8_t A0 = 54;
static const uint8_t DAC0 = 66;
uint32_t millis(void);
void attachInterrupt(uint32_t pin, void (*callback)(void), uint32_t mode);
// watchdog.h: the core calls watchdogSetup() from init(); its weak default disables the watchdog (WDT_MR is
// write-once), a sketch that defines it may enable it instead.
void watchdogEnable(uint32_t timeout);
void watchdogReset(void);
void watchdogSetup(void);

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
  int availableForWrite(void);
  size_t write(const uint8_t c) override;
  using Print::write;
};

extern UARTClass Serial;

void setup(void);
void loop(void);
