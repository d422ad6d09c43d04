/* wncs serial frame protocol, see wncs_protocol.h and docs/protocol.md. */
#include "wncs_protocol.h"

uint8_t wncs_crc8(const uint8_t* p, uint8_t n) {
  uint8_t crc = 0u;
  uint8_t i, b;
  for (i = 0u; i < n; ++i) {
    crc = (uint8_t)(crc ^ p[i]);
    for (b = 0u; b < 8u; ++b) crc = (uint8_t)((crc & 0x80u) ? (uint8_t)((crc << 1) ^ 0x07u) : (uint8_t)(crc << 1));
  }
  return crc;
}

void wncs_frame_encode(const wncs_frame* f, uint8_t* out) {
  uint16_t v = (uint16_t)f->value;
  out[0] = WNCS_FRAME_SYNC;
  out[1] = f->type;
  out[2] = (uint8_t)(f->seq & 0xFFu);
  out[3] = (uint8_t)(f->seq >> 8);
  out[4] = (uint8_t)(f->ack & 0xFFu);
  out[5] = (uint8_t)(f->ack >> 8);
  out[6] = (uint8_t)(v & 0xFFu);
  out[7] = (uint8_t)(v >> 8);
  out[8] = wncs_crc8(out + 1, WNCS_FRAME_LEN - 2u);
}

void wncs_parser_init(wncs_parser* p) {
  p->n = 0u;
  p->bad_crc = 0u;
}

uint8_t wncs_parser_feed(wncs_parser* p, uint8_t byte, wncs_frame* f) {
  uint8_t i, j;
  if (p->n == 0u && byte != WNCS_FRAME_SYNC) return 0u; /* hunt for the sync byte */
  p->buf[p->n++] = byte;
  if (p->n < WNCS_FRAME_LEN) return 0u;
  if (wncs_crc8(p->buf + 1, WNCS_FRAME_LEN - 2u) == p->buf[WNCS_FRAME_LEN - 1u]) {
    f->type = p->buf[1];
    f->seq = (uint16_t)(p->buf[2] | ((uint16_t)p->buf[3] << 8));
    f->ack = (uint16_t)(p->buf[4] | ((uint16_t)p->buf[5] << 8));
    f->value = (int16_t)(uint16_t)(p->buf[6] | ((uint16_t)p->buf[7] << 8));
    p->n = 0u;
    return 1u;
  }
  /* Corrupt: count it, then restart at the next sync byte inside the buffer (if any). */
  if (p->bad_crc != 0xFFFFu) ++p->bad_crc;
  for (i = 1u; i < WNCS_FRAME_LEN; ++i)
    if (p->buf[i] == WNCS_FRAME_SYNC) break;
  for (j = 0u; i + j < WNCS_FRAME_LEN; ++j) p->buf[j] = p->buf[i + j];
  p->n = j;
  return 0u;
}

void wncs_seq_filter_init(wncs_seq_filter* s) {
  s->last = 0u;
  s->window = 0u;
  s->any = 0u;
  s->stale = 0u;
}

static uint8_t reject(wncs_seq_filter* s) {
  if (s->stale != 0xFFFFu) ++s->stale;
  return 0u;
}

uint8_t wncs_seq_accept_newest(wncs_seq_filter* s, uint16_t seq) {
  uint16_t d = (uint16_t)(seq - s->last);
  if (s->any && (d == 0u || d >= 0x8000u)) return reject(s);
  s->last = seq;
  s->window = 1u;
  s->any = 1u;
  return 1u;
}

uint8_t wncs_seq_accept_once(wncs_seq_filter* s, uint16_t seq) {
  uint16_t d = (uint16_t)(seq - s->last);
  uint16_t back;
  if (!s->any || (d != 0u && d < 0x8000u)) { /* newer: slide the window */
    s->window = (!s->any || d >= 32u) ? 1u : ((s->window << d) | 1u);
    s->last = seq;
    s->any = 1u;
    return 1u;
  }
  back = (uint16_t)(s->last - seq);
  if (back >= 32u || (s->window & ((uint32_t)1u << back))) return reject(s); /* too late, or a duplicate */
  s->window |= (uint32_t)1u << back;
  return 1u;
}
