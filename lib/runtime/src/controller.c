/* The controller of Algorithm 1: estimator + Smith predictor (eq. (12)) + PI (eq. (3)).
 * Portable C99, float only (+ - * / and comparisons: bit-identical on x86-64, AVR and Cortex-M3),
 * no heap, no globals, no libm (see controller.h). */
#include "wncs/runtime/controller.h"

static float clampf(float v, float lo, float hi) { return v < lo ? lo : (v > hi ? hi : v); }

/* Bit tests instead of isfinite() and == 0.0f: on the AVR each of those is a call into avr-libc, and
 * the control step runs them a dozen times. (C99 allows type punning through a union.) */
typedef union {
  float f;
  uint32_t u;
} wncs_bits;
static int finite_f(float v) {
  wncs_bits b;
  b.f = v;
  return (b.u & 0x7F800000u) != 0x7F800000u;
}
static int zero_f(float v) {
  wncs_bits b;
  b.f = v;
  return (b.u << 1) == 0u; /* +0 or -0 */
}

/* Horner, ascending coefficients, from the highest non-zero one: a zero row costs nothing and the
 * result is bit-identical to the full loop (0 * tau + 0 = 0 for the finite tau >= 0 used here). */
static float poly_eval(const WNCS_RT_ROM float* p, uint8_t n, float tau) {
  float acc;
  while (n > 0u && zero_f(p[n - 1u])) --n;
  if (n == 0u) return 0.0f;
  acc = p[--n];
  while (n > 0u) {
    --n;
    acc = acc * tau;
    if (!zero_f(p[n])) acc += p[n];
  }
  return acc;
}

int wncs_tau_table_eval(const WNCS_RT_ROM wncs_tau_table* t, float tau_s, float* b, float* a) {
  float d0, inv, v;
  float bb[WNCS_RT_MAX_COEFFS], aa[WNCS_RT_MAX_COEFFS];
  uint8_t k, n_num = t->n_num, n_den = t->n_den, n_pow = t->n_pow;
  if (n_num < 1u || n_num > WNCS_RT_MAX_COEFFS || n_den < 1u || n_den > WNCS_RT_MAX_COEFFS || n_pow < 1u ||
      n_pow > WNCS_RT_MAX_TAU_POWERS || !finite_f(tau_s))
    return -1;
  d0 = poly_eval(t->den[0], n_pow, tau_s);
  if (!finite_f(d0) || zero_f(d0)) return -1;
  inv = 1.0f / d0; /* the only division: every coefficient shares the normaliser P(den[0], tau) */
  if (!finite_f(inv)) return -1;
  for (k = 0; k < WNCS_RT_MAX_COEFFS; ++k) {
    bb[k] = 0.0f;
    aa[k] = 0.0f;
  }
  for (k = 0; k < n_num; ++k) {
    v = poly_eval(t->num[k], n_pow, tau_s);
    if (zero_f(v)) continue;
    bb[k] = v * inv;
    if (!finite_f(bb[k])) return -1;
  }
  aa[0] = 1.0f;
  for (k = 1; k < n_den; ++k) {
    v = poly_eval(t->den[k], n_pow, tau_s);
    if (zero_f(v)) continue;
    aa[k] = v * inv;
    if (!finite_f(aa[k])) return -1;
  }
  for (k = 0; k < WNCS_RT_MAX_COEFFS; ++k) {
    b[k] = bb[k];
    a[k] = aa[k];
  }
  return 0;
}

static float predictor_tm(const wncs_controller* ctl) {
  const WNCS_RT_ROM wncs_ctrl_config* c = ctl->cfg;
  if (c->predictor == WNCS_PRED_CSP) return c->tm_fixed_s;
  return clampf((float)ctl->est.tm_us * 1e-6f, c->tm_min_s, c->tm_max_s);
}

