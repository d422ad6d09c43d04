// lib/runtime: the embedded controller (C99) — estimator rules and Table 1, PI of Algorithm 1, predictor.
#include <gtest/gtest.h>

#include <random>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "wncs/runtime/controller.h"

namespace {

wncs_estimator_config est_cfg(uint32_t T_us = 20000) { return {T_us, 0u, 10000000u}; }

// Table 1 of the paper (ms): send stamps t_1pr of the messages "sent data" 50..140 (seq 0..8) and
// receive stamps t_2pr of the feedback arrivals; arrival i answers message i - 2 (the plant applied
// message j at sample time 40 + 20 j, column "received data"; the first two arrivals answer nothing).
const std::vector<uint32_t> t1pr = {0, 23, 45, 74, 93, 108, 124, 143, 167};
const std::vector<uint32_t> t2pr = {23, 45, 74, 93, 108, 124, 143, 167, 184};
const std::vector<uint32_t> tpa = {23, 22, 29, 19, 15, 16, 19, 24, 17};
const std::vector<uint32_t> tm_column = {0, 20, 40, 60, 74, 70, 63, 50, 50};  // at sample times 0, 20, ..., 160

struct Ev {
  uint32_t t_ms;
  int kind;  // 0 tick, 1 send, 2 recv
  int seq;
};

std::vector<Ev> table1_events() {
  std::vector<Ev> ev;
  for (int k = 0; k <= 8; ++k) ev.push_back({static_cast<uint32_t>(20 * k), 0, -1});
  for (int i = 0; i < 9; ++i) ev.push_back({t1pr[static_cast<std::size_t>(i)], 1, i});
  for (int i = 0; i < 9; ++i) ev.push_back({t2pr[static_cast<std::size_t>(i)], 2, i >= 2 ? i - 2 : -1});
  // Time order; at equal times a tick comes first (the sample at 0 precedes the first send at 0).
  std::stable_sort(ev.begin(), ev.end(),
                   [](const Ev& a, const Ev& b) { return a.t_ms != b.t_ms ? a.t_ms < b.t_ms : a.kind < b.kind; });
  return ev;
}

TEST(Estimator_Table1, ReproducesTheTmColumnExactly) {
  wncs_estimator est;
  auto cfg = est_cfg();
  ASSERT_EQ(wncs_estimator_init(&est, &cfg), 0);
  std::vector<uint32_t> tm;
  std::vector<wncs_rule> rules;
  for (const auto& e : table1_events()) {
    uint32_t t_us = e.t_ms * 1000u;
    if (e.kind == 0) {
      tm.push_back(wncs_estimator_on_tick(&est, t_us));
      rules.push_back(est.rule);
    } else if (e.kind == 1) {
      wncs_estimator_on_send(&est, static_cast<uint16_t>(e.seq), t_us);
    } else {
      auto st = wncs_estimator_on_recv(&est, e.seq < 0 ? WNCS_SEQ_NONE : static_cast<uint16_t>(e.seq), t_us);
      EXPECT_EQ(st, e.seq < 0 ? WNCS_RECV_UNMATCHED : WNCS_RECV_MATCHED);
    }
  }
  ASSERT_EQ(tm.size(), tm_column.size());
  for (std::size_t k = 0; k < tm.size(); ++k)
    EXPECT_EQ(tm[k], tm_column[k] * 1000u) << "sample time " << 20 * k << " ms";
  EXPECT_EQ(rules[0], WNCS_RULE_INITIAL);
  for (int k = 1; k <= 3; ++k) EXPECT_EQ(rules[static_cast<std::size_t>(k)], WNCS_RULE_VACANT);
  for (int k = 4; k <= 8; ++k) EXPECT_EQ(rules[static_cast<std::size_t>(k)], WNCS_RULE_DELAYED);
}

// Eq. (4) written out with the t_pa column: t_m = (t_2pr - t_1pr) + sum_{i=2}^{v_s} t_pa_i, v_s = 3.
TEST(Estimator_Table1, AgreesWithEquation4FromThePastStampDifferences) {
  for (std::size_t i = 0; i < 9; ++i) EXPECT_EQ(t2pr[i] - t1pr[i], tpa[i]);  // the table's own definition of t_pa
  wncs_estimator est;
  auto cfg = est_cfg();
  wncs_estimator_init(&est, &cfg);
  std::size_t tick = 0;
  for (const auto& e : table1_events()) {
    uint32_t t_us = e.t_ms * 1000u;
    if (e.kind == 1) wncs_estimator_on_send(&est, static_cast<uint16_t>(e.seq), t_us);
    if (e.kind == 2) wncs_estimator_on_recv(&est, e.seq < 0 ? WNCS_SEQ_NONE : static_cast<uint16_t>(e.seq), t_us);
    if (e.kind == 0) {
      uint32_t tm = wncs_estimator_on_tick(&est, t_us);
      if (tick >= 4) {
        std::size_t j = tick - 2;  // the row whose stamps are "present" at this sample
        uint32_t eq4 = (t2pr[j] - t1pr[j]) + tpa[j - 1] + tpa[j - 2];
        EXPECT_EQ(tm, eq4 * 1000u) << "sample " << tick;
      }
      ++tick;
    }
  }
  EXPECT_EQ(tick, 9u);
}

TEST(Estimator_Slots, ReusedSlotForgetsTheOldSendAndItsAnsweredFlag) {
  // seq s and s + WNCS_RT_SEND_SLOTS share a slot: the newer send replaces the older one, and the
  // answered flag (one bit per slot) starts clear for it.
  wncs_estimator est;
  auto cfg = est_cfg();
  wncs_estimator_init(&est, &cfg);
  const uint16_t s = 7, s2 = static_cast<uint16_t>(7 + WNCS_RT_SEND_SLOTS);
  wncs_estimator_on_send(&est, s, 1000);
  EXPECT_EQ(wncs_estimator_on_recv(&est, s, 9000), WNCS_RECV_MATCHED);
  EXPECT_EQ(wncs_estimator_on_recv(&est, s, 9500), WNCS_RECV_DUPLICATE);
  wncs_estimator_on_send(&est, s2, 50000);
  EXPECT_EQ(wncs_estimator_on_recv(&est, s, 60000), WNCS_RECV_UNMATCHED);  // forgotten
  EXPECT_EQ(wncs_estimator_on_recv(&est, s2, 61000), WNCS_RECV_MATCHED);
  EXPECT_EQ(est.last_rtt_us, 11000u);
  EXPECT_EQ(wncs_estimator_on_recv(&est, s2, 62000), WNCS_RECV_DUPLICATE);
  // Every slot answered once and only once: all 32 bits.
  for (uint16_t k = 100; k < 100 + WNCS_RT_SEND_SLOTS; ++k) wncs_estimator_on_send(&est, k, 1000u * k);
  for (uint16_t k = 100; k < 100 + WNCS_RT_SEND_SLOTS; ++k)
    EXPECT_EQ(wncs_estimator_on_recv(&est, k, 1000u * k + 500u), WNCS_RECV_MATCHED) << k;
  for (uint16_t k = 100; k < 100 + WNCS_RT_SEND_SLOTS; ++k)
    EXPECT_EQ(wncs_estimator_on_recv(&est, k, 1000u * k + 600u), WNCS_RECV_DUPLICATE) << k;
}

TEST(Estimator_Rules, NormalRejectionDuplicateReorderLossAndWrap) {
  wncs_estimator est;
  auto cfg = est_cfg();
  wncs_estimator_init(&est, &cfg);
  wncs_estimator_on_send(&est, 0, 0);
  wncs_estimator_on_send(&est, 1, 5000);
  EXPECT_EQ(wncs_estimator_on_recv(&est, 0, 12000), WNCS_RECV_MATCHED);
  EXPECT_EQ(wncs_estimator_on_tick(&est, 20000), 12000u);
  EXPECT_EQ(est.rule, WNCS_RULE_NORMAL);
  // Duplicate of an answered message: ignored.
  EXPECT_EQ(wncs_estimator_on_recv(&est, 0, 21000), WNCS_RECV_DUPLICATE);
  // Two arrivals in one sample (the older message arriving last: reordering): the most recent arrival wins.
  wncs_estimator_on_send(&est, 2, 22000);
  EXPECT_EQ(wncs_estimator_on_recv(&est, 2, 30000), WNCS_RECV_MATCHED);  // RTT 8 ms
  EXPECT_EQ(wncs_estimator_on_recv(&est, 1, 35000), WNCS_RECV_MATCHED);  // RTT 30 ms, arrived later
  EXPECT_EQ(wncs_estimator_on_tick(&est, 40000), 30000u);
  EXPECT_EQ(est.rule, WNCS_RULE_REJECTION);
  // Loss: nothing arrives, the estimate grows by T per sample up to the cap.
  EXPECT_EQ(wncs_estimator_on_tick(&est, 60000), 50000u);
  EXPECT_EQ(est.rule, WNCS_RULE_VACANT);
  // An unknown seq (never sent / forgotten) does not match.
  EXPECT_EQ(wncs_estimator_on_recv(&est, 1234, 61000), WNCS_RECV_UNMATCHED);
  // A seq reused after the ring wrapped is matched to its new send only.
  wncs_estimator_on_send(&est, 2 + WNCS_RT_SEND_SLOTS, 62000);
  EXPECT_EQ(wncs_estimator_on_recv(&est, 2, 63000), WNCS_RECV_UNMATCHED);
  // Clock wrap-around: only differences matter.
  wncs_estimator_on_send(&est, 7, 0xFFFFF000u);
  EXPECT_EQ(wncs_estimator_on_recv(&est, 7, 0x00001000u), WNCS_RECV_MATCHED);
  EXPECT_EQ(wncs_estimator_on_tick(&est, 0x2000u), 0x2000u);
  EXPECT_EQ(est.rule, WNCS_RULE_NORMAL);
}

TEST(Estimator_Rules, VacantGrowthIsCapped) {
  wncs_estimator est;
  wncs_estimator_config cfg{20000u, 0u, 100000u};
  wncs_estimator_init(&est, &cfg);
  wncs_estimator_on_send(&est, 0, 0);
  uint32_t tm = 0;
  for (int k = 0; k < 100; ++k) tm = wncs_estimator_on_tick(&est, 20000u * static_cast<uint32_t>(k));
  EXPECT_EQ(tm, 100000u);
  wncs_estimator_config zero{0u, 0u, 0u};
  EXPECT_EQ(wncs_estimator_init(&est, &zero), -1);
}

wncs_ctrl_config pi_only(float i_thres) {
  wncs_ctrl_config c{};
  c.kp = 1.69f;
  c.ki = 0.1488f;
  c.i_thres = i_thres;
  c.drive_min = 0.0f;
  c.drive_max = 255.0f;
  c.setpoint = 100.0f;
  c.predictor = WNCS_PRED_NONE;
  c.tm_max_s = 1.0f;
  c.est = est_cfg();
  return c;
}

// Algorithm 1 by hand, r = 100, Kp = 1.69, Ki = 0.1488, I_thres = 50:
//  y_d   e2    P = Kp e2   I = Ki I_sum      DRIVE (clamped)   I_sum after (clamped)
//   0    100   169         0                 169               100 -> 50
//  10     90   152.1       7.44              159.54            140 -> 50
//  50     50    84.5       7.44               91.94            100 -> 50
// 120    -20   -33.8       7.44              -26.36 -> 0        30
// 300   -200  -338         4.464            -333.5  -> 0       -170 -> -50
//  90     10    16.9      -7.44                9.46            -40
//  95      5     8.45     -5.952               2.498           -35
// -1000 1100  1859        -5.208            1853.8 -> 255       50
TEST(Controller_PI, MatchesAlgorithm1StepByStep) {
  auto cfg = pi_only(50.0f);
  wncs_controller ctl;
  ASSERT_EQ(wncs_ctrl_init(&ctl, &cfg, 0), 0);
  const float y[] = {0, 10, 50, 120, 300, 90, 95, -1000};
  const float drive[] = {169.0f, 159.54f, 91.94f, 0.0f, 0.0f, 9.46f, 2.498f, 255.0f};
  const float isum[] = {50, 50, 50, 30, -50, -40, -35, 50};
  for (int k = 0; k < 8; ++k) {
    uint16_t seq = 0;
    float d = wncs_ctrl_on_feedback(&ctl, WNCS_SEQ_NONE, y[k], 1000u * static_cast<uint32_t>(k), &seq);
    EXPECT_NEAR(d, drive[k], 2e-3f) << "step " << k;
    EXPECT_NEAR(ctl.i_sum, isum[k], 1e-4f) << "step " << k;
    EXPECT_EQ(seq, k);
    EXPECT_FLOAT_EQ(ctl.e2, cfg.setpoint - y[k]);  // no predictor: e2 = e1
  }
}

TEST(Controller_Guards, NonFiniteFeedbackAndBadConfigKeepTheStateFinite) {
  auto cfg = pi_only(1714.0f);
  wncs_controller ctl;
  wncs_ctrl_init(&ctl, &cfg, 0);
  float d0 = wncs_ctrl_on_feedback(&ctl, WNCS_SEQ_NONE, 20.0f, 0, nullptr);
  const float bad[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                       -std::numeric_limits<float>::infinity(), 3e38f, -3e38f};
  for (float v : bad) {
    float d = wncs_ctrl_on_feedback(&ctl, WNCS_SEQ_NONE, v, 0, nullptr);
    EXPECT_TRUE(std::isfinite(d));
    EXPECT_GE(d, cfg.drive_min);
    EXPECT_LE(d, cfg.drive_max);
    EXPECT_TRUE(std::isfinite(ctl.i_sum));
    EXPECT_LE(std::fabs(ctl.i_sum), cfg.i_thres);
  }
  EXPECT_GE(ctl.rejected_inputs, 3u);
  EXPECT_TRUE(std::isfinite(d0));
  auto broken = cfg;
  broken.drive_min = 300.0f;  // min > max
  EXPECT_EQ(wncs_ctrl_init(&ctl, &broken, 0), -1);
  float d = wncs_ctrl_on_feedback(&ctl, WNCS_SEQ_NONE, 1.0f, 0, nullptr);
  EXPECT_TRUE(std::isfinite(d));
  broken = cfg;
  broken.predictor = WNCS_PRED_ASP;
  broken.tm_min_s = 0.5f;
  broken.tm_max_s = 0.1f;
  EXPECT_EQ(wncs_ctrl_init(&ctl, &broken, 0), -3);
}

// A predictor whose G_sp(z) is known in closed form: G_hat(z) = b z^-1/(1 - a z^-1) and G_dm = z^-2
// (tau-independent), G_sp = b (z^-1 - z^-3)/(1 - a z^-1): the output must tend to 0 for a constant drive,
// and follow the difference equation (12) exactly.
wncs_ctrl_config with_closed_form_predictor(wncs_predictor_kind kind, float a, float b) {
  auto c = pi_only(1714.0f);
  c.predictor = kind;
  c.tm_fixed_s = 0.04f;
  c.tm_min_s = 0.0f;
  c.tm_max_s = 1.0f;
  c.table.n_num = 4;
  c.table.n_den = 2;
  c.table.n_pow = 1;
  c.table.num[1][0] = b;
  c.table.num[3][0] = -b;
  c.table.den[0][0] = 1.0f;
  c.table.den[1][0] = -a;
  return c;
}

TEST(Controller_Predictor, OutputFollowsEquation12AndTendsToZeroInSteadyState) {
  const float a = 0.92f, b = 0.0831f;
  auto cfg = with_closed_form_predictor(WNCS_PRED_CSP, a, b);
  wncs_controller ctl;
  ASSERT_EQ(wncs_ctrl_init(&ctl, &cfg, 0), 0);
  // Reference: the difference equation in double, y[n+1] = b x[n] - b x[n-2] + a y[n].
  std::vector<double> x, yref = {0.0};
  for (int n = 0; n < 400; ++n) {
    float yd = 100.0f - 20.0f * std::exp(-0.05f * static_cast<float>(n));  // a settling feedback
    float d = wncs_ctrl_on_feedback(&ctl, WNCS_SEQ_NONE, yd, 0, nullptr);
    x.push_back(d);
    double xm2 = x.size() >= 3 ? x[x.size() - 3] : 0.0;
    yref.push_back(b * x.back() - b * xm2 + a * yref.back());
    ASSERT_NEAR(ctl.y, yref.back(), 1e-3 * (1.0 + std::fabs(yref.back()))) << "step " << n;
  }
  // The drive settles (feedback at the set-point), so the predictor output tends to 0.
  EXPECT_LT(std::fabs(ctl.y), 1e-2f);
  EXPECT_GT(x.front(), 0.0);
}

TEST(Controller_Predictor, AspClampsTmToItsRangeAndReevaluatesOnlyOnChange) {
  auto cfg = with_closed_form_predictor(WNCS_PRED_ASP, 0.92f, 0.0831f);
  cfg.tm_max_s = 0.2f;
  // Make the coefficients depend on tau so that re-evaluation is visible: b(tau) = 0.0831 (1 + tau).
  cfg.table.n_pow = 2;
  cfg.table.num[1][1] = 0.0831f;
  cfg.table.num[3][1] = -0.0831f;
  wncs_controller ctl;
  ASSERT_EQ(wncs_ctrl_init(&ctl, &cfg, 0), 0);
  wncs_ctrl_on_sent(&ctl, 0, 0);
  wncs_ctrl_on_feedback(&ctl, 0, 50.0f, 900000u, nullptr);  // RTT 0.9 s, beyond tm_max
  wncs_ctrl_on_tick(&ctl, 920000u);
  EXPECT_FLOAT_EQ(wncs_ctrl_tm_s(&ctl), 0.2f);
  EXPECT_FLOAT_EQ(ctl.tm_coeff_s, 0.0f);                                // the tick only runs the estimator rules
  wncs_ctrl_on_feedback(&ctl, WNCS_SEQ_NONE, 50.0f, 925000u, nullptr);  // the step evaluates them
  EXPECT_FLOAT_EQ(ctl.tm_coeff_s, 0.2f);
  EXPECT_NEAR(ctl.b[1], 0.0831f * 1.2f, 1e-6f);
  float b_before = ctl.b[1];
  wncs_ctrl_on_tick(&ctl, 940000u);  // vacant: estimate grows but the clamped t_m does not change
  wncs_ctrl_on_feedback(&ctl, WNCS_SEQ_NONE, 50.0f, 945000u, nullptr);
  EXPECT_FLOAT_EQ(ctl.b[1], b_before);
  EXPECT_FLOAT_EQ(ctl.tm_coeff_s, 0.2f);
}

TEST(TauTable, RandomTablesWithZeroTermsMatchDoublePrecisionToAFewUlp) {
  // Independent computation: the same rational functions in double. Random tables with about a third
  // of the terms zero (the evaluation skips them) and random tau in [0, 1].
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> coef(-100.0f, 100.0f), u01(0.0f, 1.0f);
  float b[WNCS_RT_MAX_COEFFS], a[WNCS_RT_MAX_COEFFS];
  double worst = 0;
  for (int trial = 0; trial < 500; ++trial) {
    wncs_tau_table t{};
    t.n_num = static_cast<uint8_t>(1 + trial % WNCS_RT_MAX_COEFFS);
    t.n_den = static_cast<uint8_t>(1 + (trial / 3) % WNCS_RT_MAX_COEFFS);
    t.n_pow = static_cast<uint8_t>(1 + (trial / 7) % 4);
    for (int k = 0; k < WNCS_RT_MAX_COEFFS; ++k)
      for (int j = 0; j < t.n_pow; ++j) {
        t.num[k][j] = u01(rng) < 0.35f ? 0.0f : coef(rng);
        t.den[k][j] = u01(rng) < 0.35f ? 0.0f : coef(rng);
      }
    t.den[0][0] = 50.0f + u01(rng) * 50.0f;  // keep the normaliser away from zero on [0, 1]
    for (int j = 1; j < t.n_pow; ++j) t.den[0][j] = std::fabs(t.den[0][j]);
    const float tau = u01(rng);
    ASSERT_EQ(wncs_tau_table_eval(&t, tau, b, a), 0);
    auto P = [&](const float* p) {
      double acc = 0;
      for (int j = t.n_pow - 1; j >= 0; --j) acc = acc * tau + p[j];
      return acc;
    };
    const double d0 = P(t.den[0]);
    for (int k = 0; k < WNCS_RT_MAX_COEFFS; ++k) {
      const double eb = k < t.n_num ? P(t.num[k]) / d0 : 0.0;
      const double ea = k == 0 ? 1.0 : (k < t.n_den ? P(t.den[k]) / d0 : 0.0);
      // Horner in float: a few roundings per term, relative to the size of the terms summed.
      double scale_b = 0, scale_a = 0;
      for (int j = 0; j < t.n_pow; ++j) {
        scale_b += std::fabs(t.num[k][j]) * std::pow(tau, j) / d0;
        scale_a += std::fabs(t.den[k][j]) * std::pow(tau, j) / d0;
      }
      const double tol = 8 * std::numeric_limits<float>::epsilon();
      EXPECT_LE(std::fabs(b[k] - eb), tol * (scale_b + std::fabs(eb)) + 1e-30) << trial << " b" << k;
      if (k > 0) {
        EXPECT_LE(std::fabs(a[k] - ea), tol * (scale_a + std::fabs(ea)) + 1e-30) << trial << " a" << k;
      }
      if (eb == 0.0) {
        EXPECT_EQ(b[k], 0.0f) << trial << " b" << k;  // a zero row stays exactly zero
      }
      worst = std::max(worst, std::fabs(b[k] - eb) / (scale_b + 1e-300));
    }
    EXPECT_EQ(a[0], 1.0f);
  }
  EXPECT_LT(worst, 8 * std::numeric_limits<float>::epsilon());
}

TEST(TauTable, EvaluatesRatiosOfPolynomialsInTau) {
  wncs_tau_table t{};
  t.n_num = 2;
  t.n_den = 2;
  t.n_pow = 3;
  t.num[1][1] = 8.0f;  // 8 tau
  t.den[0][0] = 1.0f;
  t.den[0][1] = 49.0f;
  t.den[0][2] = 954.0f;  // 1 + 49 tau + 954 tau^2
  t.den[1][0] = -0.5f;
  t.den[1][2] = 2.0f;  // -0.5 + 2 tau^2
  float b[WNCS_RT_MAX_COEFFS], a[WNCS_RT_MAX_COEFFS];
  for (double tau : {0.0, 0.05, 0.3, 0.9}) {
    ASSERT_EQ(wncs_tau_table_eval(&t, static_cast<float>(tau), b, a), 0);
    double d0 = 1 + 49 * tau + 954 * tau * tau;
    EXPECT_NEAR(b[1], 8 * tau / d0, 1e-6);
    EXPECT_NEAR(a[1], (-0.5 + 2 * tau * tau) / d0, 1e-6);
    EXPECT_EQ(a[0], 1.0f);
    EXPECT_EQ(b[0], 0.0f);
  }
  wncs_tau_table zero{};
  zero.n_num = zero.n_den = zero.n_pow = 1;
  EXPECT_EQ(wncs_tau_table_eval(&zero, 0.1f, b, a), -1);
}

}  // namespace

