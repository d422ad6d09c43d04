/* Toolchain proof for the ATmega328P (UNO) under simavr: UART RX interrupt into a ring buffer, echo
 * every byte + 1, a Timer2 PWM duty written to OCR2A, GPIOR0 markers the harness times with its
 * cycle counter. 'q' ends the run (cli + sleep: simavr reports cpu_Done). */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <stdint.h>

static volatile uint8_t ring[16];
static volatile uint8_t head, tail;

ISR(USART_RX_vect) {
  uint8_t b = UDR0;
  ring[head & 15u] = b;
  head = (uint8_t)(head + 1u);
}

static void put(uint8_t b) {
  while (!(UCSR0A & _BV(UDRE0))) {
  }
  UDR0 = b;
}

int main(void) {
  UCSR0A = _BV(U2X0);
  UBRR0 = 16; /* 115200 baud at 16 MHz with U2X */
  UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);
  UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
  TCCR2A = _BV(COM2A1) | _BV(WGM21) | _BV(WGM20); /* fast PWM on OC2A (pin 11) */
  TCCR2B = _BV(CS22);
  OCR2A = 0x5A;
  GPIOR0 = 0xA0; /* marker: ready */
  sei();
  for (;;) {
    if (tail != head) {
      uint8_t b = ring[tail & 15u];
      tail = (uint8_t)(tail + 1u);
      if (b == 'q') break;
      GPIOR0 = 1;
      put((uint8_t)(b + 1u));
      GPIOR0 = 2;
    }
  }
  while (!(UCSR0A & _BV(TXC0)) && !(UCSR0A & _BV(UDRE0))) {
  }
  GPIOR0 = 0xFF;
  cli();
  sleep_enable();
  sleep_cpu();
  return 0;
}