static void reset_filter(wncs_controller* ctl) {
  uint8_t k;
  for (k = 0; k < WNCS_RT_MAX_COEFFS; ++k) {
    ctl->x[k] = 0.0f;
    ctl->yp[k] = 0.0f;
  }
#if WNCS_RT_WITH_DSP
  {
    uint16_t j;
    for (j = 0; j < WNCS_RT_DSP_LINE; ++j) ctl->dsp.line[j] = 0.0f;
    ctl->dsp.head = 0;
  }
#endif
  ctl->y = 0.0f;
}

/* L = ceil(tm_max / T) in samples, in float with the microsecond period (exact for whole multiples:
 * tm_max = 1 s, T = 20000 us gives 1e6 / 2e4 = 50 exactly); 0xFFFFFFFF if out of range. */
static uint32_t dsp_line_samples(float tm_max_s, uint32_t T_us) {
  float q;
  uint32_t L;
  if (T_us == 0u || !finite_f(tm_max_s) || !(tm_max_s >= 0.0f)) return 0xFFFFFFFFu;
  q = tm_max_s * 1e6f / (float)T_us;
  if (!(q <= 65535.0f)) return 0xFFFFFFFFu;
  L = (uint32_t)q;
  if ((float)L < q) ++L;
  return L;
}

int32_t wncs_dsp_line_size(const WNCS_RT_ROM wncs_ctrl_config* cfg) {
  uint32_t L = dsp_line_samples(cfg->tm_max_s, cfg->est.T_us);
  uint32_t hist = cfg->table.n_den > 1u ? (uint32_t)cfg->table.n_den - 1u : 1u;
  if (L == 0xFFFFFFFFu) return -1;
  return (int32_t)(L > hist ? L : hist);
}

#if WNCS_RT_WITH_DSP
/* The DSP's model from its tau-free table (n_pow = 1), normalised by den z^-0 once; its delay line
 * and the clamp in samples. Returns 0, -2 (model) or -5 (line longer than WNCS_RT_DSP_LINE). */
static int dsp_init(wncs_controller* ctl, const WNCS_RT_ROM wncs_ctrl_config* cfg) {
  const WNCS_RT_ROM wncs_tau_table* t = &cfg->table;
  wncs_dsp_state* s = &ctl->dsp;
  const uint8_t nb = t->n_num, na = t->n_den;
  int32_t n;
  float inv, T;
  uint8_t k;
  if (t->n_pow != 1u || nb < 1u || nb > WNCS_RT_MAX_COEFFS || na < 1u || na > WNCS_RT_MAX_COEFFS) return -2;
  if (!finite_f(t->den[0][0]) || zero_f(t->den[0][0])) return -2;
  inv = 1.0f / t->den[0][0];
  for (k = 0; k < WNCS_RT_MAX_COEFFS; ++k) {
    float b = k < nb ? t->num[k][0] * inv : 0.0f, a = k == 0u ? 1.0f : (k < na ? t->den[k][0] * inv : 0.0f);
    if (!finite_f(b) || !finite_f(a)) return -2;
    ctl->b[k] = b;
    ctl->a[k] = a;
  }
  n = wncs_dsp_line_size(cfg);
  if (n < 0 || n > WNCS_RT_DSP_LINE) return -5;
  T = (float)cfg->est.T_us;
  s->len = (uint16_t)n;
  s->L = (uint16_t)dsp_line_samples(cfg->tm_max_s, cfg->est.T_us);
  s->inv_T = 1.0f / T;
  s->cap_us = (uint32_t)(s->L + 1u) * cfg->est.T_us;
  s->p_lo = cfg->tm_min_s * 1e6f * s->inv_T;
  s->p_hi = cfg->tm_max_s * 1e6f * s->inv_T;
  if (s->p_hi > (float)s->L) s->p_hi = (float)s->L;
  if (s->p_lo > s->p_hi) s->p_lo = s->p_hi;
  s->d_lo = (uint16_t)(s->p_lo + 0.5f);
  s->d_hi = (uint16_t)(s->p_hi + 0.5f);
  if (s->d_hi > s->L) s->d_hi = s->L;
  return 0;
}
#endif

