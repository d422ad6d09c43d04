// Closed loop on simulated hardware: the generated UNO controller firmware in libsimavr
// against the host build of lib/runtime, same world (lib/sim network, motor, faults), same seed.
// Passes when every step happens at the same ms with the same seq in both runs (board glue, protocol,
// time stamps, fault handling), every drive is identical (avr-libc's float +, -, *, / round like
// IEEE-754 binary32, fw_avr_float_ops checks it, so the same runtime gives the same bits), and both
// loops regulate (mean |r - y| over the last quarter below 10 % of r).
// usage: fw_hil_closed_loop FIRMWARE.elf [duration_s] [drop] [duplicate] [corrupt] [seed] [predictor]
//                           [clock_start_ms drive_seq_start speed_seq_start]
// (predictor: the one the firmware was generated with, when not [sim] predictor, e.g. dsp). The wrap case: the
// firmware built with -DWNCS_TEST_CLOCK_START_MS and -DWNCS_TEST_DRIVE_SEQ_START of the same values, the host run
// started there too; it must also give the drives and the t_m after every tick of the host run started at 0
// (the estimator's t_m continuous across the wraps), and each clock and counter must pass its wrap in the run.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "wncs/core/config.hpp"
#include "wncs/core/system.hpp"
#include "wncs/firmware/hil.hpp"
#include "wncs/sim/loop.hpp"

