#pragma once
/// @file hil.hpp
/// A test harness of lib/firmware, not a public API (its include folder is harness/, given to the
/// firmware tests and to lib/firmware's own sources only).
/// Hardware in the loop, simulated: the generated UNO controller firmware running in libsimavr, in
/// closed loop with the network of lib/sim (sim::Network, seeded) and the motor (the plant of the
/// system file, exact ZOH between the plant node's ticks), and the same loop with the host build of
/// lib/runtime in place of the firmware. The two runs share one world model, so with the same seed
/// their drive sequences must be equal step for step; any difference is a firmware defect (board glue,
/// protocol, time stamps, float code generation).
///
/// World model (1 ms grid, the boards' clock): the plant node samples every T (ms 0, T, 2T, ...), applies
/// the newest drive received, sends a speed frame tagged with that drive's seq; each frame's delay is
/// drawn from sim::Network (backward for speed frames, forward for drive frames, negative = lost);
/// arrival instants are rounded to the ms, and speed frames are spread so that at most one ends per ms
/// (the UART is serial). Fault injection on speed frames (seeded, independent of the network stream):
/// dropped, duplicated (sent again the next ms) or corrupted (one byte XOR-ed; the firmware must reject
/// it by CRC, the host run never sees it).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "wncs/core/system.hpp"
#include "wncs/firmware/report.hpp"
#include "wncs/runtime/controller.h"
#include "wncs/sim/network.hpp"

namespace wncs::firmware::hil {

struct LoopOptions {
  double duration = 6.0;        ///< s, simulated time, (0, 600]
  std::uint64_t seed = 1;       ///< network and fault streams
  sim::NetworkOptions network;  ///< delays ([sim] delay / scenario)
  double drop = 0.0;            ///< per speed frame, [0, 1]
  double duplicate = 0.0;       ///< per speed frame, [0, 1]
  double corrupt = 0.0;         ///< per speed frame, [0, 1]
  double speed_scale = 100.0;   ///< as in the firmware's WNCS_SPEED_SCALE
  double drive_scale = 1.0;     ///< as in the firmware's WNCS_DRIVE_SCALE (codegen::plant_io)
  std::uint32_t baud = 115200;  ///< firmware UART baud (for byte timing)
  /// Host run only: the controller's ms clock at the harness's ms 0 (its us stamps are ms x 1000 in 32 bits,
  /// as on the boards, so they wrap every 4294967.296 ms and the ms clock every 2^32 ms), the seq of its first
  /// drive (it skips 0xFFFF) and of the plant node's first speed frame: to start each just before its wrap.
  std::uint32_t clock_start_ms = 0;
  std::uint16_t drive_seq_start = 0;
  std::uint16_t speed_seq_start = 0;
  std::function<void(double simulated_s)> on_progress;  ///< every 0.1 s of simulated time (may be empty)
  /// Firmware only: called after every simulated ms with the bytes the firmware's UART sent in it (may be
  /// empty), while the run goes on (a test bridges them live to a pseudo-terminal).
  std::function<void(const std::uint8_t* bytes, std::size_t n)> on_uart;
};

/// One controller step as seen on the wire.
struct StepLog {
  std::uint32_t t_ms = 0;  ///< receive stamp (= send stamp)
  std::uint16_t ack = 0;   ///< seq the feedback answered
  std::int16_t speed = 0;  ///< speed value received (scaled)
  std::uint16_t seq = 0;   ///< seq of the drive sent
  std::int16_t drive = 0;  ///< drive sent (on the wire: drive x drive_scale)
};

/// One call into the runtime in the host run (for the Cortex-M3 replay).
struct Event {
  std::uint8_t kind = 0;  ///< 0 = on_tick, 1 = on_feedback
  std::uint32_t t_us = 0;
  std::uint16_t ack = 0;  ///< feedback: seq answered
  float y = 0;            ///< feedback: y_d
  std::uint16_t seq = 0;  ///< feedback: seq of the drive returned
  float drive = 0;        ///< feedback: the runtime's drive (float, before rounding to counts)
};

struct LoopResult {
  std::vector<Event> events;         ///< host run only: every runtime call, in order
  std::vector<StepLog> steps;        ///< every drive frame the controller sent, in order
  std::vector<double> y;             ///< plant output at the plant node's ticks
  std::vector<std::uint32_t> tm_us;  ///< host run only: the estimator's t_m [us] after every tick
  double setpoint = 0;
  std::uint64_t speed_frames = 0, dropped = 0, duplicated = 0, corrupted = 0, lost_in_network = 0;
  // Firmware only (simavr cycle counter, 16 MHz):
  std::vector<std::uint64_t> tick_cycles, feedback_cycles;  ///< one per wncs_ctrl_on_tick / on_feedback
  std::vector<std::uint64_t> period_cycles;                 ///< per control period T: sum of both
  std::string firmware_error;                               ///< empty, or why the firmware run stopped early
  std::vector<std::uint8_t> uart_out;  ///< firmware only: every byte its UART transmitted, in order
  /// Host run only: the controller's us stamp at its init and its first drive's seq (LoopOptions' clock_start_ms
  /// x 1000 and drive_seq_start), for a replay that starts where it started.
  std::uint32_t start_us = 0;
  std::uint16_t start_seq = 0;
};

/// The loop with the host build of lib/runtime as the controller.
LoopResult run_host(const System& sys, const wncs_ctrl_config& cfg, const LoopOptions& opt);

/// True when this build can run AVR firmware (libsimavr was found at build time).
bool have_simavr();

/// The loop with the UNO controller firmware `elf` (ATmega328P at 16 MHz) in libsimavr.
/// Throws InputError if the firmware cannot be loaded or simavr is not available.
LoopResult run_avr(const std::string& elf, const System& sys, const LoopOptions& opt);

/// The host run's runtime calls replayed on the runtime built for Cortex-M3 (arm-none-eabi-gcc -Os,
/// qemu-system-arm -M mps2-an385 -icount shift=10, semihosting). `fw` is a controller firmware (its
/// wncs_config.h and src/runtime/ are compiled); `workdir` receives the build.
struct QemuReplay {
  long compared = 0;    ///< feedback steps whose seq and float drive were compared
  long mismatches = 0;  ///< of those, how many differed in any bit (0 expected)
  std::vector<double> tick_instructions, feedback_instructions;  ///< per call
  std::vector<double> period_instructions;                       ///< per control period T
};
/// Throws InputError if a tool is missing, the build fails or qemu does not finish.
QemuReplay replay_on_qemu(const Firmware& fw, const LoopResult& host, std::uint32_t T_ms, const std::string& workdir);

/// Summary statistics of a sample (all zero for an empty one).
Stats stats(const std::vector<std::uint64_t>& v);
Stats stats(const std::vector<double>& v);

}  // namespace wncs::firmware::hil

namespace wncs::codegen {
namespace hil = firmware::hil;  // the harness's former name (it lived in lib/codegen)
}  // namespace wncs::codegen