int wncs_ctrl_init(wncs_controller* ctl, const WNCS_RT_ROM wncs_ctrl_config* cfg, uint32_t t_us) {
  uint8_t k;
  int status = 0;
  const wncs_predictor_kind kind = cfg->predictor;
  wncs_estimator_config est_cfg = cfg->est; /* a RAM copy: the estimator takes a generic pointer */
  (void)t_us;
  ctl->cfg = cfg;
  ctl->i_sum = 0.0f;
  ctl->e1 = ctl->e2 = 0.0f;
  ctl->drive = 0.0f;
  ctl->next_seq = 0;
  ctl->steps = 0;
  ctl->rejected_inputs = 0;
  ctl->tm_coeff_s = -1.0f;
  ctl->have_sample = 0u;
  ctl->sample_seq = ctl->sample_ack = WNCS_SEQ_NONE;
  ctl->sample_y = 0.0f;
  for (k = 0; k < WNCS_RT_MAX_COEFFS; ++k) {
    ctl->b[k] = 0.0f;
    ctl->a[k] = 0.0f;
  }
  ctl->a[0] = 1.0f;
#if WNCS_RT_WITH_DSP
  {
    wncs_dsp_state* d = &ctl->dsp;
    d->len = 1;
    d->L = d->d = d->d_lo = d->d_hi = d->q = 0;
    d->q_us = d->cap_us = 0;
    d->tm_us = 0xFFFFFFFFu; /* no delay computed yet */
    d->frac = d->p_lo = d->p_hi = d->inv_T = 0.0f;
  }
#endif
  reset_filter(ctl);
  if (wncs_estimator_init(&ctl->est, &est_cfg) != 0) status = -4;
  if (!finite_f(cfg->kp) || !finite_f(cfg->ki) || !finite_f(cfg->i_thres) || !(cfg->i_thres > 0.0f) ||
      !finite_f(cfg->drive_min) || !finite_f(cfg->drive_max) || !(cfg->drive_min < cfg->drive_max) ||
      !finite_f(cfg->setpoint))
    status = -1;
#ifdef WNCS_RT_ONLY_PREDICTOR
  else if ((int)kind != WNCS_RT_ONLY_PREDICTOR) /* this firmware was built for another predictor */
    status = -2;
#endif
  else if (kind != WNCS_PRED_NONE && kind != WNCS_PRED_CSP && kind != WNCS_PRED_ASP && kind != WNCS_PRED_DSP)
    status = -2;
  else if ((kind == WNCS_PRED_ASP || kind == WNCS_PRED_DSP) &&
           (!finite_f(cfg->tm_min_s) || !finite_f(cfg->tm_max_s) || !(cfg->tm_min_s >= 0.0f) ||
            !(cfg->tm_min_s <= cfg->tm_max_s)))
    status = -3;
  else if (kind == WNCS_PRED_CSP && (!finite_f(cfg->tm_fixed_s) || !(cfg->tm_fixed_s >= 0.0f)))
    status = -3;
#if WNCS_RT_WITH_DSP
  else if (kind == WNCS_PRED_DSP)
    status = dsp_init(ctl, cfg); /* the model's coefficients, once: no tau, nothing to update later */
#endif
#if WNCS_RT_WITH_TAU_FILTER
  if (status == 0 && (kind == WNCS_PRED_CSP || kind == WNCS_PRED_ASP)) {
    float tm = predictor_tm(ctl);
    if (wncs_tau_table_eval(&cfg->table, tm, ctl->b, ctl->a) != 0)
      status = -2;
    else
      ctl->tm_coeff_s = tm;
  }
#endif
  ctl->config_ok = status == 0;
  if (ctl->config_ok) ctl->drive = clampf(0.0f, cfg->drive_min, cfg->drive_max);
  return status;
}

