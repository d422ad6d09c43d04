// lib/runtime ident.h: the plant node's identification drive (step, PRBS). The PRBS is checked against the
// defining properties of a maximum-length sequence (Golomb's postulates: period 2^n - 1, 2^(n-1) ones, and a
// two-valued circular autocorrelation, N at lag 0 and -1 at every other lag for the +-1 sequence), which hold
// for a primitive feedback polynomial only: they are computed here from the output, not from the masks.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "wncs/runtime/ident.h"

namespace {

std::vector<int> drives(const wncs_ident_config& c) {
  wncs_ident id;
  EXPECT_EQ(wncs_ident_init(&id, &c), 0);
  std::vector<int> out;
  int16_t d = 0;
  while (wncs_ident_next(&id, &d)) out.push_back(d);
  EXPECT_EQ(d, 0);  // after the run: 0
  EXPECT_TRUE(wncs_ident_done(&id));
  return out;
}

TEST(RuntimeIdent, EveryPrbsOrderIsAMaximumLengthSequence) {
  for (unsigned n = WNCS_IDENT_ORDER_MIN; n <= WNCS_IDENT_ORDER_MAX; ++n) {
    const long N = (1L << n) - 1;
    wncs_ident_config c{WNCS_IDENT_PRBS,        static_cast<uint16_t>(std::min<long>(2 * N, 65535)), 0, 1, 1u,
                        static_cast<uint8_t>(n)};
    const std::vector<int> s = drives(c);
    ASSERT_EQ(static_cast<long>(s.size()), std::min<long>(2 * N, 65535));
    // Period exactly N: the sequence repeats after N and after no proper divisor of N.
    long period = 0;
    for (long p = 1; p <= N && period == 0; ++p) {
      if (N % p != 0) continue;
      bool same = true;
      for (long i = 0; i + p < static_cast<long>(s.size()) && same; ++i) same = s[i] == s[i + p];
      if (same) period = p;
    }
    EXPECT_EQ(period, N) << "order " << n;
    long ones = 0;
    for (long i = 0; i < N; ++i) ones += s[i];
    EXPECT_EQ(ones, 1L << (n - 1)) << "order " << n;
    if (n <= 12) {  // autocorrelation, O(N^2)
      for (long lag = 1; lag < N; ++lag) {
        long r = 0;
        for (long i = 0; i < N; ++i) r += (2 * s[i] - 1) * (2 * s[(i + lag) % N] - 1);
        ASSERT_EQ(r, -1) << "order " << n << " lag " << lag;
      }
    }
  }
}

TEST(RuntimeIdent, PrbsHoldsEachBitAndUsesBothLevels) {
  const wncs_ident_config c{WNCS_IDENT_PRBS, 300u, 50, 200, 5u, 0u};
  const std::vector<int> s = drives(c);
  ASSERT_EQ(s.size(), 300u);
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_TRUE(s[i] == 50 || s[i] == 200);
    if (i % 5 != 0) {
      EXPECT_EQ(s[i], s[i - 1]) << i;  // changes only at bit boundaries
    }
  }
  // Order 0: the smallest order whose period covers the run, ceil(log2(300 / 5 + 1)) = 6 (63 bits >= 60).
  EXPECT_EQ(wncs_ident_prbs_order(300u, 5u), static_cast<uint8_t>(std::ceil(std::log2(300.0 / 5 + 1))));
  EXPECT_EQ(wncs_ident_prbs_order(500u, 5u), 7u);  // 100 bits: 127
  EXPECT_EQ(wncs_ident_prbs_order(3u, 1u), 2u);
  EXPECT_EQ(wncs_ident_prbs_order(65535u, 1u), 16u);
  EXPECT_EQ(wncs_ident_prbs_order(10u, 0u), 0u);
}

TEST(RuntimeIdent, StepIsLowForHoldPeriodsThenHigh) {
  const wncs_ident_config c{WNCS_IDENT_STEP, 10u, 0, 180, 3u, 0u};
  EXPECT_EQ(drives(c), (std::vector<int>{0, 0, 0, 180, 180, 180, 180, 180, 180, 180}));
}

TEST(RuntimeIdent, BadConfigurationsAreRefusedAndRunNothing) {
  const wncs_ident_config bad[] = {
      {WNCS_IDENT_OFF, 10u, 0, 1, 1u, 0u},   {static_cast<wncs_ident_kind>(7), 10u, 0, 1, 1u, 0u},
      {WNCS_IDENT_STEP, 0u, 0, 1, 1u, 0u},   {WNCS_IDENT_STEP, 10u, 5, 5, 1u, 0u},
      {WNCS_IDENT_PRBS, 10u, 0, 1, 0u, 0u},  {WNCS_IDENT_PRBS, 10u, 0, 1, 1u, 1u},
      {WNCS_IDENT_PRBS, 10u, 0, 1, 1u, 17u},
  };
  for (const auto& c : bad) {
    wncs_ident id;
    EXPECT_EQ(wncs_ident_init(&id, &c), -1);
    int16_t d = 7;
    EXPECT_EQ(wncs_ident_next(&id, &d), 0u);
    EXPECT_EQ(d, 0);
  }
  EXPECT_EQ(wncs_ident_prbs_mask(1u), 0u);
  EXPECT_EQ(wncs_ident_prbs_mask(17u), 0u);
}

}  // namespace