// ---- Digital Smith predictor (WNCS_PRED_DSP): G_sp(z) = G_zoh(z) (1 - z^-d) ----

// The paper's plant G(s) = 4.159 / (s + 3.888) (eq. (1)) under a zero-order hold at T: the closed form
// G_zoh(z) = (K/p)(1 - e^{-pT}) z^-1 / (1 - e^{-pT} z^-1), computed here in double independently of
// lib/discretize (which the host uses to fill the table).
struct FirstOrderZoh {
  double a, b;  // m(k+1) = a m(k) + b x(k)
};
FirstOrderZoh paper_zoh(double T = 0.02) {
  const double K = 4.159, p = 3.888, a = std::exp(-p * T);
  return {a, K / p * (1.0 - a)};
}

wncs_ctrl_config dsp_config(const FirstOrderZoh& z, float tm_min = 0.0f, float tm_max = 1.0f, bool fractional = false) {
  auto c = pi_only(1714.0f);
  c.predictor = WNCS_PRED_DSP;
  c.tm_min_s = tm_min;
  c.tm_max_s = tm_max;
  c.fractional = fractional ? 1u : 0u;
  c.table.n_num = 2;
  c.table.n_den = 2;
  c.table.n_pow = 1;
  c.table.num[1][0] = static_cast<float>(z.b);
  c.table.den[0][0] = 1.0f;
  c.table.den[1][0] = static_cast<float>(-z.a);
  return c;
}