void wncs_ctrl_on_tick(wncs_controller* ctl, uint32_t t_us) { wncs_estimator_on_tick(&ctl->est, t_us); }

#if WNCS_RT_WITH_TAU_FILTER
/* The ASP's coefficients for the current t_m, evaluated when a step needs them (Algorithm 1 runs
 * the ASP inside the step) and only if t_m changed since the last evaluation: t_m changes only at
 * ticks, so this gives the same coefficients as evaluating at every tick, but a tick with no step
 * after it costs nothing. On failure the previous coefficients stay in use. */
static void update_coefficients(wncs_controller* ctl) {
  float tm = predictor_tm(ctl);
  if (tm != ctl->tm_coeff_s && wncs_tau_table_eval(&ctl->cfg->table, tm, ctl->b, ctl->a) == 0) ctl->tm_coeff_s = tm;
}

/* One step of G_sp(z) after x[n] = DRIVE was shifted in; returns the output for the next step:
 * y[n+1] = sum_{k>=1} b_k x[n+1-k] + b_0 x[n] - sum_{k>=1} a_k y[n+1-k]  (eq. (12) for the DFR table,
 * where b_0 = 0: y[n+1] = f x[n] + g x[n-2] - h y[n] - i y[n-1] - j y[n-2]). */
static void predictor_step(wncs_controller* ctl, float drive) {
  const uint8_t nb = ctl->cfg->table.n_num, na = ctl->cfg->table.n_den;
  const uint8_t n = nb > na ? nb : na; /* only the history the filter reads is shifted */
  float acc;
  uint8_t k;
  for (k = (uint8_t)(n - 1u); k > 0u; --k) ctl->x[k] = ctl->x[k - 1u];
  ctl->x[0] = drive;
  acc = zero_f(ctl->b[0]) ? 0.0f : ctl->b[0] * ctl->x[0];
  for (k = 1; k < nb; ++k)
    if (!zero_f(ctl->b[k])) acc += ctl->b[k] * ctl->x[k - 1u]; /* e.g. DFR: b_0 = b_2 = 0 (eq. (12)) */
  for (k = 1; k < na; ++k)
    if (!zero_f(ctl->a[k])) acc -= ctl->a[k] * ctl->yp[k - 1u];
  if (!finite_f(acc)) {
    /* Never let the predictor poison the loop: restart it from rest. */
    reset_filter(ctl);
    return;
  }
  for (k = (uint8_t)(n - 1u); k > 0u; --k) ctl->yp[k] = ctl->yp[k - 1u];
  ctl->yp[0] = acc;
  ctl->y = acc;
}
#endif

#if WNCS_RT_WITH_DSP
/* DSP: the delay d (and its fraction) for the current estimate, recomputed only when the estimate
 * changed (it changes only at ticks). p = t_m / T clamped to [tm_min, tm_max] / T (and to L); d = round(p)
 * or, fractional, d = floor(p) and the fraction f = p - d. No division: q = floor(t_m / T) and the
 * remainder r = t_m - q T are tracked in integer microseconds by stepping q from its previous value (the
 * estimate mostly moves by one T; t_m is first capped at (L + 1) T, so at most L + 1 steps), then
 * d = q + (2 r >= T) (round half up, as the float round(p) would) clamped to [d_lo, d_hi], or
 * p = q + r / T in float and clamped. */
