/* Replays a host run's controller events (ticks and feedback arrivals, replay_events.h) on the
 * runtime built for Cortex-M3 under qemu-system-arm -M mps2-an385 -icount shift=10 -semihosting.
 * Prints one line per event: "T <ticks>" or "F <seq> <drive float bits> <ticks>", then "END".
 * <ticks> are SysTick counts (processor clock) around the runtime call minus the empty-measurement
 * overhead; with -icount shift=10 every instruction advances the 25 MHz clock by 25.6 ticks. */
#include <stdint.h>

#include "semihost.h"
#include "wncs_config.h"
#include "wncs/runtime/controller.h"
#include "replay_events.h"

#define SYST_CSR (*(volatile uint32_t*)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t*)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t*)0xE000E018u)

static const wncs_ctrl_config cfg = WNCS_CTRL_CONFIG_INIT;
static wncs_controller ctl;

static uint32_t elapsed(uint32_t t0, uint32_t t1) { return (t0 - t1) & 0xFFFFFFu; }

int main(void) {
  char line[64];
  unsigned pos;
  uint32_t i, t0, t1, overhead;
  SYST_RVR = 0xFFFFFFu;
  SYST_CVR = 0u;
  SYST_CSR = 5u;
  t0 = SYST_CVR;
  t1 = SYST_CVR;
  overhead = elapsed(t0, t1);
  /* The controller's clock and first seq where the host run started them (0, or just before a wrap). */
  if (wncs_ctrl_init(&ctl, &cfg, REPLAY_T0_US) != 0) {
    semihost_puts("config rejected\n");
    return 1;
  }
  ctl.next_seq = (uint16_t)REPLAY_SEQ0;
  for (i = 0u; i < REPLAY_N; ++i) {
    const replay_event* e = &replay_events[i];
    pos = 0u;
    if (e->kind == 0u) {
      t0 = SYST_CVR;
      wncs_ctrl_on_tick(&ctl, e->t_us);
      t1 = SYST_CVR;
      semihost_fmt_str(line, &pos, "T ");
    } else {
      union { uint32_t u; float f; } y, d;
      uint16_t seq = 0u;
      y.u = e->y_bits;
      t0 = SYST_CVR;
      d.f = wncs_ctrl_on_feedback(&ctl, e->ack, y.f, e->t_us, &seq);
      t1 = SYST_CVR;
      wncs_ctrl_on_sent(&ctl, seq, e->t_us);
      semihost_fmt_str(line, &pos, "F ");
      semihost_fmt_u32(line, &pos, seq);
      semihost_fmt_str(line, &pos, " ");
      semihost_fmt_hex32(line, &pos, d.u);
      semihost_fmt_str(line, &pos, " ");
    }
    semihost_fmt_u32(line, &pos, elapsed(t0, t1) - overhead);
    semihost_fmt_str(line, &pos, "\n");
    semihost_puts(line);
  }
  semihost_puts("END\n");
  return 0;
}
