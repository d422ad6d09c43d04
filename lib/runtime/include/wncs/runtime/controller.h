/**
 * @file controller.h
 * The embedded controller of the paper, written once in portable C99: the online delay
 * estimator of section 3 (rules of section 3.1, eq. (4), Table 1), the Smith predictors of section 4
 * (none, classical with a fixed t_m, adaptive with t_m from the estimator, eq. (12); and the digital
 * Smith predictor, a ZOH plant model with a delay line of its outputs), the error
 * structure of eq. (13) and the PI controller of eq. (3) exactly as in Algorithm 1.
 *
 * Portability contract (the same source is compiled into the simulator and flashed by codegen on
 * AVR and Cortex-M3): C99 (GNU C99 on the AVR, for __flash), only <stdint.h> and <stddef.h>; float
 * + - * / and comparisons only (IEEE-754 binary32 on all three targets, so the same bits), no double;
 * no heap, no printf, no static mutable state. All state lives in structs the caller owns.
 *
 * Units: time stamps are uint32_t microseconds from any free-running clock (wrap-around is harmless,
 * only differences are used, e.g. Arduino micros()); delays returned by the estimator are in
 * microseconds; t_m handed to the predictor tables is in seconds (float). Drives are in the actuator's
 * units (8-bit PWM counts 0..255 for the paper's boards).
 *
 * Typical use on the controller board (Algorithm 1):
 *   wncs_ctrl_init(&ctl, &cfg, now_us);
 *   every T:            wncs_ctrl_on_tick(&ctl, now_us);                     (estimator rules, sec. 3.1)
 *   on feedback (s,y):  drive = wncs_ctrl_on_feedback(&ctl, s, y, now_us, &seq);  then transmit
 *                       (seq, drive) and call wncs_ctrl_on_sent(&ctl, seq, now_us).
 */
#ifndef WNCS_RUNTIME_CONTROLLER_H
#define WNCS_RUNTIME_CONTROLLER_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Where the configuration lives. On the AVR (avr-gcc, GNU C) the configuration and its tau table
 *  are read from flash through the `__flash` named address space, so they take no RAM; everywhere
 *  else (and in C++, which has no named address spaces) this is empty and they are ordinary const
 *  data. Declare the configuration `static const WNCS_RT_ROM wncs_ctrl_config cfg = {...};`. */
#if defined(__AVR__) && defined(__FLASH) && !defined(__STRICT_ANSI__) && !defined(__cplusplus)
#define WNCS_RT_ROM __flash
#else
#define WNCS_RT_ROM
#endif

/* A firmware folder written by `wncs codegen` has wncs_runtime_sizes.h next to this header, sizing the
 * arrays below to its predictor (a DFR needs 4 coefficients of 3 tau terms). It is found relative to
 * this file, so every translation unit of the firmware sees the same sizes; elsewhere the defaults
 * hold. The results do not depend on the sizes: unused entries are zero and skipped. */
#if defined(__has_include)
#if __has_include("wncs_runtime_sizes.h")
#include "wncs_runtime_sizes.h"
#endif
#endif
#ifndef WNCS_RT_MAX_COEFFS
/** Maximum number of filter coefficients (powers z^0 .. z^-(MAX-1)) of the predictor G_sp(z). */
#define WNCS_RT_MAX_COEFFS 8
#endif
#ifndef WNCS_RT_MAX_TAU_POWERS
/** Maximum number of tau powers (tau^0 .. tau^(MAX-1)) in each coefficient polynomial. */
#define WNCS_RT_MAX_TAU_POWERS 8
#endif
#ifndef WNCS_RT_DSP_LINE
/** Entries of the digital Smith predictor's delay line (past model outputs m(k-1) .. m(k-N)). It must
 *  hold L = ceil(tm_max_s / T) entries (and the model's own history, n_den - 1): wncs_dsp_line_size()
 *  gives the number a configuration needs, codegen writes exactly that into wncs_runtime_sizes.h (the
 *  paper's T = 0.02 s and tm_max = 1 s: 50 floats, 200 bytes) and 1 for the other predictors. The host
 *  default holds tm_max = 10.24 s at T = 0.02 s. */
#define WNCS_RT_DSP_LINE 512
#endif
/* A firmware runs one predictor: its wncs_runtime_sizes.h defines WNCS_RT_ONLY_PREDICTOR to that
 * kind's number (0 none, 1 CSP, 2 ASP, 3 DSP, the values of wncs_predictor_kind), and the code and
 * state of the others are left out (init then rejects another kind with -2). Undefined (the host, the
 * simulator): every predictor is compiled. */