static void dsp_update_delay(wncs_dsp_state* s, const WNCS_RT_ROM wncs_ctrl_config* c, uint32_t tm) {
  const uint32_t T = c->est.T_us;
  uint32_t r;
  if (tm == s->tm_us) return;
  s->tm_us = tm;
  if (tm > s->cap_us) tm = s->cap_us;
  while (tm >= s->q_us + T) {
    s->q_us += T;
    ++s->q;
  }
  while (tm < s->q_us) {
    s->q_us -= T;
    --s->q;
  }
  r = tm - s->q_us;
  if (c->fractional) {
    float p = clampf((float)s->q + (float)r * s->inv_T, s->p_lo, s->p_hi);
    uint16_t i = (uint16_t)p;
    float f = p - (float)i;
    if (i >= s->L) { /* p = L exactly: no entry beyond the line is read */
      i = s->L;
      f = 0.0f;
    }
    s->d = i;
    s->frac = f;
  } else {
    uint16_t d = (uint16_t)(s->q + (2u * r >= T ? 1u : 0u));
    s->d = d < s->d_lo ? s->d_lo : (d > s->d_hi ? s->d_hi : d);
  }
}

/* The ring index of m(k - j), 1 <= j <= len (line[head] = m(k - 1)). */
static uint16_t dsp_index(const wncs_dsp_state* s, uint16_t j) {
  const uint16_t back = (uint16_t)(j - 1u), h = s->head;
  return h >= back ? (uint16_t)(h - back) : (uint16_t)(h + s->len - back);
}

/* One step of the digital Smith predictor after x[n] = DRIVE was shifted in: the model output
 *   m(k) = b_0 x[n] + sum_{j>=1} b_j x[n+1-j] - sum_{j>=1} a_j m(k-j)   (G_zoh(z), the ASP's indexing)
 * and y = m(k) - m(k-d) (G_sp(z) = G_zoh(z)(1 - z^-d)); fractional: m(k-d) is replaced by
 * (1 - f) m(k-d) + f m(k-d-1). Then m(k) enters the line. Returns 0, or -1 if m or y is not finite. */
static int dsp_step(wncs_controller* ctl, float drive) {
  const WNCS_RT_ROM wncs_ctrl_config* c = ctl->cfg;
  wncs_dsp_state* s = &ctl->dsp;
  const float* b = ctl->b;
  const float* a = ctl->a;
  float* x = ctl->x;
  const uint8_t nb = c->table.n_num, na = c->table.n_den;
  uint16_t d, i;
  float m, md, y;
  uint8_t k;
  for (k = (uint8_t)(nb > 2u ? nb - 2u : 0u); k > 0u; --k) x[k] = x[k - 1u];
  x[0] = drive;
  m = nb > 1u ? b[1] * drive : 0.0f; /* the ZOH's leading term (b_0 = 0 for a strictly proper plant) */
  if (!zero_f(b[0])) m += b[0] * drive;
  for (k = 2; k < nb; ++k)
    if (!zero_f(b[k])) m += b[k] * x[k - 1u];
  for (k = 1, i = s->head; k < na; ++k) { /* m(k-1), m(k-2), ... walking back from the newest */
    if (!zero_f(a[k])) m -= a[k] * s->line[i];
    i = i > 0u ? (uint16_t)(i - 1u) : (uint16_t)(s->len - 1u);
  }
  dsp_update_delay(s, c, ctl->est.tm_us);
  d = s->d;
  md = d == 0u ? m : s->line[dsp_index(s, d)];
  if (!zero_f(s->frac)) md += s->frac * (s->line[dsp_index(s, (uint16_t)(d + 1u))] - md);
  y = m - md;
  if (!finite_f(y)) return -1; /* also catches a non-finite m: inf - x is inf or NaN */
  i = (uint16_t)(s->head + 1u);
  if (i >= s->len) i = 0;
  s->head = i;
  s->line[i] = m;
  ctl->y = y;
  return 0;
}
#endif

/* Inlined into each caller: on the AVR a call would add its register saves to the per-arrival step,
 * whose cycle budget (docs/codegen.md) has little room. */
#if defined(__GNUC__)
#define WNCS_RT_INLINE static inline __attribute__((always_inline))
#else
#define WNCS_RT_INLINE static inline
#endif

