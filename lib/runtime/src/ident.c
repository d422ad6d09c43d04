/* The plant node's identification run: a step or a PRBS drive sequence. Portable C99, see ident.h. */
#include "wncs/runtime/ident.h"

/* Feedback masks of maximum-length Galois LFSRs of 2..16 bits (the taps of a primitive polynomial; for
 * example 16: x^16 + x^15 + x^13 + x^4 + 1); tests/runtime_ident_test.cpp checks that each has period
 * 2^order - 1. Compares, not a table or a switch (which GCC turns into one): a const table would be copied
 * to RAM on the AVR. */
uint16_t wncs_ident_prbs_mask(uint8_t order) {
  if (order == 2u)
    return 0x0003u;
  else if (order == 3u)
    return 0x0006u;
  else if (order == 4u)
    return 0x000Cu;
  else if (order == 5u)
    return 0x0014u;
  else if (order == 6u)
    return 0x0030u;
  else if (order == 7u)
    return 0x0060u;
  else if (order == 8u)
    return 0x00B8u;
  else if (order == 9u)
    return 0x0110u;
  else if (order == 10u)
    return 0x0240u;
  else if (order == 11u)
    return 0x0500u;
  else if (order == 12u)
    return 0x0E08u;
  else if (order == 13u)
    return 0x1C80u;
  else if (order == 14u)
    return 0x3802u;
  else if (order == 15u)
    return 0x6000u;
  else if (order == 16u)
    return 0xD008u;
  return 0u;
}

uint8_t wncs_ident_prbs_order(uint16_t samples, uint16_t hold) {
  uint8_t n;
  if (hold == 0u) return 0u;
  for (n = WNCS_IDENT_ORDER_MIN; n < WNCS_IDENT_ORDER_MAX; ++n) {
    uint32_t periods = (((uint32_t)1u << n) - 1u) * (uint32_t)hold;
    if (periods >= (uint32_t)samples) return n;
  }
  return (uint8_t)WNCS_IDENT_ORDER_MAX;
}

/* One register step: the bit shifted out is the sequence's next bit. */
static uint8_t lfsr_step(wncs_ident* id) {
  uint8_t out = (uint8_t)(id->lfsr & 1u);
  id->lfsr = (uint16_t)(id->lfsr >> 1);
  if (out) id->lfsr = (uint16_t)(id->lfsr ^ id->mask);
  return out;
}

int wncs_ident_init(wncs_ident* id, const wncs_ident_config* cfg) {
  int bad = 0;
  id->cfg = *cfg;
  id->k = 0u;
  id->lfsr = 1u;
  id->left = 0u;
  id->bit = 0u;
  id->mask = 0u;
  if (cfg->kind != WNCS_IDENT_STEP && cfg->kind != WNCS_IDENT_PRBS) bad = 1;
  if (cfg->samples == 0u || cfg->low >= cfg->high || cfg->hold == 0u) bad = 1;
  if (cfg->kind == WNCS_IDENT_PRBS) {
    if (cfg->order == 0u) id->cfg.order = wncs_ident_prbs_order(cfg->samples, cfg->hold);
    id->mask = wncs_ident_prbs_mask(id->cfg.order);
    if (id->mask == 0u) bad = 1;
  }
  if (bad) {
    id->cfg.samples = 0u; /* a run of nothing: wncs_ident_next returns 0 at once */
    return -1;
  }
  return 0;
}

uint8_t wncs_ident_next(wncs_ident* id, int16_t* drive) {
  if (id->k >= id->cfg.samples) {
    *drive = 0;
    return 0u;
  }
  if (id->cfg.kind == WNCS_IDENT_STEP) {
    *drive = id->k < id->cfg.hold ? id->cfg.low : id->cfg.high;
  } else {
    if (id->left == 0u) {
      id->bit = lfsr_step(id);
      id->left = id->cfg.hold;
    }
    --id->left;
    *drive = id->bit ? id->cfg.high : id->cfg.low;
  }
  ++id->k;
  return 1u;
}

uint8_t wncs_ident_done(const wncs_ident* id) { return (uint8_t)(id->k >= id->cfg.samples); }