#if !defined(WNCS_RT_ONLY_PREDICTOR) || WNCS_RT_ONLY_PREDICTOR == 3
#define WNCS_RT_WITH_DSP 1
#else
#define WNCS_RT_WITH_DSP 0
#endif
#if !defined(WNCS_RT_ONLY_PREDICTOR) || WNCS_RT_ONLY_PREDICTOR == 1 || WNCS_RT_ONLY_PREDICTOR == 2
#define WNCS_RT_WITH_TAU_FILTER 1 /* the CSP/ASP filter of eq. (12) from a tau table */
#else
#define WNCS_RT_WITH_TAU_FILTER 0
#endif
/** Number of remembered send stamps (ring indexed by seq % WNCS_RT_SEND_SLOTS); a feedback answering
 *  a message more than this many sends old is treated as unmatched. */
#define WNCS_RT_SEND_SLOTS 32 /* at most 32: wncs_estimator.answered has a bit per slot */
/** Sequence number meaning "answers no message" (e.g. the plant has not received any drive yet). */
#define WNCS_SEQ_NONE 0xFFFFu

/** Which Smith predictor runs between comparators 1 and 2 of Fig. 6. */
typedef enum {
  WNCS_PRED_NONE = 0, /**< no predictor: e2 = e1 = r - y_d */
  WNCS_PRED_CSP = 1,  /**< classical Smith predictor: coefficients evaluated once at cfg.tm_fixed_s */
  WNCS_PRED_ASP = 2,  /**< adaptive Smith predictor: coefficients re-evaluated in the step when t_m changed */
  WNCS_PRED_DSP = 3   /**< digital Smith predictor: G_sp(z) = G_zoh(z) (1 - z^-d), the plant model's output
                           minus the same output d samples ago from a delay line, d = round(t_m / T) with t_m
                           from the estimator clamped to [tm_min_s, tm_max_s]; fixed coefficients */
} wncs_predictor_kind;

/** Which rule of section 3.1 produced the estimate at a tick. */
typedef enum {
  WNCS_RULE_INITIAL = 0,   /**< nothing sent yet: t_m keeps its initial value */
  WNCS_RULE_NORMAL = 1,    /**< one matched arrival since the last tick, RTT < T: t_m = RTT */
  WNCS_RULE_VACANT = 2,    /**< no matched arrival since the last tick: t_m = previous t_m + T */
  WNCS_RULE_REJECTION = 3, /**< several matched arrivals: the most recent is kept, t_m = its RTT */
  WNCS_RULE_DELAYED = 4    /**< one matched arrival, RTT >= T: t_m = RTT (measured continuously) */
} wncs_rule;

/**
 * The predictor G_sp(z) = (1 - G_dm(z)) G_hat(z) of eqs. (9)-(12) as polynomials in tau:
 *   coefficient of z^-k in the numerator   = P(num[k], tau) / P(den[0], tau),  k < n_num
 *   coefficient of z^-k in the denominator = P(den[k], tau) / P(den[0], tau),  k < n_den
 * with P(p, tau) = p[0] + p[1] tau + ... + p[n_pow-1] tau^(n_pow-1), tau in seconds.
 * Filled by the host (lib/sim from discretize::predictor_filter, or codegen) for the chosen series.
 * For the paper's DFR at T = 0.02 s: n_num = n_den = 4, n_pow = 3 (eq. (11)).
 * For WNCS_PRED_DSP the table holds the plant model G_zoh(z) itself (the ZOH discretisation of the
 * plant at T, tau-free): n_pow = 1, num[k][0] / den[k][0] the coefficients of z^-k (the paper's plant at
 * T = 0.02 s: n_num = n_den = 2, 0.08003 z^-1 / (1 - 0.92519 z^-1)); it is evaluated once, at init.
 */
typedef struct {
  uint8_t n_num; /**< 1..WNCS_RT_MAX_COEFFS */
  uint8_t n_den; /**< 1..WNCS_RT_MAX_COEFFS; den[0] must not vanish on [tm_min, tm_max] */
  uint8_t n_pow; /**< 1..WNCS_RT_MAX_TAU_POWERS */
  float num[WNCS_RT_MAX_COEFFS][WNCS_RT_MAX_TAU_POWERS];
  float den[WNCS_RT_MAX_COEFFS][WNCS_RT_MAX_TAU_POWERS];
} wncs_tau_table;

