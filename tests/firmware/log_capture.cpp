// End to end with no hardware: the UNO controller generated with [codegen] log = true runs
// in libsimavr in the closed loop of the HIL harness (network, motor); LIVE: while it runs, every byte its
// UART sends is written, after each simulated ms, into a pseudo-terminal pair made here, and `wncs capture
// --events` (started before the firmware) reads the other end as it arrives; the run ends with Ctrl-C (SIGINT).
// The captured log replays through `wncs estimate`, whose t_m after every tick must equal the t_m the
// firmware itself computed and streamed ('M' frames), and its events must be the host run's runtime calls.
// usage: fw_log_capture FIRMWARE.elf WNCS_EXE WORK_DIR [duration_s]
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "test_support.hpp"
#include "wncs/capture/log.hpp"
#include "wncs/core/config.hpp"
#include "wncs/core/system.hpp"
#include "wncs/firmware/hil.hpp"
#include "wncs/sim/loop.hpp"

using namespace wncs;

namespace {

int fail(const std::string& m) {
  std::printf("FAIL: %s\n", m.c_str());
  return 1;
}

}  // namespace

using wncs::test::wait_until_open;

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s FIRMWARE.elf WNCS_EXE WORK_DIR [duration]\n", argv[0]);
    return 2;
  }
  const std::string elf = argv[1], exe = argv[2], work = argv[3];
  Config cfg = Config::builtin_default();
  System sys = system_from_config(cfg);
  sim::SimOptions so = sim::scenario("fig12", sim::sim_options_from_config(cfg));
  so.setpoint = sys.pi.setpoint;
  wncs_ctrl_config cc = runtime::make_controller_config(sim::make_design(sys, so)).config;
  codegen::hil::LoopOptions lo;
  lo.network = so.network;
  lo.duration = argc > 4 ? std::atof(argv[4]) : 4.0;
  const auto host = codegen::hil::run_host(sys, cc, lo);

  // The pseudo-terminal a board's USB UART would be, and `wncs capture` on it before the firmware starts.
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) return fail("no pseudo-terminal");
  const std::string slave_name = ::ptsname(master);
  const int hold = ::open(slave_name.c_str(), O_RDWR | O_NOCTTY);  // keep the line up, raw
  termios t{};
  ::tcgetattr(hold, &t);
  ::cfmakeraw(&t);
  ::tcsetattr(hold, TCSANOW, &t);
  const std::string log_csv = work + "/fw-log.csv";
  std::filesystem::remove(log_csv);
  const pid_t pid = wncs::test::spawn_process(
      {exe, "capture", "--port", slave_name, "--duration", "300", "--events", log_csv, "--quiet"},
      work + "/capture.out", work + "/capture.out");
  if (!wait_until_open(pid, slave_name, 30.0)) return fail("wncs capture did not open " + slave_name);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // past open(): raw mode set, reading
  std::size_t live = 0;
  lo.on_uart = [&](const std::uint8_t* p, std::size_t n) {
    for (std::size_t off = 0; off < n;) {
      const ssize_t w = ::write(master, p + off, n - off);
      if (w <= 0) break;
      off += static_cast<std::size_t>(w);
    }
    live += n;
  };
  const auto avr = codegen::hil::run_avr(elf, sys, lo);
  if (!avr.firmware_error.empty()) return fail(avr.firmware_error);
  std::printf("firmware sent %zu bytes over %.1f s, %zu of them written live to %s as it ran\n", avr.uart_out.size(),
              lo.duration, live, slave_name.c_str());
  if (live != avr.uart_out.size()) return fail("not every byte went to the pseudo-terminal while the firmware ran");

  // 1. The stream itself (lib/capture's decoder): the firmware's log is the host run's runtime calls.
  capture::Decoder dec;
  std::vector<capture::Frame> frames;
  dec.feed(avr.uart_out, frames);
  capture::Recorder rec({sys.T, 100.0});
  capture::Text events;
  std::vector<capture::Recorder::TmSample> fw;
  for (const auto& f : frames) {
    rec.add(0.0, f);
    events.apply(rec.take_events());
    for (const auto& m : rec.take_firmware_tm()) fw.push_back(m);
  }
  if (!rec.has_firmware_log()) return fail("no log frames in the firmware's output");
  if (dec.stats().bad_crc != 0) return fail("corrupt frames in the firmware's own output");
  long host_ticks = 0, host_steps = 0;
  for (const auto& e : host.events) (e.kind == 0 ? host_ticks : host_steps)++;
  const std::string ev = events.s;
  long ticks = 0, recvs = 0, sends = 0;
  std::istringstream is(ev);
  for (std::string line; std::getline(is, line);) {
    ticks += line.find(",tick,") != std::string::npos;
    recvs += line.find(",recv,") != std::string::npos;
    sends += line.find(",send,") != std::string::npos;
  }
  std::printf("log: %ld ticks, %ld recv, %ld send; host run: %ld ticks, %ld steps; %zu t_m frames\n", ticks, recvs,
              sends, host_ticks, host_steps, fw.size());
  // The host run may stop a tick earlier or later at the end of the run (the firmware's last ms).
  if (std::labs(ticks - host_ticks) > 1 || recvs != sends || std::labs(sends - host_steps) > 1)
    return fail("the firmware's log does not match the host run's runtime calls");

  // 2. What `wncs capture` read live: ended by Ctrl-C once the pty is drained.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ::kill(pid, SIGINT);
  const int rc = wncs::test::wait_exit(pid, 600.0);
  ::close(hold);
  ::close(master);
  if (rc != 0)
    return fail("wncs capture exit " + std::to_string(rc) + ": " + wncs::test::read_file(work + "/capture.out"));
  if (wncs::test::read_file(log_csv) != ev + rec.events_trailer())
    return fail("wncs capture's event log differs from the decoded stream");

  // 3. The captured log through the estimator: its t_m after each tick = the firmware's 'M' frames.
  const pid_t epid = wncs::test::spawn_process({exe, "estimate", log_csv, "--format", "csv"}, work + "/estimate.csv",
                                               work + "/estimate.csv");
  if (wncs::test::wait_exit(epid, 600.0) != 0)
    return fail("wncs estimate failed: " + wncs::test::read_file(work + "/estimate.csv"));
  std::istringstream es(wncs::test::read_file(work + "/estimate.csv"));
  std::string line;
  std::getline(es, line);  // header
  std::vector<double> est_tm_ms;
  const std::size_t tm_col = [&] {
    std::size_t c = 0, pos = 0;
    std::string h = line + ",";
    for (std::size_t q; (q = h.find(',', pos)) != std::string::npos; pos = q + 1, ++c)
      if (h.substr(pos, q - pos) == "tm_s") return c;
    return std::string::npos;
  }();
  if (tm_col == std::string::npos) return fail("no tm_s column in estimate's CSV: " + line);
  while (std::getline(es, line)) {
    std::vector<std::string> f;
    std::string cur;
    for (char ch : line + ",") {
      if (ch == ',') {
        f.push_back(cur);
        cur.clear();
      } else {
        cur += ch;
      }
    }
    if (f.size() > tm_col) est_tm_ms.push_back(1e3 * std::atof(f[tm_col].c_str()));  // estimate prints seconds
  }
  // The run may end between a tick's 'T' frame and its 'M' frame (still in the UART): one tick less.
  if (est_tm_ms.size() != fw.size() && est_tm_ms.size() != fw.size() + 1)
    return fail("estimate gave " + std::to_string(est_tm_ms.size()) + " ticks, the firmware " +
                std::to_string(fw.size()));
  double worst = 0;
  long changes = 0;
  for (std::size_t i = 0; i < fw.size(); ++i) {
    worst = std::max(worst, std::abs(est_tm_ms[i] - fw[i].tm_s * 1e3));
    if (i > 0 && fw[i].tm_s != fw[i - 1].tm_s) ++changes;
  }
  std::printf(
      "estimate replays %zu ticks; largest |t_m(estimate) - t_m(firmware)| = %g ms; the firmware's t_m changed %ld "
      "times\n",
      fw.size(), worst, changes);
  if (changes < 10) return fail("the firmware's t_m hardly changed: the comparison would show nothing");
  if (worst > 1e-3) return fail("t_m differs");  // integer us on the board vs ms printed by estimate
  std::printf("PASS\n");
  return 0;
}
