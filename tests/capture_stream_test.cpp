// lib/capture's Recorder streams: the text of the run and the event log comes out as frames arrive, in whole
// lines with the header first, and nothing grows with the length of the capture; the 16-bit sequence numbers
// and the controller's 32-bit ms clock wrap without losing or inventing a row.
#include <gtest/gtest.h>

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "wncs/capture/frames.hpp"
#include "wncs/capture/log.hpp"

using namespace wncs::capture;

namespace {

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(Capture_Stream, EveryChunkIsWholeLinesWithTheHeaderFirst) {
  Recorder r({0.02, 100.0});
  Text run, events;
  std::size_t taken = 0;
  for (int k = 0; k < 50; ++k) {
    r.add(0.02 * k, {kSpeed, static_cast<std::uint16_t>(k), static_cast<std::uint16_t>(k ? k - 1 : kNoAck),
                     static_cast<std::int16_t>(10 * k)});
    r.add(0.02 * k + 0.001, {kDrive, static_cast<std::uint16_t>(k), kNoAck, static_cast<std::int16_t>(k)});
    const Chunk c = r.take_run(), e = r.take_events();
    EXPECT_FALSE(c.restart);
    EXPECT_FALSE(e.restart);
    EXPECT_TRUE(c.text.empty() || c.text.back() == '\n') << c.text;
    EXPECT_TRUE(e.text.back() == '\n') << e.text;
    run.apply(c);
    events.apply(e);
    taken += !c.text.empty();
    // The file so far: the header, then exactly the rows complete so far (sample k waits for the drive after it).
    if (k >= 1) {
      EXPECT_EQ(lines(run.s), 4 + k) << run.s;
    }
  }
  EXPECT_EQ(taken, 49u);  // a chunk at every period once the first row is complete
  EXPECT_EQ(run.s.rfind("t,u,y\n", 400), run.s.find("t,u,y\n"));
  EXPECT_EQ(run.s.find("t,u,y\n0.000000,0,0\n0.020000,1,0.1\n0.040000,2,0.2\n"), run.s.find("t,u,y\n"));
  EXPECT_EQ(r.run_rows(), 49u);
  EXPECT_EQ(r.run_trailer(), "# end of the capture: 49 rows.\n");
  EXPECT_EQ(r.stats().event_rows, 150u);  // 50 ticks, 50 sends, 50 recvs
  EXPECT_EQ(lines(events.s), 3 + 150);
  EXPECT_TRUE(r.take_run().empty());  // taken: the recorder holds no text any more
}

TEST(Capture_Stream, ThePlantsOwnRunAndANewHeaderRestartTheFile) {
  Recorder r({0.02, 100.0});
  Text run;
  r.add(0.00, {kSpeed, 0, kNoAck, 0});
  r.add(0.01, {kDrive, 0, kNoAck, 5});
  r.add(0.02, {kSpeed, 1, 0, 100});
  run.apply(r.take_run());
  EXPECT_NE(run.s.find("t,u,y\n0.000000,5,0\n"), std::string::npos) << run.s;
  r.add(0.03, {kIdentHead, 20, 3, 1});
  r.add(0.04, {kIdent, 0, 50, 0});
  Chunk c = r.take_run();
  EXPECT_TRUE(c.restart);  // the speed-frame rows give way to the plant's run
  run.apply(c);
  EXPECT_EQ(run.s.find("# identification run streamed by the plant node ([codegen] ident = step)"), 0u) << run.s;
  EXPECT_NE(run.s.find("t,u,y\n0.000000,50,0\n"), std::string::npos) << run.s;
  r.add(0.05, {kIdent, 1, 50, 200});
  r.add(0.06, {kIdentHead, 20, 2, 2});  // the board was reset: another run
  r.add(0.07, {kIdent, 0, 80, 0});
  c = r.take_run();
  EXPECT_TRUE(c.restart);
  run.apply(c);
  EXPECT_NE(run.s.find("ident = prbs"), std::string::npos) << run.s;
  EXPECT_EQ(run.s.substr(run.s.find("t,u,y\n")), "t,u,y\n0.000000,80,0\n");
  EXPECT_EQ(r.run_rows(), 1u);
  EXPECT_EQ(r.run_trailer(), "# end of the capture: 1 rows, 0 samples missing.\n");
}

// The controller's sequence numbers wrap every 65536 periods (21.8 min at T = 20 ms). A drive is matched to the
// acknowledgement by the drive itself, not by its 16-bit seq: after a wrap no drive is taken for a duplicate,
// and a speed frame acknowledging a drive that was lost is not matched to the one of the same seq 65536
// periods before.
TEST(Capture_Stream, SequenceWrapNeitherInventsDuplicatesNorMatchesAStaleDrive) {
  Recorder r({0.02, 100.0});
  const long n = 65536 + 300;
  Text run;
  r.add(0, {kSpeed, 0, kNoAck, 0});
  const long lost = 65535 + 100;  // this drive never arrives; drive 100 (its seq) did, 65535 periods before
  for (long k = 0; k < n; ++k) {
    const auto seq = static_cast<std::uint16_t>(k % 65535);  // as the controller: 0xFFFF (no ack) is skipped
    const auto u = static_cast<std::int16_t>(k % 200);
    if (k != lost) r.add(0, {kDrive, seq, kNoAck, u});
    r.add(0, {kSpeed, static_cast<std::uint16_t>(k + 1), seq, static_cast<std::int16_t>(k % 1000)});
    run.apply(r.take_run());
    (void)r.take_events();
  }
  EXPECT_EQ(r.stats().duplicates, 0u);
  EXPECT_EQ(r.stats().drive, static_cast<std::uint64_t>(n - 1));
  EXPECT_EQ(r.stats().unmatched, 1u);  // the sample before the lost drive has no row
  EXPECT_EQ(r.run_rows(), static_cast<std::size_t>(n - 1));
  // Every row: t = k T continuous across the wrap, u = the drive k (k mod 200), y = speed k.
  std::istringstream in(run.s);
  std::string line;
  long k = 0, bad = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 't') continue;
    if (k == lost) ++k;
    double t = 0, u = 0, y = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf", &t, &u, &y), 3) << line;
    const bool wrong =
        std::abs(t - 0.02 * k) > 5e-7 || u != k % 200 || std::abs(y - ((k == 0 ? 0 : (k - 1) % 1000) / 100.0)) > 1e-9;
    if (wrong && bad == 0) ADD_FAILURE() << "row " << k << ": " << line;
    bad += wrong;
    ++k;
  }
  EXPECT_EQ(k, n);
  EXPECT_EQ(bad, 0);
  // A repeated drive is a duplicate (the same drive, seen twice).
  r.add(0, {kDrive, static_cast<std::uint16_t>((n - 1) % 65535), kNoAck, 7});
  EXPECT_EQ(r.stats().duplicates, 1u);
}

