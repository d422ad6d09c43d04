/* Online delay estimator of section 3.1 / eq. (4) (Table 1). Portable C99, see controller.h. */
#include "wncs/runtime/controller.h"

typedef char wncs_slots_fit_the_answered_mask[WNCS_RT_SEND_SLOTS <= 32 ? 1 : -1];

static void clear_slots(wncs_estimator* est) {
  size_t i;
  for (i = 0; i < WNCS_RT_SEND_SLOTS; ++i) {
    est->sent[i].seq = WNCS_SEQ_NONE;
    est->sent[i].t_us = 0;
  }
  est->answered = 0;
}

int wncs_estimator_init(wncs_estimator* est, const wncs_estimator_config* cfg) {
  int bad = (cfg->T_us == 0u || cfg->tm_cap_us == 0u);
  est->cfg = *cfg;
  if (est->cfg.T_us == 0u) est->cfg.T_us = 1u;
  if (est->cfg.tm_cap_us == 0u) est->cfg.tm_cap_us = 1u;
  if (est->cfg.tm_initial_us > est->cfg.tm_cap_us) est->cfg.tm_initial_us = est->cfg.tm_cap_us;
  clear_slots(est);
  est->any_sent = 0;
  est->n_arrivals = 0;
  est->last_rtt_us = 0;
  est->rtt_us = 0;
  est->tm_us = est->cfg.tm_initial_us;
  est->rule = WNCS_RULE_INITIAL;
  return bad ? -1 : 0;
}

void wncs_estimator_on_send(wncs_estimator* est, uint16_t seq, uint32_t t_us) {
  wncs_send_slot* s;
  uint8_t i;
  if (seq == WNCS_SEQ_NONE) return;
  i = (uint8_t)(seq % WNCS_RT_SEND_SLOTS);
  s = &est->sent[i];
  s->seq = seq;
  s->t_us = t_us;
  est->answered &= ~((uint32_t)1u << i);
  est->any_sent = 1;
}

wncs_recv_status wncs_estimator_on_recv(wncs_estimator* est, uint16_t seq, uint32_t t_us) {
  wncs_send_slot* s;
  uint32_t bit;
  uint8_t i;
  if (seq == WNCS_SEQ_NONE) return WNCS_RECV_UNMATCHED;
  i = (uint8_t)(seq % WNCS_RT_SEND_SLOTS);
  s = &est->sent[i];
  if (s->seq != seq) return WNCS_RECV_UNMATCHED;
  bit = (uint32_t)1u << i;
  if (est->answered & bit) return WNCS_RECV_DUPLICATE;
  est->answered |= bit;
  /* Unsigned difference: correct across clock wrap-around. */
  est->last_rtt_us = t_us - s->t_us;
  if (est->last_rtt_us > est->cfg.tm_cap_us) est->last_rtt_us = est->cfg.tm_cap_us;
  est->rtt_us = est->last_rtt_us;
  if (est->n_arrivals < 0xFFFFu) ++est->n_arrivals;
  return WNCS_RECV_MATCHED;
}

uint32_t wncs_estimator_on_tick(wncs_estimator* est, uint32_t t_us) {
  (void)t_us; /* the rules depend only on what arrived since the previous tick */
  if (est->n_arrivals == 0u) {
    if (!est->any_sent) {
      est->rule = WNCS_RULE_INITIAL;
    } else {
      /* Vacant sampling: the previous estimate plus one sampling period (capped). */
      uint32_t room = est->cfg.tm_cap_us - (est->tm_us < est->cfg.tm_cap_us ? est->tm_us : est->cfg.tm_cap_us);
      est->tm_us += (est->cfg.T_us < room ? est->cfg.T_us : room);
      est->rule = WNCS_RULE_VACANT;
    }
  } else {
    est->tm_us = est->last_rtt_us;
    if (est->n_arrivals > 1u)
      est->rule = WNCS_RULE_REJECTION;
    else
      est->rule = est->last_rtt_us < est->cfg.T_us ? WNCS_RULE_NORMAL : WNCS_RULE_DELAYED;
  }
  est->n_arrivals = 0;
  return est->tm_us;
}