TEST(Controller_Dsp, LineSizeIsCeilOfTmMaxOverTAndInitChecksIt) {
  auto c = dsp_config(paper_zoh());
  EXPECT_EQ(wncs_dsp_line_size(&c), 50);  // 1 s / 0.02 s
  c.tm_max_s = 0.99f;
  EXPECT_EQ(wncs_dsp_line_size(&c), 50);  // ceil(49.5)
  c.tm_max_s = 0.5f;
  EXPECT_EQ(wncs_dsp_line_size(&c), 25);
  c.tm_max_s = 0.0f;
  EXPECT_EQ(wncs_dsp_line_size(&c), 1);  // the model's own history m(k-1)
  c.table.n_den = 4;
  EXPECT_EQ(wncs_dsp_line_size(&c), 3);
  c.tm_max_s = -1.0f;
  EXPECT_EQ(wncs_dsp_line_size(&c), -1);
  c.tm_max_s = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(wncs_dsp_line_size(&c), -1);

  wncs_controller ctl;
  auto good = dsp_config(paper_zoh());
  ASSERT_EQ(wncs_ctrl_init(&ctl, &good, 0), 0);
  EXPECT_EQ(ctl.dsp.len, 50u);
  EXPECT_EQ(ctl.dsp.L, 50u);
  EXPECT_NEAR(ctl.b[1], paper_zoh().b, 1e-7);  // evaluated once, normalised
  EXPECT_NEAR(ctl.a[1], -paper_zoh().a, 1e-7);
  auto bad = good;
  bad.tm_max_s = static_cast<float>(WNCS_RT_DSP_LINE + 1) * 0.02f;  // the line would not fit
  EXPECT_EQ(wncs_ctrl_init(&ctl, &bad, 0), -5);
  EXPECT_EQ(wncs_ctrl_on_feedback(&ctl, WNCS_SEQ_NONE, 0.0f, 0, nullptr), 0.0f);  // rejected: zero drive
  bad = good;
  bad.table.n_pow = 2;  // a tau-dependent table is not a plant model
  EXPECT_EQ(wncs_ctrl_init(&ctl, &bad, 0), -2);
  bad = good;
  bad.table.den[0][0] = 0.0f;
  EXPECT_EQ(wncs_ctrl_init(&ctl, &bad, 0), -2);
  bad = good;
  bad.tm_min_s = 0.5f;
  bad.tm_max_s = 0.2f;
  EXPECT_EQ(wncs_ctrl_init(&ctl, &bad, 0), -3);
  bad = good;
  bad.tm_max_s = std::numeric_limits<float>::infinity();
  EXPECT_EQ(wncs_ctrl_init(&ctl, &bad, 0), -3);
  bad = good;
  bad.est.T_us = 0;
  EXPECT_NE(wncs_ctrl_init(&ctl, &bad, 0), 0);
}

