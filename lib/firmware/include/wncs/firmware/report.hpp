#pragma once
/// @file report.hpp
/// lib/firmware: building, measuring and running the generated firmware (lib/codegen writes it).
/// `wncs codegen --report`: what the generated firmware costs on the board. Flash and RAM come from the
/// target's size tool on the plain-C build (-Os); for the controller node the cost of one control
/// step comes from running it on simulated hardware: simavr's cycle counter on the UNO (closed loop
/// with the simulated network and motor, the fig12 scenario), qemu-system-arm's instruction count on
/// the Cortex-M3 (the runtime replaying the host run's events). Needs the toolchains of
/// scripts/install-deps.sh; a missing tool is an InputError naming it.
#include <cstdint>
#include <functional>
#include <string>

#include "wncs/codegen/codegen.hpp"
#include "wncs/design/design.hpp"

namespace wncs::firmware {

// The firmware is lib/codegen's (what it generates); these names read naturally here.
using codegen::Firmware;
using codegen::FirmwareOptions;
using codegen::Node;
using codegen::node_name;
using codegen::Target;
using codegen::target_info;
using codegen::TargetInfo;

struct Stats {
  double min = 0, mean = 0, max = 0;
};

struct Report {
  Target target = Target::uno;
  Node node = Node::controller;
  long flash_bytes = 0;             ///< text + data of the whole plain-C image
  long ram_bytes = 0;               ///< data + bss (static RAM; the stack comes on top)
  long controller_flash_bytes = 0;  ///< text + data of lib/runtime's objects alone (controller node)
  long controller_ram_bytes = 0;    ///< static RAM of the controller state and configuration (wncs_node.o + runtime)
  Stats per_step;                   ///< uno: cycles, due: instructions, per control period (tick + feedback steps)
  Stats tick, feedback;             ///< the two parts separately
  long steps = 0;                   ///< control periods measured
  long drives_compared = 0;         ///< drives checked against the host runtime in the same run
  long drive_mismatches = 0;        ///< of those, how many differed (0 expected)
  std::string method;               ///< how it was measured, one line
  bool log = false;                 ///< built with [codegen] log = true (its frames are in the sizes and cycles)
  codegen::Ident ident = codegen::Ident::off;  ///< plant node: built with [codegen] ident (in the sizes)
};

/// The closed-loop run a controller is measured over: the fig12 scenario over the [sim] settings
/// (network, seed, duration).
struct MeasureRun {
  design::NetworkOptions network;
  std::uint64_t seed = 1;
  double duration = 20.0;
  std::string origin = "fig12";  ///< where the run's network came from, for the method line
  /// Called (may be empty) with the stage ("build", "host run", "simavr", "qemu") and the simulated time
  /// reached in it [s] (0 for a stage without one), for the caller's progress line.
  std::function<void(const std::string& stage, double simulated_s)> progress;
};

/// Build `fw` in a temporary folder and measure it (see file comment). `d` is the design `fw` was
/// generated from (generate(d, opt)), `run` the closed loop of the cycle count. Throws InputError if a
/// tool is missing or the build fails.
Report measure(const Firmware& fw, const design::Design& d, const FirmwareOptions& opt, const MeasureRun& run);

}  // namespace wncs::firmware
