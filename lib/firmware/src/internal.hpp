#pragma once
// Internals shared by report.cpp and hil.cpp: running tools, building the plain-C variant, sizes.
#include <filesystem>
#include <string>
#include <vector>

#include "wncs/codegen/codegen.hpp"
#include "wncs/firmware/report.hpp"

namespace wncs::firmware::detail {

struct RunResult {
  int status = -1;
  std::string output;  ///< stdout and stderr together
};
/// Run a shell command (arguments must already be quoted with shell_quote).
RunResult run_command(const std::string& cmd);
std::string shell_quote(const std::string& s);
/// Throw InputError naming `tool` if it is not on PATH.
void require_tool(const std::string& tool);

/// A temporary folder removed with everything in it.
struct TempDir {
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::filesystem::path path;
};

struct Sizes {
  long text = 0, data = 0, bss = 0;
};
/// Berkeley sizes summed over files (avr-size -B / arm-none-eabi-size -B).
Sizes size_of(const std::string& size_tool, const std::vector<std::string>& files);

/// What the linked image holds for a set of object files: the sizes (from `nm -S` on the ELF, so
/// after --gc-sections) of the symbols those objects define, split into flash (code and read-only
/// data, including `__flash` data on the AVR) and RAM (.data and .bss).
struct SymbolSizes {
  long flash = 0, ram = 0;
};
/// One symbol of `nm -S --defined-only`: name, size in bytes, type letter.
struct NmSymbol {
  std::string name;
  long size = 0;
  char type = '?';
};
/// nm_tool -S --defined-only over `files` (symbols without a size are skipped).
std::vector<NmSymbol> nm_symbols(const std::string& nm_tool, const std::vector<std::string>& files);
/// The sizes in the linked image (`elf`, read once with nm_symbols) of the symbols `objects` define.
SymbolSizes linked_sizes(const std::vector<NmSymbol>& elf, const std::string& nm_tool,
                         const std::vector<std::string>& objects);

struct BuiltFirmware {
  std::string sketch;  ///< the written sketch folder
  std::string elf;
  Sizes image;
  SymbolSizes runtime, node;   ///< what lib/runtime's and wncs_node.c's symbols take in the image
  long node_config_flash = 0;  ///< the controller node's k_cfg when it is in flash (0 when it is in RAM)
};
/// Write fw under dir and compile its plain-C variant with -Wall -Wextra -Werror -Os.
BuiltFirmware build_plain(const Firmware& fw, const std::filesystem::path& dir);

/// Fill r.per_step, r.tick, r.feedback, r.steps, r.drives_compared/mismatches and r.method.
void measure_steps(const Firmware& fw, const design::Design& d, const FirmwareOptions& opt, const MeasureRun& run,
                   const BuiltFirmware& b, const std::filesystem::path& dir, Report& r);

}  // namespace wncs::firmware::detail

namespace wncs::firmware::hil {
struct LoopResult;
struct LoopOptions;
}  // namespace wncs::firmware::hil

namespace wncs::firmware::detail {
/// Cortex-M3: replay the host run's controller events on the runtime under qemu-system-arm and count
/// instructions per step; fills r like measure_steps (`origin` names the run's network in the method line).
void measure_due(const Firmware& fw, const BuiltFirmware& b, const hil::LoopResult& host,
                 const std::filesystem::path& dir, const std::string& origin, Report& r);
}  // namespace wncs::firmware::detail