// The predictor output against a double-precision reference written from the definition: the model
// recursion m(k+1) = a m(k) + b x(k) over the drives the controller actually produced, the delay
// p = clamp(t_m / T, tm_min / T, min(tm_max / T, L)), y = m(k) - m(k - round(p)) or, fractional,
// m(k) - ((1 - f) m(k - i) + f m(k - i - 1)) with i = floor(p), f = p - i. The estimate is set directly in
// the caller-owned state (white box) to jump around inside and beyond [tm_min, tm_max].
void check_against_reference(bool fractional, float tm_min, float tm_max) {
  const auto z = paper_zoh();
  auto cfg = dsp_config(z, tm_min, tm_max, fractional);
  wncs_controller ctl;
  ASSERT_EQ(wncs_ctrl_init(&ctl, &cfg, 0), 0);
  const double T = 0.02;
  const double L = std::ceil(static_cast<double>(tm_max) / T - 1e-9);
  std::mt19937 rng(7);
  std::uniform_int_distribution<uint32_t> tm_dist(0, 1500000);  // 0 .. 1.5 s, beyond tm_max
  std::uniform_real_distribution<float> y_dist(0.0f, 150.0f);
  std::vector<double> m = {0.0};  // m[k]: the model output after k drives
  int changed_delays = 0;
  double prev_p = -1;
  for (int n = 0; n < 3000; ++n) {
    if (n % 7 == 0) ctl.est.tm_us = tm_dist(rng);
    const uint32_t tm_us = ctl.est.tm_us;
    float d = wncs_ctrl_on_feedback(&ctl, WNCS_SEQ_NONE, y_dist(rng), 0, nullptr);
    m.push_back(z.a * m.back() + z.b * static_cast<double>(d));
    const std::size_t k = m.size() - 1;
    double p =
        std::clamp(tm_us * 1e-6 / T, static_cast<double>(tm_min) / T, std::min(static_cast<double>(tm_max) / T, L));
    if (p != prev_p) ++changed_delays;
    prev_p = p;
    auto past = [&](double back) {
      return back <= static_cast<double>(k) ? m[k - static_cast<std::size_t>(back)] : 0.0;
    };
    double md;
    if (fractional) {
      double i = std::floor(p), f = p - i;
      md = f == 0.0 ? past(i) : (1.0 - f) * past(i) + f * past(i + 1);
    } else {
      md = past(std::floor(p + 0.5));
    }
    const double yref = m[k] - md;
    // The float recursion drifts from the double one by a few ulp of |m| ~ 100 per step, with the pole
    // at 0.925 bounding the accumulation; 1e-4 relative to the scale of m is far below one drive count.
    ASSERT_NEAR(ctl.y, yref, 2e-4 * (1.0 + std::fabs(m[k]))) << "step " << n << " t_m " << tm_us << " us";
  }
  EXPECT_GT(changed_delays, 100);  // the delay really moved
}

