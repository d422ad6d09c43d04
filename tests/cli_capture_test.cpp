// wncs capture end to end with no hardware: a pseudo-terminal pair made here plays the board. This test
// writes protocol frames of a simulated motor run (with corrupt frames and line noise) into the master;
// `wncs capture` reads the slave; the captured run fits back to the simulated motor with `wncs sysid fit`,
// and the event log replays through `wncs estimate` to the round trip the test made.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "test_support.hpp"

using wncs::test::run_wncs;

namespace {

// The frame of docs/protocol.md, written here from the document (not with lib/capture's encoder, so the
// capture is checked against the specification): sync 0xA5, type, seq, ack, value (LE), CRC-8/SMBUS of 1..7.
constexpr std::uint8_t kDrive = 0x44, kSpeed = 0x59;
constexpr std::uint16_t kNoAck = 0xFFFF;
struct Frame {
  std::uint8_t type;
  std::uint16_t seq, ack;
  std::int16_t value;
};
std::array<std::uint8_t, 9> encode(const Frame& f) {
  const auto v = static_cast<std::uint16_t>(f.value);
  std::array<std::uint8_t, 9> w{0xA5,
                                f.type,
                                static_cast<std::uint8_t>(f.seq),
                                static_cast<std::uint8_t>(f.seq >> 8),
                                static_cast<std::uint8_t>(f.ack),
                                static_cast<std::uint8_t>(f.ack >> 8),
                                static_cast<std::uint8_t>(v),
                                static_cast<std::uint8_t>(v >> 8),
                                0};
  std::uint8_t crc = 0;
  for (int i = 1; i < 8; ++i) {
    crc ^= w[i];
    for (int b = 0; b < 8; ++b) crc = static_cast<std::uint8_t>(crc & 0x80 ? (crc << 1) ^ 0x07 : crc << 1);
  }
  w[8] = crc;
  return w;
}

struct Pty {
  int master = -1, slave = -1;
  std::string name;
  Pty() {
    master = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) return;
    name = ::ptsname(master);
    // Hold the slave open in raw mode, so the bytes written before wncs opens it are not echoed or
    // translated and the master never sees a hang-up in between.
    slave = ::open(name.c_str(), O_RDWR | O_NOCTTY);
    termios t{};
    ::tcgetattr(slave, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(slave, TCSANOW, &t);
  }
  ~Pty() {
    if (slave >= 0) ::close(slave);
    if (master >= 0) ::close(master);
  }
  void write(const std::vector<std::uint8_t>& b) const {
    std::size_t off = 0;
    while (off < b.size()) {
      const ssize_t n = ::write(master, b.data() + off, b.size() - off);
      if (n <= 0) return;
      off += static_cast<std::size_t>(n);
    }
  }
};

/// wncs with `args` in the background, stdout and stderr to files; returns the pid.
pid_t spawn(const std::vector<std::string>& args, const std::string& out, const std::string& err) {
  std::vector<std::string> argv{WNCS_EXE};
  argv.insert(argv.end(), args.begin(), args.end());
  return wncs::test::spawn_process(argv, out, err);
}

using wncs::test::wait_until_open;
std::string slurp(const std::string& p) { return wncs::test::read_file(p); }

/// The paper's motor (eq. (1): 4.159/(s + 3.888)) sampled every T = 0.02 s with the drive held (exact ZOH):
/// y[k+1] = e^{-aT} y[k] + (K/a)(1 - e^{-aT}) u[k]. The drive changes every 5 samples between 40 and 220 (a
/// fixed pseudo-random pattern). Frames as the nodes send them: drive j, then the speed frame that
/// acknowledges it. Every 37th speed frame goes out with a flipped bit (and is sent again intact, as the
/// next sample would be), and noise bytes come between some frames.
std::vector<std::uint8_t> motor_stream(int n, int& corrupted) {
  const double K = 4.159, a = 3.888, T = 0.02, ad = std::exp(-a * T), bd = K / a * (1 - ad);
  std::vector<std::uint8_t> s;
  auto put = [&](const Frame& f) {
    const auto w = encode(f);
    s.insert(s.end(), w.begin(), w.end());
  };
  double y = 0, u = 0;
  std::uint32_t lfsr = 0xACE1u;
  corrupted = 0;
  put({kSpeed, 0, kNoAck, 0});
  for (int k = 0; k < n; ++k) {
    if (k % 5 == 0) {
      lfsr = (lfsr >> 1) ^ (-(lfsr & 1u) & 0xB400u);
      u = (lfsr & 1u) ? 220 : 40;
    }
    put({kDrive, static_cast<std::uint16_t>(k), kNoAck, static_cast<std::int16_t>(u)});
    y = ad * y + bd * u;  // the speed at the next sample, the drive held over the period
    const Frame sp{kSpeed, static_cast<std::uint16_t>(k + 1), static_cast<std::uint16_t>(k),
                   static_cast<std::int16_t>(std::lround(y * 100))};
    if (k % 37 == 3) {
      auto w = encode(sp);
      w[6] ^= 0x10;
      s.insert(s.end(), w.begin(), w.end());
      ++corrupted;
    }
    if (k % 11 == 5) s.insert(s.end(), {0x00, 0x13, 0x37});
    put(sp);
  }
  return s;
}

TEST(Cli_Capture, PtyRunWithCorruptFramesFitsTheMotor) {
  Pty pty;
  ASSERT_GE(pty.slave, 0) << "no pseudo-terminal";
  const std::string dir = wncs::test::temp_dir();
  int corrupted = 0;
  const auto stream = motor_stream(400, corrupted);
  // Half before wncs opens the port (queued in the pty), half while it runs, in chunks.
  const std::size_t half = stream.size() / 2;
  pty.write({stream.begin(), stream.begin() + static_cast<long>(half)});
  const pid_t pid = spawn({"capture", "--port", pty.name, "--duration", "2.5", "--out", dir + "/run.csv", "--events",
                           dir + "/log.csv", "--format", "json"},
                          dir + "/out", dir + "/err");
  for (std::size_t i = half; i < stream.size(); i += 64) {
    pty.write(
        {stream.begin() + static_cast<long>(i), stream.begin() + static_cast<long>(std::min(i + 64, stream.size()))});
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << slurp(dir + "/err");
  const auto j = nlohmann::json::parse(slurp(dir + "/out"));
  EXPECT_GE(j["bad_frames"].get<int>(), corrupted);
  EXPECT_EQ(j["frames"].get<int>(), 1 + 400 * 2);
  EXPECT_EQ(j["run_rows"].get<int>(), 400);  // the newest sample waits for the drive after it
  EXPECT_EQ(j["bytes"].get<std::size_t>(), stream.size());
  EXPECT_EQ(j["ended"], "duration reached");

  // sysid recovers the motor the frames came from (quantised to 0.01 rps on the wire).
  auto fit = run_wncs({"sysid", "fit", dir + "/run.csv", "--format", "json"});
  ASSERT_EQ(fit.exit_code, 0) << fit.err;
  const auto f = nlohmann::json::parse(fit.out);
  const double K = f["K"].get<double>(), a = f["a"].get<double>();
  EXPECT_NEAR(K, 4.159, 4.159 * 0.01) << fit.out;
  EXPECT_NEAR(a, 3.888, 3.888 * 0.01) << fit.out;
}

TEST(Cli_Capture, EventLogReplaysTheLinkDelayThroughTheEstimator) {
  // Each drive is answered 40 ms later by the speed frame acknowledging it: the round trip the capture's
  // host stamps measure, and that `wncs estimate` must report as t_m (rule delayed: RTT >= T = 20 ms).
  Pty pty;
  ASSERT_GE(pty.slave, 0);
  const std::string dir = wncs::test::temp_dir();
  // Ended by Ctrl-C after the last frame (a fixed --duration raced the writes on a loaded machine: frames
  // buffered before wncs opened the port carried arrival stamps 0 ms apart); --duration only bounds it.
  const pid_t pid = spawn({"capture", "--port", pty.name, "--duration", "60", "--events", dir + "/log.csv"},
                          dir + "/out", dir + "/err");
  ASSERT_TRUE(wait_until_open(pid, pty.name, 20.0)) << "wncs capture did not open " << pty.name;
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // past open(): termios set up, reading
  for (int k = 0; k < 20; ++k) {
    const auto d = encode({kDrive, static_cast<std::uint16_t>(k), kNoAck, 100});
    pty.write({d.begin(), d.end()});
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
    const auto y = encode({kSpeed, static_cast<std::uint16_t>(k), static_cast<std::uint16_t>(k), 500});
    pty.write({y.begin(), y.end()});
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the last frames read and logged
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << slurp(dir + "/err");
  auto est = run_wncs({"estimate", dir + "/log.csv", "--format", "json"});
  ASSERT_EQ(est.exit_code, 0) << est.err;
  const auto e = nlohmann::json::parse(est.out);
  // Host stamps of frames read over a pty: a slow reader (a sanitizer build on a loaded machine) can get a drive
  // and its answer in one read, so single ticks may see a round trip near 0. The link delay itself shows in
  // the median of the measured t_m: 40 ms of sleep between the writes, plus scheduling.
  std::vector<double> tm;
  for (const auto& t : e["ticks"]) {
    if (t["rule"] != "delayed" && t["rule"] != "normal" && t["rule"] != "rejection") continue;
    tm.push_back(t["tm_s"].get<double>());
  }
  const int measured = static_cast<int>(tm.size());
  ASSERT_GE(measured, 10) << est.out.substr(0, 2000);
  std::sort(tm.begin(), tm.end());
  const double median = tm[tm.size() / 2];
  EXPECT_GE(median, 0.030) << est.out.substr(0, 2000);
  EXPECT_LE(median, 0.400) << est.out.substr(0, 2000);
}

TEST(Cli_Capture, CtrlCEndsTheCaptureWithTheFileComplete) {
  Pty pty;
  ASSERT_GE(pty.slave, 0);
  const std::string dir = wncs::test::temp_dir();
  int corrupted = 0;
  const auto stream = motor_stream(100, corrupted);
  pty.write(stream);
  const pid_t pid = spawn({"capture", "--port", pty.name, "--out", dir + "/run.csv"}, dir + "/out", dir + "/err");
  ASSERT_TRUE(wait_until_open(pid, pty.name, 20.0)) << "wncs capture did not open " << pty.name;
  std::this_thread::sleep_for(std::chrono::milliseconds(800));  // the buffered frames read
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal instead of a clean exit";
  ASSERT_EQ(WEXITSTATUS(status), 0) << slurp(dir + "/err");
  EXPECT_NE(slurp(dir + "/out").find("(interrupted)"), std::string::npos) << slurp(dir + "/out");
  const std::string csv = slurp(dir + "/run.csv");
  // 3 comment lines, header, rows, and the closing line of a clean end
  EXPECT_EQ(wncs::test::count_lines(csv), 4 + 100 + 1) << csv.substr(0, 300);
  EXPECT_NE(csv.find("\n# end of the capture: 100 rows.\n"), std::string::npos) << csv.substr(csv.size() - 200);
}

TEST(Cli_Capture, BadPortsAndOptionsGetOneClearMessage) {
  const std::string dir = wncs::test::temp_dir();
  auto r = run_wncs({"capture", "--port", dir + "/nope", "--out", dir + "/run.csv"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("cannot open serial port"), std::string::npos) << r.err;
  r = run_wncs({"capture", "--port", "/dev/null", "--out", dir + "/run.csv"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("not a serial port"), std::string::npos) << r.err;
  r = run_wncs({"capture", "--out", dir + "/run.csv"});
  EXPECT_EQ(r.exit_code, 2);
  r = run_wncs({"capture", "--port", "/dev/null"});
  EXPECT_EQ(r.exit_code, 2);
  r = run_wncs({"capture", "--port", "/dev/null", "--out", "x.csv", "--baud", "1234"});
  EXPECT_EQ(r.exit_code, 2);
  Pty pty;  // a port on which nothing arrives: exit 1, no file
  r = run_wncs({"capture", "--port", pty.name, "--duration", "0.3", "--out", dir + "/empty.csv"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no frame received"), std::string::npos) << r.err;
  EXPECT_FALSE(std::ifstream(dir + "/empty.csv").good());
}

}  // namespace
