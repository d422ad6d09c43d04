// Live end to end with no hardware: the UNO *plant* node generated with [codegen] ident
// (tests/firmware/ident.toml) runs in libsimavr against a simulated motor and encoder (lib/firmware's
// plant_run.hpp: the [plant] of the system, pulses on INT0); while it runs, every byte its UART sends is
// written at the board's own pace (simulated time no faster than the wall clock) into a pseudo-terminal pair
// made here; `wncs capture --out` reads the other end as it arrives and ends by itself when the run is
// complete; `wncs sysid fit` on the captured CSV must recover the simulated motor.
// usage: fw_ident_capture FIRMWARE.elf WNCS_EXE WORK_DIR CONFIG.toml [EXPECTED.csv]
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
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "test_support.hpp"
#include "wncs/capture/frames.hpp"
#include "wncs/capture/log.hpp"
#include "wncs/codegen/codegen.hpp"
#include "wncs/core/config.hpp"
#include "wncs/core/system.hpp"
#include "wncs/firmware/plant_run.hpp"

using namespace wncs;

namespace {

int fail(const std::string& m) {
  std::printf("FAIL: %s\n", m.c_str());
  return 1;
}

}  // namespace

using wncs::test::wait_exit;
using wncs::test::wait_until_open;

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s FIRMWARE.elf WNCS_EXE WORK_DIR CONFIG.toml\n", argv[0]);
    return 2;
  }
  const std::string elf = argv[1], exe = argv[2], work = argv[3], config = argv[4];
  const Config cfg = Config::from_file(config);
  const System sys = system_from_config(cfg);
  const codegen::FirmwareOptions fo = codegen::options_from_config(cfg);
  const long samples = std::lround(fo.ident_duration / sys.T);

  // 1. The pseudo-terminal the board's USB UART would be, and `wncs capture` reading it.
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) return fail("no pseudo-terminal");
  const std::string slave = ::ptsname(master);
  const int hold = ::open(slave.c_str(), O_RDWR | O_NOCTTY);  // keep the line up, raw (no echo, no CR/LF)
  termios t{};
  ::tcgetattr(hold, &t);
  ::cfmakeraw(&t);
  ::tcsetattr(hold, TCSANOW, &t);
  const std::string run_csv = work + "/ident-run.csv";
  std::filesystem::remove(run_csv);
  const pid_t cap = wncs::test::spawn_process(
      {exe, "capture", "--port", slave, "--config", config, "--out", run_csv, "--duration", "120", "--quiet"},
      work + "/ident-capture.out", work + "/ident-capture.err");
  if (!wait_until_open(cap, slave, 30.0)) return fail("wncs capture did not open " + slave);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // past open(): raw mode set, reading

  // 2. The firmware, live: bytes go to the pty as the simulated board sends them, at its pace.
  firmware::hil::PlantRunOptions po;
  po.duration = fo.ident_duration + 0.5;  // the run, its header and a margin after the last sample
  po.encoder_lines = fo.encoder_lines;
  po.realtime = 1.0;
  std::size_t written = 0;
  bool cap_done = false;
  int cap_status = 0;
  double cap_done_at = 0;
  double sim_s = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  po.on_uart = [&](const std::uint8_t* p, std::size_t n) {
    for (std::size_t off = 0; off < n;) {
      const ssize_t w = ::write(master, p + off, n - off);
      if (w <= 0) break;
      off += static_cast<std::size_t>(w);
    }
    written += n;
    sim_s += 1e-3;
    // Live: the capture must see the run end while the simulated board is still running.
    if (!cap_done && ::waitpid(cap, &cap_status, WNOHANG) == cap) {
      cap_done = true;
      cap_done_at = sim_s;
    }
  };
  const auto avr = firmware::hil::run_avr_plant(elf, sys, po);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (!avr.firmware_error.empty()) return fail(avr.firmware_error);
  std::printf(
      "plant firmware: %.1f s simulated in %.1f s of wall time, %zu bytes written live to %s, %llu encoder "
      "pulses\n",
      sim_s, wall, written, slave.c_str(), static_cast<unsigned long long>(avr.pulses));
  bool timed_out = false;
  const int rc = cap_done ? (WIFEXITED(cap_status) ? WEXITSTATUS(cap_status) : -1) : wait_exit(cap, 20.0, &timed_out);
  if (cap_done)
    std::printf("wncs capture ended at %.3f s of the board's simulated time (its last sample: %.3f s)\n", cap_done_at,
                static_cast<double>(samples) * sys.T);
  ::close(hold);
  ::close(master);
  const std::string cap_out = wncs::test::read_file(work + "/ident-capture.out");
  std::printf("wncs capture: %s", cap_out.c_str());
  if (rc != 0)
    return fail("wncs capture exit " + std::to_string(rc) + ": " + wncs::test::read_file(work + "/ident-capture.err"));
  if (timed_out) return fail("wncs capture did not end by itself when the identification run was complete");
  if (cap_out.find("identification run complete") == std::string::npos)
    return fail("wncs capture did not report the run complete");
  if (!cap_done) return fail("wncs capture was still running when the board's run had ended: not read live");

  // 3. What capture wrote = the stream decoded here (lib/capture), and its drives = the duty the simulated
  //    board put on its PWM pin (read from OCR2A by the harness, independent of the frames).
  capture::Decoder dec;
  std::vector<capture::Frame> frames;
  dec.feed(avr.uart_out, frames);
  capture::Recorder rec({sys.T, fo.speed_scale});
  capture::Text run;
  for (const auto& f : frames) {
    rec.add(0.0, f);
    run.apply(rec.take_run());
  }
  if (dec.stats().bad_crc != 0) return fail("corrupt frames in the firmware's own output");
  const std::string csv = wncs::test::read_file(run_csv);
  if (csv != run.s + rec.run_trailer()) return fail("the captured CSV differs from the firmware's decoded stream");
  if (static_cast<long>(rec.run_rows()) != samples)
    return fail("captured " + std::to_string(rec.run_rows()) + " rows, the run has " + std::to_string(samples));
  std::istringstream is(csv);
  std::string line;
  long rows = 0, duty_mismatch = 0, levels_low = 0, levels_high = 0;
  const long T_ms = std::lround(sys.T * 1000);
  // The first tick is T after the board's clock started (ms 0 of the harness): row k is ms (k + 1) T; the
  // duty written there holds until the next tick, so the harness's duty at the end of ms (k + 1) T + 1 is it.
  while (std::getline(is, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 't') continue;
    double tk = 0, u = 0, y = 0;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf", &tk, &u, &y) != 3) return fail("bad CSV row: " + line);
    const auto ms = static_cast<std::size_t>(std::lround(tk * 1000.0) + T_ms + 1);
    if (ms < avr.duty.size() && avr.duty[ms] != u) ++duty_mismatch;
    levels_low += u == fo.ident_low;
    levels_high += u == fo.ident_high;
    ++rows;
  }
  std::printf("rows %ld: drive %ld x %g, %ld x %g; %ld rows whose drive is not the PWM duty the board applied\n", rows,
              levels_low, fo.ident_low, levels_high, fo.ident_high, duty_mismatch);
  if (duty_mismatch != 0 || levels_low + levels_high != rows || levels_low < rows / 4 || levels_high < rows / 4)
    return fail("the drive column is not the PRBS the board applied");

  // 4. sysid fit on the captured run: the simulated motor's K and a (sys.plant, the harness's ground truth).
  const pid_t fit =
      wncs::test::spawn_process({exe, "sysid", "fit", run_csv, "--model", "first-order-delay", "--format", "json"},
                                work + "/ident-fit.json", work + "/ident-fit.err");
  bool fit_to = false;
  if (wait_exit(fit, 120.0, &fit_to) != 0)
    return fail("wncs sysid fit failed: " + wncs::test::read_file(work + "/ident-fit.err"));
  const auto j = nlohmann::json::parse(wncs::test::read_file(work + "/ident-fit.json"));
  const double K = j.at("K").get<double>(), a = j.at("a").get<double>(), theta = j.at("theta").get<double>();
  // The motor of the harness: K/(s + a) from [plant] (its only pole at -a, K = a G(0)).
  const double a0 = -sys.plant.tf.poles().at(0).real(), K0 = sys.plant.tf.dc_gain() * a0;
  std::printf(
      "sysid fit: K = %.5g (motor %.5g, %+.3f %%), a = %.5g (motor %.5g, %+.3f %%), theta = %.4g s "
      "(T / 2 = %.4g s), fit %.3f %%\n",
      K, K0, 100 * (K / K0 - 1), a, a0, 100 * (a / a0 - 1), theta, sys.T / 2, j.at("fit_percent").get<double>());
  // Tolerances: the speed the board reports is the encoder's pulse count over the period, i.e. the MEAN speed
  // over [(k-1)T, kT] quantised to 1 / (lines T) = 2.5 rps. The mean of a first-order response over the period
  // is its value at the period's middle to within (aT)^2 / 24 of the transient (0.03 % here), so the fit sees a
  // dead time of T / 2 (theta within 2 ms of 10 ms), and the quantisation acts as bounded noise of about 1 rps
  // rms on speeds of 50-210 rps, which moves K and a by a few tenths of a percent (their standard errors):
  // 1 % each.
  if (std::abs(K / K0 - 1) > 0.01 || std::abs(a / a0 - 1) > 0.01) return fail("K or a off by more than 1 %");
  if (std::abs(theta - sys.T / 2) > 0.002) return fail("theta is not the half period of the counting window");
  // 5. The documented run (docs/protocol.md's worked example fits examples/ident-run.csv): still what the firmware
  //    streams (the simulation is deterministic: same firmware, same motor, same bytes).
  if (argc > 5 && wncs::test::read_file(argv[5]) != csv)
    return fail(std::string("the captured run differs from ") + argv[5] +
                ": regenerate it (cp WORK_DIR/ident-run.csv) and the docs that show it");
  std::printf("PASS\n");
  return 0;
}