TEST(Controller_Dsp, OutputMatchesADoublePrecisionReference) { check_against_reference(false, 0.0f, 1.0f); }
TEST(Controller_Dsp, OutputMatchesTheReferenceWithTheClampAndAShortLine) {
  check_against_reference(false, 0.1f, 0.33f);
}
TEST(Controller_Dsp, FractionalDelayMatchesLinearInterpolation) { check_against_reference(true, 0.0f, 1.0f); }
TEST(Controller_Dsp, FractionalDelayWithALineThatIsNotAWholeNumberOfSamples) {
  check_against_reference(true, 0.05f, 0.33f);
}

// At whole-sample estimates the fractional line reads exactly the same entry as the rounded one.
TEST(Controller_Dsp, FractionalEqualsRoundedAtWholeSamples) {
  auto ci = dsp_config(paper_zoh()), cf = dsp_config(paper_zoh(), 0.0f, 1.0f, true);
  wncs_controller a, b;
  ASSERT_EQ(wncs_ctrl_init(&a, &ci, 0), 0);
  ASSERT_EQ(wncs_ctrl_init(&b, &cf, 0), 0);
  for (int n = 0; n < 500; ++n) {
    a.est.tm_us = b.est.tm_us = 20000u * static_cast<uint32_t>((n / 10) % 60);  // up to 59 samples: clamped at 50
    float yd = 100.0f - 50.0f * std::exp(-0.01f * static_cast<float>(n));
    ASSERT_EQ(wncs_ctrl_on_feedback(&a, WNCS_SEQ_NONE, yd, 0, nullptr),
              wncs_ctrl_on_feedback(&b, WNCS_SEQ_NONE, yd, 0, nullptr));
    ASSERT_EQ(a.y, b.y) << "step " << n;
  }
  EXPECT_EQ(b.dsp.frac, 0.0f);
}