// The controller's ms clock is 32 bits (49.7 days): the event log it streams stays in time order across the
// wrap, in ms of one unwrapped clock.
TEST(Capture_Stream, FirmwareClockWrapKeepsTheLogInOrder) {
  auto log = [](std::uint8_t type, std::uint16_t seq, std::uint32_t x) {
    return Frame{type, seq, static_cast<std::uint16_t>(x & 0xFFFF),
                 static_cast<std::int16_t>(static_cast<std::uint16_t>(x >> 16))};
  };
  Recorder r({0.02, 100.0});
  const std::uint32_t t0 = 0xFFFFFFFFu - 25;  // 26 ms before the wrap
  Text ev;
  std::vector<double> tick_ms;
  for (std::uint32_t i = 0; i < 4; ++i) {
    const std::uint32_t t = t0 + 20 * i;  // wraps between i = 1 and i = 2
    r.add(0, log(kLogTick, kNoAck, t));
    r.add(0, log(kLogTm, kNoAck, 1000 * i));
    r.add(0, log(kLogSend, static_cast<std::uint16_t>((65533 + i) % 65535), t));  // 0xFFFF is skipped
    ev.apply(r.take_events());
    for (const auto& m : r.take_firmware_tm()) tick_ms.push_back(m.t_ms);
  }
  EXPECT_NE(ev.s.find("\n4294967270,tick,\n4294967270,send,65533\n4294967290,tick,\n4294967290,send,65534\n"
                      "4294967310,tick,\n4294967310,send,0\n4294967330,tick,\n4294967330,send,1\n"),
            std::string::npos)
      << ev.s;
  ASSERT_EQ(tick_ms.size(), 4u);
  for (std::size_t i = 1; i < 4; ++i) EXPECT_DOUBLE_EQ(tick_ms[i] - tick_ms[i - 1], 20.0);
  EXPECT_EQ(r.events_trailer(), "# end of the capture: 8 events.\n");
}

}  // namespace
