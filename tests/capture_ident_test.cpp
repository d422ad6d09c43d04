// lib/capture: the plant node's identification stream ('H' then 'I' frames, docs/protocol.md) as the run CSV
// `wncs sysid fit` reads.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "wncs/capture/frames.hpp"
#include "wncs/capture/log.hpp"
#include "wncs/core/error.hpp"

using namespace wncs::capture;

namespace {

/// What a capture would have written of the run or the event log (the chunks taken so far, applied in order).
std::string ident_run_text(Recorder& r) {
  Text t;
  t.apply(r.take_run());
  return t.s;
}

std::vector<Frame> decode(const std::vector<Frame>& sent) {
  std::vector<std::uint8_t> bytes;
  for (const auto& f : sent) {
    const auto w = encode(f);
    bytes.insert(bytes.end(), w.begin(), w.end());
  }
  Decoder d;
  std::vector<Frame> out;
  d.feed(bytes, out);
  EXPECT_EQ(d.stats().unknown, 0u);
  return out;
}

Frame sample(std::uint16_t k, std::int16_t drive, std::int16_t speed) {
  return {kIdent, k, static_cast<std::uint16_t>(drive), speed};
}

TEST(Capture_Ident, SamplesBecomeRowsInSecondsWithUnits) {
  const auto frames = decode({{kIdentHead, 20, 4, 2},
                              sample(0, 50, 0),
                              sample(1, 200, 250),
                              sample(1, 200, 250),
                              sample(3, 50, 1075),
                              sample(2, 200, 999)});
  ASSERT_EQ(frames.size(), 6u);
  Recorder r({0.02, 100.0});
  for (const auto& f : frames) r.add(0.0, f);
  EXPECT_TRUE(r.has_ident_run());
  EXPECT_TRUE(r.ident_complete());  // sample 3 of 4 is the last
  EXPECT_EQ(r.ident_kind(), "prbs");
  EXPECT_EQ(r.run_rows(), 3u);
  EXPECT_EQ(r.stats().ident_gaps, 1u);  // sample 2 lost (its late copy is older than 3: dropped)
  EXPECT_EQ(r.stats().duplicates, 2u);
  const std::string csv = ident_run_text(r);
  EXPECT_NE(csv.find("# t = time [s]"), std::string::npos) << csv;
  EXPECT_NE(csv.find("u = drive [PWM counts]"), std::string::npos);
  EXPECT_NE(csv.find("y = speed [rps]"), std::string::npos);
  EXPECT_NE(csv.find("\nt,u,y\n0.000000,50,0\n0.020000,200,2.5\n0.060000,50,10.75\n"), std::string::npos) << csv;
}

TEST(Capture_Ident, ANewHeaderStartsANewRun) {
  Recorder r({0.02, 100.0});
  for (const auto& f : {Frame{kIdentHead, 20, 10, 1}, sample(0, 0, 0), sample(1, 0, 0), Frame{kIdentHead, 20, 2, 1},
                        sample(0, 180, 0)}) {
    r.add(0.0, f);
    if (f.type == kIdentHead) {
      EXPECT_FALSE(r.ident_complete());
    }
  }
  EXPECT_EQ(r.run_rows(), 1u);
  EXPECT_EQ(r.ident_kind(), "step");
  EXPECT_FALSE(r.ident_complete());
  r.add(0.0, sample(1, 180, 150));
  EXPECT_TRUE(r.ident_complete());
}

TEST(Capture_Ident, AHeaderWithAnotherPeriodThanTheSystemFileIsRefused) {
  Recorder r({0.02, 100.0});
  try {
    r.add(0.0, Frame{kIdentHead, 10, 500, 2});
    FAIL() << "no error";
  } catch (const wncs::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("every 10 ms"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("T = 0.02 s"), std::string::npos) << e.what();
  }
}

TEST(Capture_Ident, WithoutAHeaderTimeCountsFromTheFirstSampleSeen) {
  Recorder r({0.02, 100.0});
  r.add(0.0, sample(40, 50, 100));
  r.add(0.0, sample(41, 50, 200));
  EXPECT_FALSE(r.ident_complete());
  EXPECT_EQ(r.ident_kind(), "");
  const std::string csv = ident_run_text(r);
  EXPECT_NE(csv.find("\nt,u,y\n0.000000,50,1\n0.020000,50,2\n"), std::string::npos) << csv;
}

}  // namespace
