#include "avr_sim.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdlib>
#include <stdexcept>

namespace wncs::firmware::detail {

namespace {
void no_sleep(avr_t*, avr_cycle_count_t) {}
void quiet_logger(avr_t*, const int, const char*, va_list) {}
}  // namespace

AvrSim::AvrSim(const std::string& elf) {
  avr_global_logger_set(quiet_logger);  // simavr prints "Loaded ..." otherwise; stdout is the caller's
  elf_firmware_t fw{};
  if (elf_read_firmware(elf.c_str(), &fw) != 0) throw std::runtime_error("cannot read firmware " + elf);
  avr_ = avr_make_mcu_by_name("atmega328p");
  if (!avr_) throw std::runtime_error("libsimavr has no atmega328p");
  avr_init(avr_);
  avr_->frequency = 16000000;
  avr_->sleep = no_sleep;  // never usleep() in real time
  avr_->log = 0;           // stdout belongs to the caller
  avr_load_firmware(avr_, &fw);
  avr_->frequency = 16000000;
  avr_->log = 0;
  avr_->vcc = avr_->avcc = avr_->aref = 5000;  // an UNO: 5 V supply, the ADC's AVcc reference

  uint32_t flags = 0;
  avr_ioctl(avr_, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  flags &= ~static_cast<uint32_t>(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
  avr_ioctl(avr_, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);

  uart_irq_ = avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), on_uart_out, this);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), on_xon, this);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF), on_xoff, this);
  avr_register_io_write(avr_, kGPIOR0, on_gpior0, this);
}

AvrSim::~AvrSim() {
  if (avr_) {
    avr_terminate(avr_);
    free(avr_);
  }
}

void AvrSim::on_uart_out(avr_irq_t*, uint32_t value, void* param) {
  auto* self = static_cast<AvrSim*>(param);
  self->uart_out.push_back(static_cast<uint8_t>(value));
  self->uart_out_cycle.push_back(self->avr_->cycle);
}

void AvrSim::on_xon(avr_irq_t*, uint32_t, void* param) {
  auto* self = static_cast<AvrSim*>(param);
  self->xoff_ = false;
  self->pump();
}

void AvrSim::on_xoff(avr_irq_t*, uint32_t, void* param) { static_cast<AvrSim*>(param)->xoff_ = true; }

void AvrSim::on_gpior0(avr_t* avr, avr_io_addr_t addr, uint8_t v, void* param) {
  auto* self = static_cast<AvrSim*>(param);
  avr->data[addr] = v;
  Marker m{v, avr->cycle};
  self->markers.push_back(m);
  if (self->on_marker) self->on_marker(m);
}

void AvrSim::pump() {
  while (!xoff_ && !pending_.empty()) {
    uint8_t b = pending_.front();
    pending_.pop_front();
    avr_raise_irq(uart_irq_, b);
  }
}

void AvrSim::analog(int channel, double volts) {
  const auto mv = static_cast<uint32_t>(std::lround(std::clamp(volts, 0.0, 5.0) * 1000.0));
  avr_raise_irq(avr_io_getirq(avr_, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0 + channel), mv);
}

void AvrSim::pin(char port, int bit, int level) {
  avr_raise_irq(avr_io_getirq(avr_, AVR_IOCTL_IOPORT_GETIRQ(port), bit), level ? 1 : 0);
}

void AvrSim::send(const std::vector<uint8_t>& bytes) {
  pending_.insert(pending_.end(), bytes.begin(), bytes.end());
  pump();
}

bool AvrSim::run_until(uint64_t until) {
  while (avr_->cycle < until) {
    int st = avr_run(avr_);
    if (st == cpu_Done || st == cpu_Crashed) return false;
  }
  return true;
}

}  // namespace wncs::firmware::detail
