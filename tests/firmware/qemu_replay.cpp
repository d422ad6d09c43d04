// The runtime built for Cortex-M3 (arm-none-eabi-gcc -Os, soft float) under qemu-system-arm matches the
// host run: the host closed loop's runtime calls (fig12 network, seed 1) are replayed on the board build
// and every drive must be bit-identical (IEEE-754 single precision on both). Prints instructions per step.
// usage: fw_qemu_replay WORKDIR [duration_s] [predictor] [clock_start_ms drive_seq_start speed_seq_start drop
//                       duplicate corrupt seed]   (predictor: [sim] predictor by default, or dsp, ...)
// The wrap case: the host run with its clock and seqs started there (and the frame faults), replayed on the board
// build from the same clock and seq; the us stamps must pass 2^32 in it.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "wncs/codegen/codegen.hpp"
#include "wncs/core/system.hpp"
#include "wncs/firmware/hil.hpp"
#include "wncs/sim/loop.hpp"

using namespace wncs;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s WORKDIR [duration]\n", argv[0]);
    return 2;
  }
  Config cfg = Config::builtin_default();
  System sys = system_from_config(cfg);
  codegen::FirmwareOptions fo;
  fo.target = codegen::Target::due;
  sim::SimOptions settings = sim::design_settings(cfg, sys);
  if (argc > 3) settings.predictor = sim::predictor_from_name(argv[3]);
  codegen::Firmware fw = codegen::generate(sim::make_design(sys, settings, sim::design_source(cfg)), fo);
  sim::SimOptions so = sim::scenario("fig12", sim::sim_options_from_config(cfg));
  if (argc > 3) so.predictor = sim::predictor_from_name(argv[3]);
  so.setpoint = sys.pi.setpoint;
  codegen::hil::LoopOptions lo;
  lo.network = so.network;
  lo.duration = argc > 2 ? std::atof(argv[2]) : 6.0;
  const bool wrap = argc > 10;
  if (wrap) {
    lo.clock_start_ms = static_cast<std::uint32_t>(std::strtoul(argv[4], nullptr, 0));
    lo.drive_seq_start = static_cast<std::uint16_t>(std::strtoul(argv[5], nullptr, 0));
    lo.speed_seq_start = static_cast<std::uint16_t>(std::strtoul(argv[6], nullptr, 0));
    lo.drop = std::atof(argv[7]);
    lo.duplicate = std::atof(argv[8]);
    lo.corrupt = std::atof(argv[9]);
    lo.seed = std::strtoull(argv[10], nullptr, 10);
  }
  auto host = codegen::hil::run_host(sys, runtime::make_controller_config(sim::make_design(sys, so)).config, lo);
  std::filesystem::create_directories(argv[1]);
  auto q = codegen::hil::replay_on_qemu(fw, host, 20, argv[1]);
  auto fb = codegen::hil::stats(q.feedback_instructions);
  auto tk = codegen::hil::stats(q.tick_instructions);
  std::printf("predictor %s: ", fw.predictor.c_str());
  std::printf(
      "replayed %zu runtime calls: %ld drives compared, %ld differ; instructions per feedback step "
      "min/mean/max %.0f/%.0f/%.0f, per tick %.0f/%.0f/%.0f\n",
      host.events.size(), q.compared, q.mismatches, fb.min, fb.mean, fb.max, tk.min, tk.mean, tk.max);
  bool ok = q.compared > 50 && q.mismatches == 0;
  if (wrap) {
    bool us_wrapped = false;
    for (std::size_t i = 1; i < host.events.size(); ++i) us_wrapped |= host.events[i].t_us < host.events[i - 1].t_us;
    std::printf(
        "wrap: clock from %u ms, drive seq from %u, speed seq from %u: us stamps wrap: %s; %llu frames "
        "dropped, %llu duplicated, %llu corrupted\n",
        lo.clock_start_ms, lo.drive_seq_start, lo.speed_seq_start, us_wrapped ? "yes" : "no",
        static_cast<unsigned long long>(host.dropped), static_cast<unsigned long long>(host.duplicated),
        static_cast<unsigned long long>(host.corrupted));
    ok = ok && us_wrapped && host.dropped + host.duplicated + host.corrupted > 10;
  }
  std::printf("%s\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}
