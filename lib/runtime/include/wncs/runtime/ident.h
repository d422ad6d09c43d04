/**
 * @file ident.h
 * The plant node's identification run: the drive sequence the plant board applies to the
 * motor, one drive per sampling period T, while it streams (time, drive, speed) for `wncs sysid fit`
 * (docs/protocol.md, "Identification run"). Two inputs: a step (low for `hold` periods, then high) and a
 * PRBS, a maximum-length binary sequence of an `order`-bit Galois LFSR (period 2^order - 1 bits, each bit
 * held `hold` periods, 1 -> high, 0 -> low), which excites the plant over a band of frequencies where a
 * step excites mostly DC.
 *
 * Portability contract (as controller.h): C99, only <stdint.h>; integers only (no float), no heap, no
 * printf, no static mutable state. All state lives in a struct the caller owns, which keeps its own copy
 * of the configuration (so the configuration can be a local of the caller's init).
 *
 * Typical use on the plant board (lib/codegen/templates/node_plant.c):
 *   wncs_ident_config c = {WNCS_IDENT_PRBS, 500u, 50, 200, 5u, 0u};   (order 0: the smallest that covers
 *   if (wncs_ident_init(&id, &c) != 0) { bad configuration }         the run without repeating)
 *   every T, right after sampling the speed y(kT):
 *     if (wncs_ident_next(&id, &drive)) { apply drive over [kT, (k+1)T); send (k, drive, y(kT)) }
 *     else                               { the run is over: apply 0 }
 */
#ifndef WNCS_RUNTIME_IDENT_H
#define WNCS_RUNTIME_IDENT_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** The identification input. */
typedef enum {
  WNCS_IDENT_OFF = 0,  /**< no identification run (a normal plant node) */
  WNCS_IDENT_STEP = 1, /**< `low` for the first `hold` periods, then `high` to the end */
  WNCS_IDENT_PRBS = 2  /**< maximum-length binary sequence between `low` and `high`, `hold` periods a bit */
} wncs_ident_kind;

/** Smallest and largest PRBS register length (period 2^order - 1 bits). */
#define WNCS_IDENT_ORDER_MIN 2u
#define WNCS_IDENT_ORDER_MAX 16u

typedef struct {
  wncs_ident_kind kind;
  uint16_t samples; /**< length of the run in periods T (>= 1) */
  int16_t low;      /**< drive levels [actuator counts], low < high */
  int16_t high;
  uint16_t hold; /**< step: periods at `low` before the step; PRBS: periods per bit (>= 1) */
  uint8_t order; /**< PRBS register length in [2, 16]; 0: the smallest whose period covers the run */
} wncs_ident_config;

typedef struct {
  wncs_ident_config cfg; /**< the caller's configuration, copied (order resolved) */
  uint16_t k;            /**< drives handed out so far: the next drive is for sample k */
  uint16_t lfsr;         /**< PRBS register (never 0) */
  uint16_t mask;         /**< its feedback mask (wncs_ident_prbs_mask of the order) */
  uint16_t left;         /**< periods left in the current PRBS bit */
  uint8_t bit;           /**< current PRBS bit */
} wncs_ident;

/** The Galois feedback mask of a maximum-length `order`-bit register (order in [2, 16]), else 0. */
uint16_t wncs_ident_prbs_mask(uint8_t order);

/** The smallest PRBS order in [2, 16] whose period (2^order - 1 bits of `hold` periods) covers `samples`
 *  periods, or 16 if none does. 0 if hold is 0. */
uint8_t wncs_ident_prbs_order(uint16_t samples, uint16_t hold);

/** Initialise the run. Returns 0, or -1 for a bad configuration (unknown kind, samples 0, low >= high,
 *  hold 0, order outside [2, 16] and not 0); the state is then a run of 0 samples. */
int wncs_ident_init(wncs_ident* id, const wncs_ident_config* cfg);

/** The drive for the next sample (k = id->k before the call), held over that period: returns 1 and
 *  stores it in *drive, or 0 (and *drive = 0) once the run's `samples` drives were handed out. */
uint8_t wncs_ident_next(wncs_ident* id, int16_t* drive);

/** 1 once the run is over (every drive handed out). */
uint8_t wncs_ident_done(const wncs_ident* id);

#ifdef __cplusplus
}
#endif
#endif
