// wncs capture killed in the middle of a stream keeps what it had read: the files are written as the frames
// arrive, so after SIGKILL the run and the event log hold a valid prefix (the header, then whole rows, each row
// the frame sent), which `wncs sysid fit` and `wncs estimate` read; SIGHUP (the terminal closed) ends the capture
// as Ctrl-C does. The board is a pseudo-terminal pair made here, into which the test writes the frames live
// (a replayed stream, not simavr: what is tested is the capture's writing, and the frames are known exactly).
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
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "test_support.hpp"

using wncs::test::run_wncs;

namespace {

// The frame of docs/protocol.md, from the document: sync 0xA5, type, seq, ack, value (LE), CRC-8/SMBUS of 1..7.
constexpr std::uint8_t kKillDrive = 0x44, kKillSpeed = 0x59;
constexpr std::uint16_t kKillNoAck = 0xFFFF;
constexpr double kT = 0.02;  // the built-in system's T (no --config)

std::array<std::uint8_t, 9> kill_encode(std::uint8_t type, std::uint16_t seq, std::uint16_t ack, std::int16_t value) {
  const auto v = static_cast<std::uint16_t>(value);
  std::array<std::uint8_t, 9> w{0xA5,
                                type,
                                static_cast<std::uint8_t>(seq),
                                static_cast<std::uint8_t>(seq >> 8),
                                static_cast<std::uint8_t>(ack),
                                static_cast<std::uint8_t>(ack >> 8),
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

// Period k: drive k (value drive(k)), then speed frame k + 1 acknowledging it (value speed(k + 1)). Row k of the
// run is then t = k T, u = drive(k), y = speed(k) / 100 (speed_scale 100).
// The drive: 40 or 220 counts, changed every 7 periods by a fixed pattern; the speed: the paper's motor
// 4.159/(s + 3.888) sampled with the drive held (exact ZOH), in 0.01 rps on the wire, so the prefix fits.
std::int16_t drive(long k) { return ((k / 7) * 2654435761u >> 7) & 1 ? 220 : 40; }
std::int16_t speed(long k) {
  static const std::vector<std::int16_t> table = [] {
    const double ad = std::exp(-3.888 * kT), bd = 4.159 / 3.888 * (1 - ad);
    std::vector<std::int16_t> v;
    double y = 0;
    for (long i = 0; i < 4000; ++i) {
      v.push_back(static_cast<std::int16_t>(std::lround(100 * y)));
      y = ad * y + bd * drive(i);
    }
    return v;
  }();
  return table.at(static_cast<std::size_t>(k));
}
std::vector<std::uint8_t> period(long k) {
  std::vector<std::uint8_t> s;
  for (const auto& w :
       {kill_encode(kKillDrive, static_cast<std::uint16_t>(k), kKillNoAck, drive(k)),
        kill_encode(kKillSpeed, static_cast<std::uint16_t>(k + 1), static_cast<std::uint16_t>(k), speed(k + 1))})
    s.insert(s.end(), w.begin(), w.end());
  return s;
}

struct KillPty {
  int master = -1, slave = -1;
  std::string name;
  KillPty() {
    master = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) return;
    name = ::ptsname(master);
    slave = ::open(name.c_str(), O_RDWR | O_NOCTTY);  // held open raw: no hang-up, no echo
    termios t{};
    ::tcgetattr(slave, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(slave, TCSANOW, &t);
  }
  ~KillPty() {
    if (slave >= 0) ::close(slave);
    if (master >= 0) ::close(master);
  }
  void write(const std::vector<std::uint8_t>& b) const {
    for (std::size_t off = 0; off < b.size();) {
      const ssize_t n = ::write(master, b.data() + off, b.size() - off);
      if (n <= 0) return;
      off += static_cast<std::size_t>(n);
    }
  }
};

struct Capture {
  pid_t pid = -1;
  std::string dir;
};

/// The data rows (lines starting with a digit) in dir's run.csv and run.csv.partial-* files, the largest count.
long data_rows_in_run_files(const std::string& dir) {
  long best = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name != "run.csv" && name.rfind("run.csv.partial-", 0) != 0) continue;
    std::ifstream in(e.path());
    std::string line;
    long n = 0;
    while (std::getline(in, line))
      if (!line.empty() && line[0] >= '0' && line[0] <= '9') ++n;
    best = std::max(best, n);
  }
  return best;
}

/// wncs capture on `pty`, then `periods` periods written live (one every ms: 20 x the board's pace).
Capture start_and_stream(const KillPty& pty, const std::string& dir, long periods,
                         std::vector<std::string> extra = {}) {
  Capture c;
  c.dir = dir;
  std::vector<std::string> argv{WNCS_EXE,         "capture",  "--port",         pty.name, "--out",
                                dir + "/run.csv", "--events", dir + "/log.csv", "--quiet"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  c.pid = wncs::test::spawn_process(argv, dir + "/out", dir + "/err");
  EXPECT_TRUE(wncs::test::wait_until_open(c.pid, pty.name, 20.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // past open(): raw mode set, reading
  auto first = kill_encode(kKillSpeed, 0, kKillNoAck, speed(0));
  pty.write({first.begin(), first.end()});
  for (long k = 0; k < periods; ++k) {
    pty.write(period(k));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  // Wait until the capture has read and written everything (it writes after every read): its run file (run.csv,
  // or the partial file beside an existing one) holds a row per period, polled up to 30 s for a loaded machine
  // (two tests at once on two cores, or the sanitizers), then a moment for the event file written with it.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (data_rows_in_run_files(dir) < periods && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  return c;
}

/// The run file row by row against the frames sent: the header (comment lines, then t,u,y) first, then rows 0, 1,
/// ... with nothing missing or extra; returns the number of rows.
long check_run_prefix(const std::string& csv) {
  std::istringstream in(csv);
  std::string line;
  bool header = false;
  long k = 0;
  while (std::getline(in, line)) {
    EXPECT_FALSE(in.eof()) << "the last line has no newline: a row cut short";
    if (line.rfind("#", 0) == 0) {
      EXPECT_TRUE(!header || line.rfind("# end of the capture", 0) == 0) << line;
      continue;
    }
    if (!header) {
      EXPECT_EQ(line, "t,u,y");
      header = true;
      continue;
    }
    double t = 0, u = 0, y = 0;
    char tail = 0;
    EXPECT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf%c", &t, &u, &y, &tail), 3) << "row " << k << ": " << line;
    EXPECT_NEAR(t, k * kT, 5e-7) << "row " << k;
    EXPECT_EQ(u, drive(k)) << "row " << k;
    EXPECT_NEAR(y, speed(k) / 100.0, 1e-9) << "row " << k;
    if (::testing::Test::HasFailure()) return k;
    ++k;
  }
  EXPECT_TRUE(header) << csv.substr(0, 300);
  return k;
}

/// The event log: header t_ms,event,seq first, then sends of 0, 1, ... and recvs acknowledging them, in order.
long check_events_prefix(const std::string& csv, long* sends) {
  std::istringstream in(csv);
  std::string line;
  bool header = false;
  long rows = 0;
  *sends = 0;
  long recvs = 0;
  double last_t = -1;
  while (std::getline(in, line)) {
    EXPECT_FALSE(in.eof()) << "the last line has no newline: a row cut short";
    if (line.rfind("#", 0) == 0) continue;
    if (!header) {
      EXPECT_EQ(line, "t_ms,event,seq");
      header = true;
      continue;
    }
    double t = 0;
    char ev[8] = {};
    long seq = -1;
    const int got = std::sscanf(line.c_str(), "%lf,%7[a-z],%ld", &t, ev, &seq);
    EXPECT_GE(got, 2) << line;
    EXPECT_GE(t, last_t) << line;
    last_t = t;
    const std::string e(ev);
    if (e == "send") {
      EXPECT_EQ(seq, *sends) << line;
      ++*sends;
    } else if (e == "recv") {
      EXPECT_EQ(seq, recvs == 0 ? -1 : recvs - 1) << line;  // speed 0 acknowledges nothing, speed k + 1 drive k
      ++recvs;
    } else {
      EXPECT_EQ(e, "tick") << line;
    }
    if (::testing::Test::HasFailure()) return rows;
    ++rows;
  }
  EXPECT_TRUE(header);
  return rows;
}

TEST(Cli_CaptureKill, SigkillMidStreamLeavesAValidPrefixRowByRow) {
  KillPty pty;
  ASSERT_GE(pty.slave, 0) << "no pseudo-terminal";
  const std::string dir = wncs::test::temp_dir();
  const long periods = 300;
  Capture c = start_and_stream(pty, dir, periods);
  // Mid-stream: the capture is still reading (no --duration, the port open); more frames would follow.
  ASSERT_EQ(::kill(c.pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(c.pid, &status, 0), c.pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  const std::string run = wncs::test::read_file(dir + "/run.csv");
  // Every period written before the kill is a row (the newest sample waits for the drive after it).
  EXPECT_EQ(check_run_prefix(run), periods) << run.substr(0, 400);
  EXPECT_EQ(run.find("# end of the capture"), std::string::npos);  // no clean end: no closing line
  long sends = 0;
  const long events = check_events_prefix(wncs::test::read_file(dir + "/log.csv"), &sends);
  EXPECT_EQ(sends, periods);
  EXPECT_GE(events, 2 * periods + 1);
  // The prefix is what the other commands read.
  auto fit = run_wncs({"sysid", "fit", dir + "/run.csv", "--format", "json"});
  EXPECT_EQ(fit.exit_code, 0) << fit.err;
  auto est = run_wncs({"estimate", dir + "/log.csv", "--format", "json"});
  EXPECT_EQ(est.exit_code, 0) << est.err;
}

TEST(Cli_CaptureKill, SighupEndsTheCaptureCleanlyWithTheRowCount) {
  KillPty pty;
  ASSERT_GE(pty.slave, 0);
  const std::string dir = wncs::test::temp_dir();
  const long periods = 150;
  Capture c = start_and_stream(pty, dir, periods);
  ASSERT_EQ(::kill(c.pid, SIGHUP), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(c.pid, &status, 0), c.pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by SIGHUP instead of a clean end";
  ASSERT_EQ(WEXITSTATUS(status), 0) << wncs::test::read_file(dir + "/err");
  const std::string out = wncs::test::read_file(dir + "/out");
  EXPECT_NE(out.find("(hung up)"), std::string::npos) << out;
  EXPECT_NE(out.find("run.csv (150 rows t,u,y)"), std::string::npos) << out;
  const std::string run = wncs::test::read_file(dir + "/run.csv");
  EXPECT_EQ(check_run_prefix(run), periods);
  EXPECT_NE(run.find("\n# end of the capture: 150 rows.\n"), std::string::npos) << run.substr(run.size() - 100);
  long sends = 0;
  const long events = check_events_prefix(wncs::test::read_file(dir + "/log.csv"), &sends);
  EXPECT_NE(out.find("log.csv (" + std::to_string(events) + " events"), std::string::npos) << out;
}

// A file that exists is replaced only when the capture ends: killed midway, the old file is intact and the rows
// are in the file beside it, named on stderr; a clean end renames it over the old one.
TEST(Cli_CaptureKill, AnExistingFileIsReplacedOnlyAtTheEnd) {
  KillPty pty;
  ASSERT_GE(pty.slave, 0);
  const std::string dir = wncs::test::temp_dir();
  { std::ofstream(dir + "/run.csv") << "old run\n"; }
  { std::ofstream(dir + "/log.csv") << "old log\n"; }
  Capture c = start_and_stream(pty, dir, 40);
  ASSERT_EQ(::kill(c.pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(c.pid, &status, 0), c.pid);
  EXPECT_EQ(wncs::test::read_file(dir + "/run.csv"), "old run\n");
  EXPECT_EQ(wncs::test::read_file(dir + "/log.csv"), "old log\n");
  const std::string err = wncs::test::read_file(dir + "/err");
  const auto at = err.find(dir + "/run.csv.partial-");
  ASSERT_NE(at, std::string::npos) << err;
  const std::string partial = err.substr(at, err.find(' ', at) - at);
  EXPECT_EQ(check_run_prefix(wncs::test::read_file(partial)), 40);
  EXPECT_NE(err.find(dir + "/log.csv.partial-"), std::string::npos) << err;
  std::vector<std::filesystem::path> partials;  // what the killed capture left: removed by hand
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename().string().find(".partial-") != std::string::npos) partials.push_back(e.path());
  EXPECT_EQ(partials.size(), 2u);
  for (const auto& p : partials) std::filesystem::remove(p);

  KillPty pty2;
  c = start_and_stream(pty2, dir, 30);
  ASSERT_EQ(::kill(c.pid, SIGINT), 0);
  ASSERT_EQ(wncs::test::wait_exit(c.pid, 30.0), 0) << wncs::test::read_file(dir + "/err");
  EXPECT_EQ(check_run_prefix(wncs::test::read_file(dir + "/run.csv")), 30);
  long sends = 0;
  check_events_prefix(wncs::test::read_file(dir + "/log.csv"), &sends);
  EXPECT_EQ(sends, 30);
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos) << e.path();
}

}  // namespace