using namespace wncs;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FIRMWARE.elf [duration] [drop] [duplicate] [corrupt] [seed]\n", argv[0]);
    return 2;
  }
  Config cfg = Config::builtin_default();
  System sys = system_from_config(cfg);
  sim::SimOptions so = sim::scenario("fig12", sim::sim_options_from_config(cfg));
  so.setpoint = sys.pi.setpoint;
  if (argc > 7) so.predictor = sim::predictor_from_name(argv[7]);
  wncs_ctrl_config cc = runtime::make_controller_config(sim::make_design(sys, so)).config;
  codegen::hil::LoopOptions lo;
  lo.network = so.network;
  lo.duration = argc > 2 ? std::atof(argv[2]) : 4.0;
  lo.drop = argc > 3 ? std::atof(argv[3]) : 0.0;
  lo.duplicate = argc > 4 ? std::atof(argv[4]) : 0.0;
  lo.corrupt = argc > 5 ? std::atof(argv[5]) : 0.0;
  lo.seed = argc > 6 ? std::strtoull(argv[6], nullptr, 10) : 1;

  const bool wrap = argc > 10;
  bool wraps_ok = true;
  if (wrap) {
    const codegen::hil::LoopResult base = codegen::hil::run_host(sys, cc, lo);
    lo.clock_start_ms = static_cast<std::uint32_t>(std::strtoul(argv[8], nullptr, 0));
    lo.drive_seq_start = static_cast<std::uint16_t>(std::strtoul(argv[9], nullptr, 0));
    lo.speed_seq_start = static_cast<std::uint16_t>(std::strtoul(argv[10], nullptr, 0));
    const codegen::hil::LoopResult w = codegen::hil::run_host(sys, cc, lo);
    long differ = base.steps.size() != w.steps.size() || base.tm_us != w.tm_us;
    for (std::size_t i = 0; i < std::min(base.steps.size(), w.steps.size()); ++i)
      differ += base.steps[i].t_ms != w.steps[i].t_ms || base.steps[i].drive != w.steps[i].drive;
    bool us_wrapped = false, seq_wrapped = false;
    for (std::size_t i = 1; i < w.events.size(); ++i) us_wrapped |= w.events[i].t_us < w.events[i - 1].t_us;
    for (std::size_t i = 1; i < w.steps.size(); ++i) seq_wrapped |= w.steps[i].seq < w.steps[i - 1].seq;
    const bool speed_wrapped = lo.speed_seq_start + w.speed_frames > 65536u;
    const bool ms_wrapped = lo.clock_start_ms + static_cast<std::uint64_t>(lo.duration * 1000) > 0xFFFFFFFFull;
    std::printf(
        "wrap: clock from %u ms (us stamps wrap: %s, ms clock wraps: %s), drive seq from %u (wraps: %s), speed seq "
        "from %u (wraps: %s); host run against the one started at 0: %ld steps or t_m differ (%zu ticks)\n",
        lo.clock_start_ms, us_wrapped ? "yes" : "no", ms_wrapped ? "yes" : "no", lo.drive_seq_start,
        seq_wrapped ? "yes" : "no", lo.speed_seq_start, speed_wrapped ? "yes" : "no", differ, w.tm_us.size());
    wraps_ok = differ == 0 && us_wrapped && (lo.drive_seq_start == 0 || seq_wrapped) &&
               (lo.speed_seq_start == 0 || speed_wrapped) && w.tm_us.size() > 100;
  }
  auto host = codegen::hil::run_host(sys, cc, lo);
  auto avr = codegen::hil::run_avr(argv[1], sys, lo);
  std::printf(
      "predictor %s, network %s, %.1f s, seed %llu: speed frames %llu (lost %llu, dropped %llu, duplicated %llu, "
      "corrupted %llu)\n",
      sim::predictor_name(so.predictor).c_str(), sim::describe(lo.network).c_str(), lo.duration,
      static_cast<unsigned long long>(lo.seed), static_cast<unsigned long long>(avr.speed_frames),
      static_cast<unsigned long long>(avr.lost_in_network), static_cast<unsigned long long>(avr.dropped),
      static_cast<unsigned long long>(avr.duplicated), static_cast<unsigned long long>(avr.corrupted));
  if (!avr.firmware_error.empty()) {
    std::printf("FAIL: %s\n", avr.firmware_error.c_str());
    return 1;
  }
  std::size_t n = std::min(host.steps.size(), avr.steps.size());
  long timing_mismatches = 0, drive_mismatches = 0;
  long first_drive_diff = -1;
  int max_diff = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& h = host.steps[i];
    const auto& a = avr.steps[i];
    if (h.t_ms != a.t_ms || h.seq != a.seq) {
      if (timing_mismatches < 5)
        std::printf("step %zu timing differs: host t=%u seq=%u | firmware t=%u seq=%u\n", i, h.t_ms, h.seq, a.t_ms,
                    a.seq);
      ++timing_mismatches;
    }
    if (h.drive != a.drive) {
      if (first_drive_diff < 0) {
        first_drive_diff = static_cast<long>(i);
        std::printf("first drive difference at step %zu (t = %u ms): host %d, firmware %d\n", i, h.t_ms, h.drive,
                    a.drive);
      }
      max_diff = std::max(max_diff, std::abs(h.drive - a.drive));
      ++drive_mismatches;
    }
  }
  auto tail_error = [](const codegen::hil::LoopResult& r) {
    double err = 0;
    std::size_t cnt = 0;
    for (std::size_t i = r.y.size() * 3 / 4; i < r.y.size(); ++i, ++cnt) err += std::fabs(r.y[i] - r.setpoint);
    return cnt ? err / static_cast<double>(cnt) : 1e9;
  };
  double err_fw = tail_error(avr), err_host = tail_error(host);
  auto cyc = codegen::hil::stats(avr.feedback_cycles);
  std::printf(
      "steps: host %zu, firmware %zu; timing mismatches %ld; drives identical for the first %ld steps, "
      "%ld differ afterwards (max %d counts); last-quarter mean |r - y|: firmware %.3f, host %.3f (r = %.1f); "
      "feedback step cycles min/mean/max %.0f/%.0f/%.0f\n",
      host.steps.size(), avr.steps.size(), timing_mismatches,
      first_drive_diff < 0 ? static_cast<long>(n) : first_drive_diff, drive_mismatches, max_diff, err_fw, err_host,
      avr.setpoint, cyc.min, cyc.mean, cyc.max);
  bool ok = wraps_ok && timing_mismatches == 0 && host.steps.size() == avr.steps.size() && host.steps.size() > 50 &&
            drive_mismatches == 0 && err_fw < 0.1 * std::fabs(avr.setpoint) && err_host < 0.1 * std::fabs(avr.setpoint);
  std::printf("%s\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}
