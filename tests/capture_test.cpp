// lib/capture: the frame decoder on byte streams with corruption, and the logs made from frames.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <string_view>

#include "wncs/capture/frames.hpp"
#include "wncs/capture/log.hpp"
#include "wncs/core/error.hpp"

using namespace wncs::capture;

namespace {

/// What a capture would have written of the run or the event log (the chunks taken so far, applied in order).
std::string run_text(Recorder& r) {
  Text t;
  t.apply(r.take_run());
  return t.s;
}
std::string events_text(Recorder& r) {
  Text t;
  t.apply(r.take_events());
  return t.s;
}

std::vector<std::uint8_t> bytes_of(std::string_view s) { return {s.begin(), s.end()}; }

TEST(Capture_Crc, CheckValueOfCrc8Smbus) {
  // The catalogue's check value of CRC-8/SMBUS (poly 0x07, init 0, no reflection): crc("123456789") = 0xF4
  // (Greg Cook's CRC catalogue, reveng; also quoted in docs/protocol.md).
  EXPECT_EQ(crc8(bytes_of("123456789")), 0xF4);
  EXPECT_EQ(crc8(bytes_of("")), 0x00);
}

TEST(Capture_Frames, WireLayoutOfDocsProtocol) {
  // docs/protocol.md: sync, type, seq LE, ack LE, value LE (int16), crc over bytes 1..7.
  const auto w = encode({kSpeed, 0x1234, 0xFFFF, -2});
  EXPECT_EQ(w[0], 0xA5);
  EXPECT_EQ(w[1], 0x59);
  EXPECT_EQ(w[2], 0x34);
  EXPECT_EQ(w[3], 0x12);
  EXPECT_EQ(w[4], 0xFF);
  EXPECT_EQ(w[5], 0xFF);
  EXPECT_EQ(w[6], 0xFE);  // -2 = 0xFFFE
  EXPECT_EQ(w[7], 0xFF);
  EXPECT_EQ(w[8], crc8(std::span(w).subspan(1, 7)));
}

std::vector<Frame> random_frames(std::mt19937& rng, int n) {
  std::vector<Frame> fs;
  std::uniform_int_distribution<int> v(-32768, 32767), b(0, 1);
  for (int i = 0; i < n; ++i)
    fs.push_back({b(rng) ? kDrive : kSpeed, static_cast<std::uint16_t>(i * 7919), static_cast<std::uint16_t>(v(rng)),
                  static_cast<std::int16_t>(v(rng))});
  return fs;
}

TEST(Capture_Decoder, RoundTripInAnyChunking) {
  std::mt19937 rng(3);
  const auto fs = random_frames(rng, 500);
  std::vector<std::uint8_t> stream;
  for (const auto& f : fs) {
    const auto w = encode(f);
    stream.insert(stream.end(), w.begin(), w.end());
  }
  for (std::size_t chunk : {1u, 2u, 8u, 9u, 10u, 4096u}) {
    Decoder d;
    std::vector<Frame> out;
    for (std::size_t i = 0; i < stream.size(); i += chunk)
      d.feed(std::span(stream).subspan(i, std::min(chunk, stream.size() - i)), out);
    ASSERT_EQ(out, fs) << "chunk " << chunk;
    EXPECT_EQ(d.stats().bytes, stream.size());
    EXPECT_EQ(d.stats().bad_crc, 0u);
    EXPECT_EQ(d.stats().skipped, 0u);
    EXPECT_EQ(d.pending(), 0u);
  }
}

TEST(Capture_Decoder, EverySingleBitErrorIsDroppedAndTheNextFrameReceived) {
  const Frame a{kSpeed, 41, 40, 1234}, b{kDrive, 42, kNoAck, 200};
  const auto wa = encode(a), wb = encode(b);
  for (int bit = 0; bit < 72; ++bit) {
    std::vector<std::uint8_t> s(wa.begin(), wa.end());
    s[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    s.insert(s.end(), wb.begin(), wb.end());
    Decoder d;
    std::vector<Frame> out;
    d.feed(s, out);
    ASSERT_EQ(out.size(), 1u) << "bit " << bit;
    EXPECT_EQ(out[0], b) << "bit " << bit;
    if (bit >= 8) {  // (a broken sync byte is skipped, not a frame)
      EXPECT_GE(d.stats().bad_crc, 1u) << "bit " << bit;
    }
  }
}

struct Mangled {
  std::vector<std::uint8_t> bytes;
  std::vector<Frame> intact;  ///< the frames sent whole, in order
  int corrupted = 0;
};

/// 2000 frames; one in ten with a flipped bit (after the sync byte), and, when `truncate`, one in ten
/// cut short; line noise (no sync bytes) before some.
Mangled mangle(std::uint32_t seed, bool truncate) {
  std::mt19937 rng(seed);
  const auto fs = random_frames(rng, 2000);
  Mangled m;
  std::uniform_int_distribution<int> what(0, 9), byte(0, 255), pos(0, 8), bit(0, 7);
  for (const auto& f : fs) {
    auto w = encode(f);
    const int k = what(rng);
    if (k == 0) {
      w[1 + pos(rng) % 8] ^= static_cast<std::uint8_t>(1u << bit(rng));
      ++m.corrupted;
      m.bytes.insert(m.bytes.end(), w.begin(), w.end());
    } else if (k == 1 && truncate) {
      m.bytes.insert(m.bytes.end(), w.begin(), w.begin() + 1 + pos(rng) % 8);
      ++m.corrupted;
    } else {
      if (k == 2)
        for (int i = 0, n = pos(rng); i < n; ++i) {
          const int g = byte(rng);
          m.bytes.push_back(static_cast<std::uint8_t>(g == kSync ? 0 : g));
        }
      m.bytes.insert(m.bytes.end(), w.begin(), w.end());
      m.intact.push_back(f);
    }
  }
  return m;
}

/// Frames returned that were not sent intact (matched greedily in order), and intact frames lost.
std::pair<int, int> invented_and_lost(const std::vector<Frame>& out, const std::vector<Frame>& intact) {
  int invented = 0;
  std::size_t j = 0, matched = 0;
  for (const auto& f : out) {
    std::size_t k = j;
    while (k < intact.size() && !(intact[k] == f)) ++k;
    if (k == intact.size()) {
      ++invented;
      continue;
    }
    j = k + 1;
    ++matched;
  }
  return {invented, static_cast<int>(intact.size() - matched)};
}

TEST(Capture_Decoder, BitErrorsAndLineNoiseNeverYieldABadFrame) {
  for (std::uint32_t seed : {11u, 12u, 13u}) {
    const Mangled m = mangle(seed, false);
    Decoder d;
    std::vector<Frame> out;
    d.feed(m.bytes, out);
    const auto [invented, lost] = invented_and_lost(out, m.intact);
    EXPECT_EQ(invented, 0) << "seed " << seed;
    EXPECT_EQ(lost, 0) << "seed " << seed;
    EXPECT_GE(d.stats().bad_crc, static_cast<std::uint64_t>(m.corrupted)) << "seed " << seed;
    EXPECT_EQ(d.stats().frames, out.size());
  }
}

TEST(Capture_Decoder, TruncatedFramesFoolCrc8AboutOnceIn256) {
  // A frame cut short and followed by a good one makes a 9-byte candidate starting at a real sync byte with
  // a real type: its CRC matches by chance with probability 1/256 (an 8-bit check cannot do better), so
  // a few invented frames are expected; far more would mean a resynchronisation bug.
  int invented = 0, lost = 0, truncations = 0;
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    const Mangled m = mangle(seed, true);
    Decoder d;
    std::vector<Frame> out;
    d.feed(m.bytes, out);
    const auto [i, l] = invented_and_lost(out, m.intact);
    invented += i;
    lost += l;
    truncations += m.corrupted / 2;  // about half of the corruptions are truncations
  }
  EXPECT_LE(invented, truncations / 64);  // 4x the 1/256 expectation
  EXPECT_LE(lost, truncations / 64);      // an invented frame can swallow the head of the next good one
}

TEST(Capture_Decoder, UnknownTypesAreCountedNotReturned) {
  Decoder d;
  std::vector<Frame> out;
  const auto w = encode({0x51, 1, 2, 3});
  d.feed(w, out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(d.stats().unknown, 1u);
}

TEST(Capture_Recorder, RunRowsUseThePlantClockAndTheDriveHeldAfterEachSample) {
  Recorder r({0.02, 100.0});
  // plant seq wraps at 65536; drives 10 and 11; a duplicate and a reordered speed frame.
  r.add(0.000, {kSpeed, 65534, kNoAck, 0});  // sample 0; drive 10 follows it
  r.add(0.001, {kDrive, 10, kNoAck, 200});
  r.add(0.020, {kSpeed, 65535, 10, 150});  // sample 1 (applied 10 over [0, T)); drive 11 follows
  r.add(0.021, {kDrive, 11, kNoAck, 40});
  r.add(0.022, {kSpeed, 65535, 10, 150});  // duplicate
  r.add(0.061, {kSpeed, 1, 11, 300});      // seq 0 lost: sample at 3 T; 11 was held before it
  r.add(0.062, {kSpeed, 0, 10, 170});      // late: not a row
  r.add(0.080, {kSpeed, 2, 99, 310});      // acknowledges a drive never seen: the sample before it has no row
  EXPECT_EQ(r.run_rows(), 2u);
  EXPECT_EQ(r.stats().duplicates, 2u);
  EXPECT_EQ(r.stats().unmatched, 1u);
  const std::string csv = run_text(r);
  EXPECT_NE(csv.find("t,u,y\n0.000000,200,0\n0.020000,40,1.5\n"), std::string::npos) << csv;
  EXPECT_EQ(csv.find("0.060000"), std::string::npos) << csv;
  const std::string ev = events_text(r);
  EXPECT_NE(ev.find("t_ms,event,seq\n0.000,tick,\n0.000,recv,\n1.000,send,10\n20.000,tick,\n20.000,recv,10\n"),
            std::string::npos)
      << ev;
}

TEST(Capture_Recorder, RejectsBadOptions) {
  EXPECT_THROW(Recorder({0.0, 100.0}), wncs::InputError);
  EXPECT_THROW(Recorder({0.02, -1.0}), wncs::InputError);
}

}  // namespace

// [codegen] log = true (docs/protocol.md, "Event log"): the 32-bit quantity is ack (low 16 bits) and value
// (high 16 bits); the events are the controller's, in its clock, and replace the link-derived ones.
TEST(Capture_Recorder, FirmwareLogFramesGiveTheControllersEventsAndTm) {
  auto log = [](std::uint8_t type, std::uint16_t seq, std::uint32_t x) {
    return Frame{type, seq, static_cast<std::uint16_t>(x & 0xFFFF),
                 static_cast<std::int16_t>(static_cast<std::uint16_t>(x >> 16))};
  };
  const std::uint32_t big = 70000;  // > 65535 ms: the high half is used
  std::vector<std::uint8_t> wire;
  for (const Frame& f : {log(kLogTick, kNoAck, big), log(kLogTm, kNoAck, 123456), log(kLogRecv, 7, big + 3),
                         log(kLogSend, 8, big + 3), Frame{kDrive, 8, kNoAck, 40}})
    for (auto b : encode(f)) wire.push_back(b);
  Decoder d;
  std::vector<Frame> frames;
  d.feed(wire, frames);
  ASSERT_EQ(frames.size(), 5u);
  EXPECT_EQ(log_value(frames[0]), big);
  EXPECT_EQ(log_value(frames[1]), 123456u);
  Recorder r({0.02, 100.0});
  for (const auto& f : frames) r.add(1.0, f);
  ASSERT_TRUE(r.has_firmware_log());
  const std::string ev = events_text(r);
  EXPECT_NE(ev.find("t_ms,event,seq\n70000,tick,\n70003,recv,7\n70003,send,8\n"), std::string::npos) << ev;
  const auto tm = r.take_firmware_tm();
  ASSERT_EQ(tm.size(), 1u);
  EXPECT_EQ(tm[0].t_ms, 70000.0);
  EXPECT_NEAR(tm[0].tm_s, 0.123456, 1e-15);
  EXPECT_TRUE(r.take_firmware_tm().empty());  // taken: not kept
}