// A discrete loop with a constant round trip of d samples (all of it before the plant: the plant applies
// at sample k the drive the controller computed at step k - d; the controller's step k sees y(k)); the
// plant is exactly the model. Returns the plant outputs y(0..n-1).
std::vector<double> constant_delay_loop(const wncs_ctrl_config& cfg, const FirstOrderZoh& plant, int d, int n) {
  wncs_controller ctl;
  EXPECT_EQ(wncs_ctrl_init(&ctl, &cfg, 0), 0);
  std::vector<double> y(static_cast<std::size_t>(n), 0.0), u(static_cast<std::size_t>(n), 0.0);
  for (int k = 0; k < n; ++k) {
    u[static_cast<std::size_t>(k)] =
        wncs_ctrl_on_feedback(&ctl, WNCS_SEQ_NONE, static_cast<float>(y[static_cast<std::size_t>(k)]), 0, nullptr);
    const double applied = k >= d ? u[static_cast<std::size_t>(k - d)] : 0.0;
    if (k + 1 < n) y[static_cast<std::size_t>(k + 1)] = plant.a * y[static_cast<std::size_t>(k)] + plant.b * applied;
  }
  return y;
}

// The pole property: with the exact model and the right constant estimate t_m = d T the Smith predictor
// turns e2 into r - m(k), the delay-free loop's error, so the loop's response is the delay-free loop's
// response delayed by d samples, for every d up to L (and without a predictor the same loop is unstable
// beyond about 18 samples, the paper's t_crit = 0.369 s).
TEST(Controller_Dsp, WithAnExactModelTheLoopIsTheDelayFreeLoopDelayed) {
  const auto z = paper_zoh();
  // The plant uses the model's own (float) coefficients, so the model is exact.
  const FirstOrderZoh plant{static_cast<double>(static_cast<float>(z.a)), static_cast<double>(static_cast<float>(z.b))};
  const int n = 1500;
  const auto free = constant_delay_loop(pi_only(1714.0f), plant, 0, n);
  EXPECT_NEAR(free.back(), 100.0, 0.5);  // the delay-free loop settles at the set-point
  for (int d : {1, 5, 18, 25, 50}) {
    auto cfg = dsp_config(z);
    cfg.est.tm_initial_us = 20000u * static_cast<uint32_t>(d);  // no ticks: the estimate stays d T
    for (int fr = 0; fr < 2; ++fr) {
      cfg.fractional = static_cast<uint8_t>(fr);
      const auto y = constant_delay_loop(cfg, plant, d, n);
      for (int k = 0; k + d < n; ++k)
        ASSERT_NEAR(y[static_cast<std::size_t>(k + d)], free[static_cast<std::size_t>(k)], 1e-3)
            << "d " << d << " k " << k;
    }
  }
  const auto unstable = constant_delay_loop(pi_only(1714.0f), plant, 25, n);
  double tail_lo = 1e300, tail_hi = -1e300;
  for (int k = n - 200; k < n; ++k) {
    tail_lo = std::min(tail_lo, unstable[static_cast<std::size_t>(k)]);
    tail_hi = std::max(tail_hi, unstable[static_cast<std::size_t>(k)]);
  }
  EXPECT_GT(tail_hi - tail_lo, 20.0);  // no predictor at d = 25: sustained oscillation
}

