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
  ctl->y = 0.0f;
}

int wncs_ctrl_init(wncs_controller* ctl, const WNCS_RT_ROM wncs_ctrl_config* cfg, uint32_t t_us) {
  uint8_t k;
  int status = 0;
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
  for (k = 0; k < WNCS_RT_MAX_COEFFS; ++k) {
    ctl->b[k] = 0.0f;
    ctl->a[k] = 0.0f;
  }
  ctl->a[0] = 1.0f;
  reset_filter(ctl);
  if (wncs_estimator_init(&ctl->est, &est_cfg) != 0) status = -4;
  if (!finite_f(cfg->kp) || !finite_f(cfg->ki) || !finite_f(cfg->i_thres) || !(cfg->i_thres > 0.0f) ||
      !finite_f(cfg->drive_min) || !finite_f(cfg->drive_max) || !(cfg->drive_min < cfg->drive_max) ||
      !finite_f(cfg->setpoint))
    status = -1;
  else if (cfg->predictor != WNCS_PRED_NONE && cfg->predictor != WNCS_PRED_CSP && cfg->predictor != WNCS_PRED_ASP)
    status = -2;
  else if (cfg->predictor == WNCS_PRED_ASP &&
           (!finite_f(cfg->tm_min_s) || !finite_f(cfg->tm_max_s) || !(cfg->tm_min_s >= 0.0f) ||
            !(cfg->tm_min_s <= cfg->tm_max_s)))
    status = -3;
  else if (cfg->predictor == WNCS_PRED_CSP && (!finite_f(cfg->tm_fixed_s) || !(cfg->tm_fixed_s >= 0.0f)))
    status = -3;
  if (status == 0 && cfg->predictor != WNCS_PRED_NONE) {
    float tm = predictor_tm(ctl);
    if (wncs_tau_table_eval(&cfg->table, tm, ctl->b, ctl->a) != 0)
      status = -2;
    else
      ctl->tm_coeff_s = tm;
  }
  ctl->config_ok = status == 0;
  if (ctl->config_ok) ctl->drive = clampf(0.0f, cfg->drive_min, cfg->drive_max);
  return status;
}

void wncs_ctrl_on_tick(wncs_controller* ctl, uint32_t t_us) { wncs_estimator_on_tick(&ctl->est, t_us); }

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

float wncs_ctrl_on_feedback(wncs_controller* ctl, uint16_t seq, float y_d, uint32_t t_us, uint16_t* out_seq) {
  const WNCS_RT_ROM wncs_ctrl_config* c = ctl->cfg;
  float e1, e2, drive;
  uint16_t s = ctl->next_seq;
  ctl->next_seq = (uint16_t)(s + 1u == WNCS_SEQ_NONE ? 0u : s + 1u);
  if (out_seq) *out_seq = s;
  wncs_estimator_on_recv(&ctl->est, seq, t_us);
  if (!ctl->config_ok) return ctl->drive;
  e1 = c->setpoint - y_d;
  e2 = c->predictor == WNCS_PRED_NONE ? e1 : e1 - ctl->y;
  if (!finite_f(y_d) || !finite_f(e2)) {
    ++ctl->rejected_inputs;
    return ctl->drive;
  }
  /* Algorithm 1, lines 9-14: position form, integral of the past errors only. */
  drive = e2 * c->kp + ctl->i_sum * c->ki;
  ctl->i_sum = clampf(ctl->i_sum + e2, -c->i_thres, c->i_thres);
  drive = clampf(drive, c->drive_min, c->drive_max);
  if (!finite_f(drive)) drive = c->drive_min;
  ctl->e1 = e1;
  ctl->e2 = e2;
  ctl->drive = drive;
  ++ctl->steps;
  if (c->predictor == WNCS_PRED_ASP) update_coefficients(ctl);
  if (c->predictor != WNCS_PRED_NONE) predictor_step(ctl, drive);
  return drive;
}

void wncs_ctrl_on_sent(wncs_controller* ctl, uint16_t seq, uint32_t t_us) { wncs_estimator_on_send(&ctl->est, seq, t_us); }

float wncs_ctrl_tm_s(const wncs_controller* ctl) {
  if (!ctl->config_ok) return 0.0f;
  if (ctl->cfg->predictor == WNCS_PRED_NONE) return (float)ctl->est.tm_us * 1e-6f;
  return predictor_tm(ctl);
}