/* Algorithm 1, lines 9-14: position form, integral of the past errors only; both modes' step. */
WNCS_RT_INLINE float pi_step(wncs_controller* ctl, float e1, float e2) {
  const WNCS_RT_ROM wncs_ctrl_config* c = ctl->cfg;
  float drive = e2 * c->kp + ctl->i_sum * c->ki;
  ctl->i_sum = clampf(ctl->i_sum + e2, -c->i_thres, c->i_thres);
  drive = clampf(drive, c->drive_min, c->drive_max);
  if (!finite_f(drive)) drive = c->drive_min;
  ctl->e1 = e1;
  ctl->e2 = e2;
  ctl->drive = drive;
  ++ctl->steps;
  return drive;
}

WNCS_RT_INLINE uint16_t take_seq(wncs_controller* ctl) {
  uint16_t s = ctl->next_seq;
  ctl->next_seq = (uint16_t)(s + 1u == WNCS_SEQ_NONE ? 0u : s + 1u);
  return s;
}

float wncs_ctrl_on_feedback(wncs_controller* ctl, uint16_t seq, float y_d, uint32_t t_us, uint16_t* out_seq) {
  const WNCS_RT_ROM wncs_ctrl_config* c = ctl->cfg;
  float e1, e2, drive;
  uint16_t s = take_seq(ctl);
  if (out_seq) *out_seq = s;
  wncs_estimator_on_recv(&ctl->est, seq, t_us);
  if (!ctl->config_ok) return ctl->drive;
  e1 = c->setpoint - y_d;
  e2 = c->predictor == WNCS_PRED_NONE ? e1 : e1 - ctl->y;
  if (!finite_f(y_d) || !finite_f(e2)) {
    ++ctl->rejected_inputs;
    return ctl->drive;
  }
  drive = pi_step(ctl, e1, e2);
#if WNCS_RT_WITH_DSP
  if (c->predictor == WNCS_PRED_DSP) {
    if (dsp_step(ctl, drive) != 0) reset_filter(ctl); /* never let the predictor poison the loop */
    return drive;
  }
#endif
#if WNCS_RT_WITH_TAU_FILTER
  if (c->predictor == WNCS_PRED_ASP) update_coefficients(ctl);
  if (c->predictor != WNCS_PRED_NONE) predictor_step(ctl, drive);
#endif
  return drive;
}

/* ---- The periodic mode (controller.h): one step per period on the newest sample. ---- */

int wncs_ctrl_on_sample(wncs_controller* ctl, uint16_t sample_seq, uint16_t ack, float y_d, uint32_t t_us) {
  uint16_t ahead;
  wncs_estimator_on_recv(&ctl->est, ack, t_us);
  if (!finite_f(y_d)) {
    ++ctl->rejected_inputs;
    return 0;
  }
  ahead = (uint16_t)(sample_seq - ctl->sample_seq);
  if (ctl->have_sample && (ahead == 0u || ahead >= 0x8000u)) return 0; /* duplicate or stale */
  ctl->have_sample = 1u;
  ctl->sample_seq = sample_seq;
  ctl->sample_ack = ack;
  ctl->sample_y = y_d;
  return 1;
}

#if WNCS_RT_WITH_DSP
/* Periods from the drive `ack` to the step with seq `now` (seqs run 0 .. 0xFFFE and wrap). */
static uint16_t seq_distance(uint16_t now, uint16_t ack) {
  return now >= ack ? (uint16_t)(now - ack) : (uint16_t)(now + (uint16_t)(WNCS_SEQ_NONE - ack));
}

/* m(ack - 1), the model output the sample corresponds to (the plant had applied drives up to ack - 1
 * when it took it): d = now - ack periods back from m(now - 1) = line[head]; 0 when the plant had not
 * yet applied a drive this controller sent (ack none, or older than the first step); the oldest entry
 * when d + 1 exceeds the line. */
