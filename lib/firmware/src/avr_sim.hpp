#pragma once
// A small C++ wrapper around libsimavr for the firmware tests: load an ELF for the ATmega328P at
// 16 MHz, inject UART bytes (respecting the UART's XON/XOFF flow control), collect UART output,
// read data-space registers (OCR2A = the PWM duty), and time-stamp GPIOR0 marker writes with the
// simulated cycle counter. The simulation never sleeps in real time.
#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <vector>

extern "C" {
#include <simavr/avr_adc.h>
#include <simavr/avr_ioport.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_io.h>
#include <simavr/sim_irq.h>
}

namespace wncs::firmware::detail {

/// Data-space addresses of the ATmega328P registers the tests read (datasheet, register summary).
inline constexpr uint16_t kGPIOR0 = 0x3E;
inline constexpr uint16_t kOCR2A = 0xB3;

struct Marker {
  uint8_t value;
  uint64_t cycle;
};

class AvrSim {
 public:
  /// Load `elf` (throws std::runtime_error if it cannot be read).
  explicit AvrSim(const std::string& elf);
  ~AvrSim();
  AvrSim(const AvrSim&) = delete;
  AvrSim& operator=(const AvrSim&) = delete;

  /// Queue bytes for the UART receiver; they enter as fast as the UART accepts them.
  void send(const std::vector<uint8_t>& bytes);
  /// Run until cycle `until` or until the firmware stops; returns false if it stopped/crashed.
  bool run_until(uint64_t until);
  uint64_t cycle() const { return avr_->cycle; }
  uint64_t frequency() const { return avr_->frequency; }
  int state() const { return avr_->state; }
  uint8_t reg(uint16_t addr) const { return avr_->data[addr]; }
  /// Drive input pin `bit` of I/O port `port` ('B', 'C', 'D') to `level` (0 or 1), as an external signal
  /// would: an edge on PD2 is INT0's.
  void pin(char port, int bit, int level);
  /// Hold the analog input ADC<channel> (A0..A5 of the UNO) at `volts` (0..5 V, whole mV, as simavr takes it).
  void analog(int channel, double volts);
  /// Continue at flash byte address `pc`, as a corrupted return address would (the watchdog tests hang the
  /// firmware this way in an endless loop of its own, e.g. avr-libc's `__stop_program`).
  void jump(uint32_t pc) { avr_->pc = pc; }

  std::deque<uint8_t> uart_out;                  ///< bytes the firmware transmitted, in order
  std::vector<uint64_t> uart_out_cycle;          ///< cycle of each transmitted byte (appended with uart_out)
  std::vector<Marker> markers;                   ///< every write to GPIOR0
  std::function<void(const Marker&)> on_marker;  ///< called on each GPIOR0 write

 private:
  static void on_uart_out(avr_irq_t*, uint32_t value, void* param);
  static void on_xon(avr_irq_t*, uint32_t, void* param);
  static void on_xoff(avr_irq_t*, uint32_t, void* param);
  static void on_gpior0(avr_t*, avr_io_addr_t addr, uint8_t v, void* param);
  void pump();

  avr_t* avr_ = nullptr;
  avr_irq_t* uart_irq_ = nullptr;
  std::deque<uint8_t> pending_;
  bool xoff_ = false;
};

}  // namespace wncs::firmware::detail