/** The delay estimator's configuration. */
typedef struct {
  uint32_t T_us;          /**< sampling period T [us], > 0 (paper: 20000) */
  uint32_t tm_initial_us; /**< t_m before the first measurement [us] (Table 1: 0) */
  uint32_t tm_cap_us;     /**< the vacant-sampling rule never grows t_m beyond this [us], > 0 */
} wncs_estimator_config;

/** One remembered send stamp (6 bytes on the AVR; whether it was answered is a bit of
 *  wncs_estimator.answered, so a slot has no padding byte). */
typedef struct {
  uint32_t t_us;     /**< send stamp t_1pr */
  uint16_t seq;      /**< message sequence number, WNCS_SEQ_NONE = empty slot */
} wncs_send_slot;

/** The estimator's state (section 3.1, eq. (4)); owned by the caller, usable alone (`wncs estimate`). */
typedef struct {
  wncs_estimator_config cfg;
  wncs_send_slot sent[WNCS_RT_SEND_SLOTS];
  uint32_t answered;     /**< bit i: the send in slot i was answered (duplicates are then ignored) */
  uint8_t any_sent;      /**< 1 after the first send */
  uint16_t n_arrivals;   /**< matched arrivals since the last tick (saturates) */
  uint32_t last_rtt_us;  /**< RTT of the most recent matched arrival since the last tick */
  uint32_t rtt_us;       /**< most recent RTT ever measured (t_2pr - t_1pr of a matched pair) */
  uint32_t tm_us;        /**< current estimate t_m [us] */
  wncs_rule rule;        /**< rule applied at the last tick */
} wncs_estimator;

/** Result of feeding one arrival to the estimator. */
typedef enum {
  WNCS_RECV_MATCHED = 0,   /**< answered a remembered send: an RTT was measured */
  WNCS_RECV_UNMATCHED = 1, /**< WNCS_SEQ_NONE, unknown or forgotten seq: counts as vacant sampling */
  WNCS_RECV_DUPLICATE = 2  /**< this send was already answered: ignored */
} wncs_recv_status;

/** Initialise (all sends forgotten, t_m = tm_initial_us, rule INITIAL). Returns 0, or -1 for a bad
 *  config (T_us == 0 or tm_cap_us == 0), in which case the estimator is still left in a safe state. */
int wncs_estimator_init(wncs_estimator* est, const wncs_estimator_config* cfg);
/** Record that message `seq` (not WNCS_SEQ_NONE) was sent at t_us (the send stamp t_1pr). */
void wncs_estimator_on_send(wncs_estimator* est, uint16_t seq, uint32_t t_us);
/** A feedback arrived at t_us (receive stamp t_2pr) answering message `seq` (the drive the plant had
 *  applied when it sampled), or WNCS_SEQ_NONE. Matching by seq survives loss, duplication, reordering. */
wncs_recv_status wncs_estimator_on_recv(wncs_estimator* est, uint16_t seq, uint32_t t_us);
/** A sampling instant: apply the rules of section 3.1 to the arrivals since the previous tick and
 *  return the new t_m [us]. Equivalent to eq. (4): the sum of v_s consecutive stamp differences
 *  t_pa telescopes to t_2pr(answer) - t_1pr(answered message). */
uint32_t wncs_estimator_on_tick(wncs_estimator* est, uint32_t t_us);

/** The controller's configuration (gains and limits of eq. (3) / Algorithm 1, predictor choice). */
typedef struct {
  float kp;          /**< proportional gain K_P (paper 1.69) */
  float ki;          /**< integral gain K_I per sample (paper 0.1488), eq. (3) */
  float i_thres;     /**< clamp of the integral sum I_sum to [-i_thres, i_thres], > 0 (Algorithm 1) */
  float drive_min;   /**< actuator range (Algorithm 1: constraint(Drive, 0, 255)), drive_min < drive_max */
  float drive_max;
  float setpoint;    /**< reference r (plant output units) */
  wncs_predictor_kind predictor;
  float tm_fixed_s;  /**< CSP delay t_m [s] (paper Figs. 10-11: 0.06) */
  float tm_min_s;    /**< ASP: the estimate is clamped to [tm_min_s, tm_max_s] before use, >= 0 */
  float tm_max_s;       /**< (DSP: also the length of the delay line, L = ceil(tm_max_s / T) samples) */
  uint8_t fractional;   /**< DSP only: 1 = the delay t_m / T is not rounded: linear (first-order Lagrange)
                             interpolation between m(k - floor) and m(k - floor - 1) */
  wncs_estimator_config est;
  wncs_tau_table table; /**< G_sp(z) coefficients as polynomials in tau (CSP and ASP); the model (DSP) */
} wncs_ctrl_config;

