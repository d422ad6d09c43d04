// Clocks and counters over days, on the host build of lib/runtime in the closed loop of the HIL harness
// (lib/firmware/harness: the network of lib/sim with its random delays, so frames reorder, plus dropped,
// duplicated and corrupted speed frames): the controller's us stamps (ms x 1000 in 32 bits, wrapping every
// 71.6 min), the boards' ms clock (2^32 ms, 49.7 days), the drive seq (16 bits, 0xFFFF skipped) and the plant
// node's speed seq (16 bits), each started just before its wrap, give the same drives, bit for bit, and the
// same t_m after every tick as the run that starts them all at 0: only differences of stamps and seqs matter.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "wncs/core/config.hpp"
#include "wncs/core/system.hpp"
#include "wncs/firmware/hil.hpp"
#include "wncs/runtime/adaptor.hpp"
#include "wncs/sim/loop.hpp"

using namespace wncs;
namespace hil = wncs::firmware::hil;

namespace {

struct Loop {
  System sys;
  wncs_ctrl_config cc;
  hil::LoopOptions lo;
};

Loop fig12(design::PredictorKind p) {
  Config cfg = Config::builtin_default();
  Loop l{system_from_config(cfg), {}, {}};
  sim::SimOptions so = sim::scenario("fig12", sim::sim_options_from_config(cfg));
  so.setpoint = l.sys.pi.setpoint;
  so.predictor = p;
  l.cc = runtime::make_controller_config(sim::make_design(l.sys, so)).config;
  l.lo.network = so.network;  // uniform round trip 0.37 .. 0.636 s: frames overtake each other
  l.lo.duration = 8.0;
  l.lo.drop = 0.1;
  l.lo.duplicate = 0.1;
  l.lo.corrupt = 0.05;
  l.lo.seed = 11;
  return l;
}

/// The drive seq `k` drives after `start` (the controller skips 0xFFFF: a cycle of 65535).
std::uint16_t drive_seq(std::uint16_t start, std::size_t k) { return static_cast<std::uint16_t>((start + k) % 65535u); }

void expect_same_run(const Loop& l, std::uint32_t clock_ms, std::uint16_t drive0, std::uint16_t speed0,
                     const std::string& what) {
  SCOPED_TRACE(what);
  const hil::LoopResult base = hil::run_host(l.sys, l.cc, l.lo);
  hil::LoopOptions w = l.lo;
  w.clock_start_ms = clock_ms;
  w.drive_seq_start = drive0;
  w.speed_seq_start = speed0;
  const hil::LoopResult r = hil::run_host(l.sys, l.cc, w);
  ASSERT_GT(base.steps.size(), 200u);
  ASSERT_GT(base.dropped + base.duplicated + base.corrupted, 40u);  // the faults are there
  ASSERT_EQ(r.steps.size(), base.steps.size());
  long differ = 0;
  for (std::size_t i = 0; i < base.steps.size(); ++i) {
    const auto &a = base.steps[i], &b = r.steps[i];
    differ += a.t_ms != b.t_ms || a.drive != b.drive || b.seq != drive_seq(drive0, a.seq) || a.speed != b.speed;
  }
  EXPECT_EQ(differ, 0) << "steps that differ from the run started at 0";
  // The runtime's float drive, bit for bit, at every feedback.
  ASSERT_EQ(r.events.size(), base.events.size());
  long float_differ = 0;
  for (std::size_t i = 0; i < base.events.size(); ++i)
    float_differ += base.events[i].kind != r.events[i].kind || base.events[i].drive != r.events[i].drive ||
                    base.events[i].y != r.events[i].y;
  EXPECT_EQ(float_differ, 0);
  // t_m after every tick: the same, so continuous across each wrap (no jump of 2^32 us or of a seq cycle).
  ASSERT_EQ(r.tm_us.size(), base.tm_us.size());
  long tm_differ = 0;
  for (std::size_t i = 0; i < base.tm_us.size(); ++i) tm_differ += base.tm_us[i] != r.tm_us[i];
  EXPECT_EQ(tm_differ, 0);
  // The wraps happen during the run: the stamps pass 2^32 us, the seqs pass their last value.
  bool us_wrapped = false, drive_wrapped = false;
  for (std::size_t i = 1; i < r.events.size(); ++i) us_wrapped |= r.events[i].t_us < r.events[i - 1].t_us;
  for (std::size_t i = 1; i < r.steps.size(); ++i) drive_wrapped |= r.steps[i].seq < r.steps[i - 1].seq;
  if (clock_ms != 0) {
    EXPECT_TRUE(us_wrapped);
  }
  if (drive0 != 0) {
    EXPECT_TRUE(drive_wrapped);
  }
  // And the loop regulates through them (last quarter within 10 % of the set-point).
  double err = 0;
  std::size_t n = 0;
  for (std::size_t i = r.y.size() * 3 / 4; i < r.y.size(); ++i, ++n) err += std::abs(r.y[i] - r.setpoint);
  EXPECT_LT(err / static_cast<double>(n), 0.1 * r.setpoint);
}

// 4 s into the 8 s run: the us stamps wrap (71.6 min of clock); 2 s in, the drive seq; 1.5 s in, the speed seq.
constexpr std::uint32_t kUsWrapMs = 4294967u - 4000u;
// The ms clock itself (49.7 days): ms and us stamps wrap together (2^32 x 1000 = 0 mod 2^32).
constexpr std::uint32_t kMsWrapMs = 0xFFFFFFFFu - 3999u;
constexpr std::uint16_t kDriveSeq = 65535u - 100u, kSpeedSeq = 65535u - 75u;

TEST(Firmware_Wrap, HostRuntimeDspAcrossTheUsStampAndSeqWraps) {
  expect_same_run(fig12(sim::predictor_from_name("dsp")), kUsWrapMs, kDriveSeq, kSpeedSeq, "dsp, us stamps 71.6 min");
}
TEST(Firmware_Wrap, HostRuntimeDspAcrossTheMsClockWrap) {
  expect_same_run(fig12(sim::predictor_from_name("dsp")), kMsWrapMs, kDriveSeq, kSpeedSeq, "dsp, ms clock 49.7 days");
}
TEST(Firmware_Wrap, HostRuntimeAspAcrossEveryWrap) {
  expect_same_run(fig12(sim::predictor_from_name("asp")), kUsWrapMs, kDriveSeq, kSpeedSeq, "asp, us stamps");
  expect_same_run(fig12(sim::predictor_from_name("asp")), kMsWrapMs, 0, kSpeedSeq, "asp, ms clock, speed seq only");
}

}  // namespace