static float dsp_sample_model(const wncs_controller* ctl, uint16_t now) {
  const wncs_dsp_state* s = &ctl->dsp;
  uint16_t d;
  if (ctl->sample_ack == WNCS_SEQ_NONE) return 0.0f;
  d = seq_distance(now, ctl->sample_ack);
  if ((uint32_t)d >= ctl->steps) return 0.0f;
  if ((uint32_t)d + 1u > s->len) d = (uint16_t)(s->len - 1u);
  return s->line[dsp_index(s, (uint16_t)(d + 1u))];
}

/* The model advanced one period with DRIVE: m(k) into the line (dsp_step's recursion, no delay read). */
static void dsp_advance(wncs_controller* ctl, float drive) {
  const WNCS_RT_ROM wncs_ctrl_config* c = ctl->cfg;
  wncs_dsp_state* s = &ctl->dsp;
  const float* b = ctl->b;
  const float* a = ctl->a;
  float* x = ctl->x;
  const uint8_t nb = c->table.n_num, na = c->table.n_den;
  uint16_t i;
  float m;
  uint8_t k;
  for (k = (uint8_t)(nb > 2u ? nb - 2u : 0u); k > 0u; --k) x[k] = x[k - 1u];
  x[0] = drive;
  m = nb > 1u ? b[1] * drive : 0.0f;
  if (!zero_f(b[0])) m += b[0] * drive;
  for (k = 2; k < nb; ++k)
    if (!zero_f(b[k])) m += b[k] * x[k - 1u];
  for (k = 1, i = s->head; k < na; ++k) {
    if (!zero_f(a[k])) m -= a[k] * s->line[i];
    i = i > 0u ? (uint16_t)(i - 1u) : (uint16_t)(s->len - 1u);
  }
  if (!finite_f(m)) {
    reset_filter(ctl);
    return;
  }
  i = (uint16_t)(s->head + 1u);
  if (i >= s->len) i = 0;
  s->head = i;
  s->line[i] = m;
}
#endif

float wncs_ctrl_step(wncs_controller* ctl, uint32_t t_us, uint16_t* out_seq) {
  const WNCS_RT_ROM wncs_ctrl_config* c = ctl->cfg;
  float e1, e2, drive;
  uint16_t s;
  (void)t_us;
  if (out_seq) *out_seq = WNCS_SEQ_NONE;
  if (!ctl->config_ok || !ctl->have_sample) return ctl->drive;
  s = take_seq(ctl);
  if (out_seq) *out_seq = s;
  e1 = c->setpoint - ctl->sample_y;
  e2 = e1;
#if WNCS_RT_WITH_DSP
  if (c->predictor == WNCS_PRED_DSP) e2 = e1 - (ctl->dsp.line[ctl->dsp.head] - dsp_sample_model(ctl, s));
#endif
#if WNCS_RT_WITH_TAU_FILTER
  if (c->predictor == WNCS_PRED_CSP || c->predictor == WNCS_PRED_ASP) e2 = e1 - ctl->y;
#endif
  if (!finite_f(e2)) {
    ++ctl->rejected_inputs;
    reset_filter(ctl);
    e2 = e1;
  }
  drive = pi_step(ctl, e1, e2);
#if WNCS_RT_WITH_DSP
  if (c->predictor == WNCS_PRED_DSP) dsp_advance(ctl, drive);
#endif
#if WNCS_RT_WITH_TAU_FILTER
  if (c->predictor == WNCS_PRED_ASP) update_coefficients(ctl);
  if (c->predictor == WNCS_PRED_CSP || c->predictor == WNCS_PRED_ASP) predictor_step(ctl, drive);
#endif
  return drive;
}

void wncs_ctrl_on_sent(wncs_controller* ctl, uint16_t seq, uint32_t t_us) { wncs_estimator_on_send(&ctl->est, seq, t_us); }

float wncs_ctrl_tm_s(const wncs_controller* ctl) {
  if (!ctl->config_ok) return 0.0f;
  if (ctl->cfg->predictor == WNCS_PRED_NONE) return (float)ctl->est.tm_us * 1e-6f;
  return predictor_tm(ctl);
}