// A wrong estimate (d off by a few samples) leaves the loop different from the delay-free one, and a
// non-finite model output restarts the line from rest instead of poisoning the drive.
TEST(Controller_Dsp, WrongEstimateDiffersAndOverflowRestartsTheLine) {
  const auto z = paper_zoh();
  const FirstOrderZoh plant{static_cast<double>(static_cast<float>(z.a)), static_cast<double>(static_cast<float>(z.b))};
  const auto free = constant_delay_loop(pi_only(1714.0f), plant, 0, 400);
  auto cfg = dsp_config(z);
  cfg.est.tm_initial_us = 20000u * 20u;
  const auto y = constant_delay_loop(cfg, plant, 25, 400);
  double worst = 0;
  for (int k = 0; k + 25 < 400; ++k)
    worst = std::max(worst, std::fabs(y[static_cast<std::size_t>(k + 25)] - free[static_cast<std::size_t>(k)]));
  EXPECT_GT(worst, 1.0);

  auto huge = dsp_config(FirstOrderZoh{0.5, 3e38});
  wncs_controller ctl;
  ASSERT_EQ(wncs_ctrl_init(&ctl, &huge, 0), 0);
  for (int k = 0; k < 5; ++k) {
    float d = wncs_ctrl_on_feedback(&ctl, WNCS_SEQ_NONE, 0.0f, 0, nullptr);
    EXPECT_TRUE(std::isfinite(d));
    EXPECT_TRUE(std::isfinite(ctl.y));
  }
}

// ---- The periodic mode: one step per period on the newest sample (controller.h). ----
namespace {

// A per-tick loop in the periodic mode: at tick k the controller steps on the newest sample that arrived
// (ages a_k in whole periods, drawn by `age`), and the plant applies the newest drive that arrived
// (forward ages), tagging each sample with the drive it applies. `extra` delivers a sample once more
// (a duplicate) or an older one (stale) right before the step; it must change nothing.
struct PeriodicRun {
  std::vector<double> y, u;
};
PeriodicRun periodic_loop(const wncs_ctrl_config& cfg, const FirstOrderZoh& plant, int n, int fwd, int bwd,
                          bool extra) {
  wncs_controller ctl;
  EXPECT_EQ(wncs_ctrl_init(&ctl, &cfg, 0), 0);
  PeriodicRun r;
  r.y.assign(static_cast<std::size_t>(n) + 1, 0.0);
  std::vector<double> sent;
  std::vector<uint16_t> ack(static_cast<std::size_t>(n) + 1, WNCS_SEQ_NONE);
  double applied = 0.0;
  int applied_seq = -1;
  int newest = -1;
  for (int k = 0; k < n; ++k) {
    // Samples j with j + bwd == k arrive before the controller's tick k.
    const int j = k - bwd;
    if (j >= 0) {
      wncs_ctrl_on_sample(&ctl, static_cast<uint16_t>(j), ack[static_cast<std::size_t>(j)],
                          static_cast<float>(r.y[static_cast<std::size_t>(j)]), 0);
      newest = j;
    }
    if (extra && newest >= 1) {
      EXPECT_EQ(wncs_ctrl_on_sample(&ctl, static_cast<uint16_t>(newest), ack[static_cast<std::size_t>(newest)],
                                    static_cast<float>(r.y[static_cast<std::size_t>(newest)]), 0),
                0);  // a duplicate: not kept
      EXPECT_EQ(wncs_ctrl_on_sample(&ctl, static_cast<uint16_t>(newest - 1), ack[static_cast<std::size_t>(newest - 1)],
                                    -1e3f, 0),
                0);  // stale: not kept
    }
    uint16_t s = WNCS_SEQ_NONE;
    const float u = wncs_ctrl_step(&ctl, 0, &s);
    if (s != WNCS_SEQ_NONE) {
      EXPECT_EQ(s, sent.size());
      sent.push_back(u);
    }
    r.u.push_back(u);
    // Plant tick k: the drive sent fwd ticks ago (a constant forward delay: they arrive in order).
    const int i = static_cast<int>(sent.size()) - 1 - fwd;
    if (i >= 0 && i > applied_seq) {
      applied = sent[static_cast<std::size_t>(i)];
      applied_seq = i;
    }
    ack[static_cast<std::size_t>(k)] = applied_seq < 0 ? WNCS_SEQ_NONE : static_cast<uint16_t>(applied_seq);
    r.y[static_cast<std::size_t>(k) + 1] = plant.a * r.y[static_cast<std::size_t>(k)] + plant.b * applied;
  }
  return r;
}

}  // namespace