#if WNCS_RT_WITH_DSP
/** The digital Smith predictor's state (part of wncs_controller; its own struct so that its fields sit
 *  at small offsets from one pointer, which keeps the AVR code short). */
typedef struct {
  uint16_t len;    /**< line entries in use, wncs_dsp_line_size() (<= WNCS_RT_DSP_LINE) */
  uint16_t head;   /**< line[head] = m(k-1), the newest model output */
  uint16_t L;      /**< L = ceil(tm_max_s / T): the largest delay d, in samples */
  uint16_t d;      /**< current delay: round(t_m / T) (fractional: its floor) */
  uint16_t d_lo, d_hi; /**< the clamp rounded (round() is monotone: round(clamp(p)) = clamp(round(p), d_lo, d_hi)) */
  uint16_t q;      /**< floor(min(t_m, (L + 1) T) / T) */
  uint32_t q_us;   /**< q T [us] */
  uint32_t cap_us; /**< (L + 1) T [us]: estimates beyond it give the same delay */
  uint32_t tm_us;  /**< the estimate the delay was computed from (recomputed on change) */
  float frac;      /**< fractional: t_m / T - d in [0, 1); else 0 */
  float p_lo, p_hi; /**< the clamp [tm_min_s, tm_max_s] in samples, p_hi <= L */
  float inv_T;     /**< 1 / T_us, for the fraction r / T */
  float line[WNCS_RT_DSP_LINE]; /**< ring of past model outputs m(k-1) .. m(k-len) */

} wncs_dsp_state;
#endif

/** The controller's state. */
typedef struct {
  const WNCS_RT_ROM wncs_ctrl_config* cfg; /**< not owned; must outlive the state */
  wncs_estimator est;
  float i_sum;                          /**< integral sum of e2 (Algorithm 1) */
  float b[WNCS_RT_MAX_COEFFS];          /**< current numerator coefficients of G_sp(z), b[k] of z^-k */
  float a[WNCS_RT_MAX_COEFFS];          /**< current denominator coefficients, a[0] = 1 */
  float x[WNCS_RT_MAX_COEFFS];          /**< past drives, x[0] = newest */
  float yp[WNCS_RT_MAX_COEFFS];         /**< past predictor outputs, yp[0] = newest */
  float y;                              /**< predictor output used by the next step's e2 = e1 - y */
  float tm_coeff_s;                     /**< the t_m [s] the coefficients were evaluated at (-1: none) */
#if WNCS_RT_WITH_DSP
  wncs_dsp_state dsp;                   /**< the digital Smith predictor's delay line (DSP only) */
#endif
  float e1, e2;                         /**< last errors of eq. (13) */
  float drive;                          /**< last drive computed */
  uint16_t next_seq;                    /**< sequence number of the next drive message */
  uint32_t steps;                       /**< controller steps taken (feedback arrivals processed) */
  uint32_t rejected_inputs;             /**< NaN/inf feedback values ignored */
  int config_ok;                        /**< 1 when wncs_ctrl_init accepted the configuration */
  /* The periodic mode's newest sample (wncs_ctrl_on_sample / wncs_ctrl_step). */
  uint8_t have_sample;                  /**< 1 once a finite sample arrived */
  uint16_t sample_seq;                  /**< the plant's sequence number of the newest sample */
  uint16_t sample_ack;                  /**< the drive the plant was applying when it took it */
  float sample_y;                       /**< its value y_d */
} wncs_controller;

/** Validate the configuration and reset the state (Algorithm 1 lines 1-2: I_sum = 0, x = y = 0).
 *  Returns 0, or a negative code naming the first bad field: -1 gains/limits, -2 predictor table
 *  (DSP: n_pow != 1, or a model whose den[0] vanishes), -3 t_m range, -4 estimator, -5 DSP delay line
 *  longer than WNCS_RT_DSP_LINE. With a bad config the controller outputs drive_min-clamped zero drive. */