// With an exact model and a constant delay the periodic DSP needs no estimate: the line is read at the
// sample's echoed round trip, so the loop is the delay-free loop delayed, for every split of the delay
// between the directions; and a duplicate or a stale sample delivered before a step changes nothing.
TEST(Controller_Periodic, DspWithAnExactModelIsTheDelayFreeLoopDelayedWithoutAnEstimate) {
  const auto z = paper_zoh();
  const FirstOrderZoh plant{static_cast<double>(static_cast<float>(z.a)), static_cast<double>(static_cast<float>(z.b))};
  const int n = 1200;
  auto none = pi_only(1714.0f);
  const auto free = periodic_loop(none, plant, n, 0, 0, false);  // no delay in either direction
  EXPECT_NEAR(free.y.back(), 100.0, 0.5);
  for (auto [fwd, bwd] : {std::pair{0, 1}, {3, 2}, {10, 15}, {1, 30}}) {
    auto cfg = dsp_config(z);
    cfg.est.tm_initial_us = 0u;  // the estimate is not used in this mode
    const auto run = periodic_loop(cfg, plant, n, fwd, bwd, false);
    const int shift = bwd + fwd;  // the first step is at tick bwd (sample 0 arrives), its drive fwd later
    for (int k = 0; k + shift < n; ++k)
      ASSERT_NEAR(run.y[static_cast<std::size_t>(k + shift)], free.y[static_cast<std::size_t>(k)], 1e-3)
          << "fwd " << fwd << " bwd " << bwd << " k " << k;
    const auto repeated = periodic_loop(cfg, plant, n, fwd, bwd, true);
    EXPECT_EQ(repeated.u, run.u) << "fwd " << fwd << " bwd " << bwd;
  }
}

// No step before the first sample; then one step per period whether or not a sample arrived (a lost
// sample is a period stepped on the previous one), so the model advances with the plant's clock; and
// a non-finite sample is not kept.
TEST(Controller_Periodic, StepsOncePerPeriodOnTheNewestSample) {
  auto cfg = dsp_config(paper_zoh());
  wncs_controller ctl;
  ASSERT_EQ(wncs_ctrl_init(&ctl, &cfg, 0), 0);
  uint16_t s = 0;
  wncs_ctrl_step(&ctl, 0, &s);
  EXPECT_EQ(s, WNCS_SEQ_NONE);
  EXPECT_EQ(ctl.steps, 0u);
  EXPECT_EQ(wncs_ctrl_on_sample(&ctl, 7, WNCS_SEQ_NONE, std::numeric_limits<float>::quiet_NaN(), 0), 0);
  EXPECT_EQ(ctl.rejected_inputs, 1u);
  EXPECT_EQ(wncs_ctrl_on_sample(&ctl, 7, WNCS_SEQ_NONE, 10.0f, 0), 1);
  const float u0 = wncs_ctrl_step(&ctl, 0, &s);
  EXPECT_EQ(s, 0u);
  EXPECT_FLOAT_EQ(u0, cfg.kp * (cfg.setpoint - 10.0f));  // the first step: no integral, no model output yet
  float sum_e2 = ctl.e2;
  for (int k = 1; k < 5; ++k) {  // four periods without a sample: stepped on the same one
    wncs_ctrl_step(&ctl, 0, &s);
    EXPECT_FLOAT_EQ(ctl.e1, cfg.setpoint - 10.0f);
    sum_e2 += ctl.e2;
  }
  EXPECT_EQ(s, 4u);
  EXPECT_EQ(ctl.steps, 5u);
  EXPECT_EQ(ctl.dsp.head, 5u % ctl.dsp.len);  // the model advanced once per period
  EXPECT_NEAR(ctl.i_sum, sum_e2, 1e-3);
  EXPECT_EQ(wncs_ctrl_on_sample(&ctl, 6, 0, 20.0f, 0), 0);  // older than the kept one
  EXPECT_EQ(wncs_ctrl_on_sample(&ctl, 8, 0, 20.0f, 0), 1);
  EXPECT_EQ(wncs_ctrl_on_sample(&ctl, static_cast<uint16_t>(8 + 0x8000), 0, 20.0f, 0), 0);  // half the range: stale
  EXPECT_EQ(wncs_ctrl_on_sample(&ctl, static_cast<uint16_t>(8 + 0x7FFF), 0, 20.0f, 0), 1);
}