int wncs_ctrl_init(wncs_controller* ctl, const WNCS_RT_ROM wncs_ctrl_config* cfg, uint32_t t_us);
/** Sampling instant: run the estimator rules of section 3.1 (t_m changes only here). */
void wncs_ctrl_on_tick(wncs_controller* ctl, uint32_t t_us);
/** A feedback y_d arrived at t_us answering message `seq` (Algorithm 1 lines 4-15 and 18-21):
 *  e1 = r - y_d, e2 = e1 - y, PI in position form with the clamps, then (ASP) the coefficients for
 *  the current t_m if it changed since they were last evaluated, and the predictor step with x[n] = DRIVE. Returns DRIVE, finite and within [drive_min, drive_max]; *out_seq (if not NULL)
 *  receives the sequence number to send it with. A NaN/inf y_d is ignored: the previous drive is
 *  returned again (with a new seq). */
float wncs_ctrl_on_feedback(wncs_controller* ctl, uint16_t seq, float y_d, uint32_t t_us, uint16_t* out_seq);
/**
 * The periodic mode: the controller keeps the plant's clock. Instead of one step per feedback arrival
 * (wncs_ctrl_on_feedback, Algorithm 1 as printed), the arrivals only update the newest sample and the
 * controller steps once per sampling period T on it, right after wncs_ctrl_on_tick:
 *   on feedback:  wncs_ctrl_on_sample(&ctl, sample_seq, ack, y, now_us);
 *   every T:      wncs_ctrl_on_tick(&ctl, now_us); drive = wncs_ctrl_step(&ctl, now_us, &seq);
 *                 if (seq != WNCS_SEQ_NONE) transmit (seq, drive) and wncs_ctrl_on_sent(&ctl, seq, now_us).
 * A lost sample is a period stepped on the previous one, a duplicate or a stale (reordered) sample
 * changes nothing, so the predictor's model and delay line advance once per period as the plant does.
 * The DSP reads its line at the sample's own round trip in periods, d = (seq of this step) - ack (the
 * plant echoes the drive it applied): y = m(k-1) - m(ack - 1), 0 before the plant applied any drive,
 * no estimate involved; with a plant that applies the newest drive it receives this makes the loop a
 * Markov jump-linear system (docs/analysis.md). CSP and ASP run their filter once per period, the ASP
 * at the estimator's t_m. The estimator keeps measuring round trips from the arrivals.
 */
/** A sample y_d taken by the plant with its own sequence number `sample_seq` (wraps at 65536), tagged
 *  with `ack`, the drive it was applying (WNCS_SEQ_NONE: none yet), arrived at t_us. The estimator sees
 *  every arrival; the sample is kept if it is newer than the one kept (by sample_seq, modulo 2^16, within
 *  half the range) and finite. Returns 1 if it was kept, 0 if not (stale, duplicate or not finite). */
int wncs_ctrl_on_sample(wncs_controller* ctl, uint16_t sample_seq, uint16_t ack, float y_d, uint32_t t_us);
/** One periodic step on the newest sample (PI of eq. (3) with the clamps of Algorithm 1, e2 of eq. (13),
 *  the predictor advanced one period). Returns the drive; *out_seq (if not NULL) receives its sequence
 *  number, or WNCS_SEQ_NONE (nothing to send) while no sample has arrived yet: then no step is taken. */
float wncs_ctrl_step(wncs_controller* ctl, uint32_t t_us, uint16_t* out_seq);
/** Record that the drive with sequence number `seq` was transmitted at t_us (Algorithm 1 line 17). */
void wncs_ctrl_on_sent(wncs_controller* ctl, uint16_t seq, uint32_t t_us);
/** The estimate t_m [s] as the predictor uses it (clamped to [tm_min_s, tm_max_s] for the ASP). */
float wncs_ctrl_tm_s(const wncs_controller* ctl);

/** DSP: the delay line entries a configuration needs, max(L, n_den - 1, 1) with L = ceil(tm_max_s / T)
 *  computed in float exactly as wncs_ctrl_init does (so codegen sizes WNCS_RT_DSP_LINE with it); -1 if
 *  tm_max_s is not finite or negative, T_us is 0, or the line would exceed 65535 entries. */
int32_t wncs_dsp_line_size(const WNCS_RT_ROM wncs_ctrl_config* cfg);

/** Evaluate a tau table at tau [s] into normalised coefficients b[0..n_num-1], a[0..n_den-1] (a[0] = 1),
 *  the rest of b[] and a[] zeroed: one division (1 / P(den[0], tau)), then a product per coefficient.
 *  Returns 0, or -1 if the normaliser is zero or a result is not finite (outputs untouched). */
int wncs_tau_table_eval(const WNCS_RT_ROM wncs_tau_table* table, float tau_s, float* b, float* a);

#ifdef __cplusplus
}
#endif

#endif /* WNCS_RUNTIME_CONTROLLER_H */
