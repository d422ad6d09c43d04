// `wncs codegen --report`: compile the generated sketch's plain-C variant with the target's gcc, read
// the sizes, and (controller) measure the control step on simulated hardware (hil.cpp).
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "internal.hpp"
#include "wncs/core/error.hpp"
#include "wncs/firmware/report.hpp"

namespace wncs::firmware {

namespace fs = std::filesystem;

namespace detail {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'')
      q.append("'\\''");
    else
      q.push_back(c);
  }
  q.push_back('\'');
  return q;
}

RunResult run_command(const std::string& cmd) {
  RunResult r;
  std::FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) throw InputError(fmt::format("cannot run {}", cmd));
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

void require_tool(const std::string& tool) {
  if (run_command(fmt::format("command -v {}", tool)).status != 0)
    throw InputError(fmt::format("--report needs {} on PATH (Debian packages: see scripts/install-deps.sh)", tool));
}

TempDir::TempDir() {
  for (int i = 0;; ++i) {
    path = fs::temp_directory_path() / fmt::format("wncs-codegen-{}-{}", static_cast<long>(::getpid()), i);
    std::error_code ec;
    if (fs::create_directory(path, ec)) return;
    if (i > 1000) throw InputError("cannot create a temporary folder for --report");
  }
}
TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path, ec);
}

Sizes size_of(const std::string& size_tool, const std::vector<std::string>& files) {
  std::string cmd = size_tool + " -B";
  for (const auto& f : files) {
    cmd.push_back(' ');
    cmd.append(shell_quote(f));
  }
  RunResult r = run_command(cmd);
  if (r.status != 0) throw InputError(fmt::format("{} failed: {}", size_tool, r.output));
  Sizes s;
  std::istringstream in(r.output);
  std::string line;
  std::getline(in, line);  // header: text data bss dec hex filename
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    long text = 0, data = 0, bss = 0;
    if (ls >> text >> data >> bss) {
      s.text += text;
      s.data += data;
      s.bss += bss;
    }
  }
  return s;
}

std::vector<NmSymbol> nm_symbols(const std::string& nm_tool, const std::vector<std::string>& files) {
  std::string cmd = nm_tool + " -S --defined-only";
  for (const auto& f : files) {  // appended piecewise: GCC 12 warns (-Wrestrict, falsely) on " " + s
    cmd.push_back(' ');
    cmd.append(shell_quote(f));
  }
  RunResult r = run_command(cmd);
  if (r.status != 0) throw InputError(fmt::format("{} failed: {}", nm_tool, r.output));
  std::vector<NmSymbol> out;
  std::istringstream in(r.output);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string addr, size, type, name;
    if (!(ls >> addr >> size >> type >> name) || type.size() != 1) continue;  // symbols without a size
    out.push_back({name, std::stol(size, nullptr, 16), type[0]});
  }
  return out;
}

namespace {
bool in_flash(char type) { return type == 't' || type == 'T' || type == 'r' || type == 'R'; }
bool in_ram(char type) { return type == 'd' || type == 'D' || type == 'b' || type == 'B'; }
}  // namespace

SymbolSizes linked_sizes(const std::vector<NmSymbol>& elf, const std::string& nm_tool,
                         const std::vector<std::string>& objects) {
  SymbolSizes s;
  if (objects.empty()) return s;
  std::vector<std::string> names;
  for (const auto& sym : nm_symbols(nm_tool, objects)) names.push_back(sym.name);
  std::sort(names.begin(), names.end());
  for (const auto& sym : elf) {
    if (!std::binary_search(names.begin(), names.end(), sym.name)) continue;
    if (in_ram(sym.type))
      s.ram += sym.size;
    else if (in_flash(sym.type))
      s.flash += sym.size;
  }
  return s;
}

BuiltFirmware build_plain(const Firmware& fw, const fs::path& dir) {
  const TargetInfo& ti = target_info(fw.target);
  std::string gcc(ti.compiler);
  require_tool(gcc);
  std::string folder = write_firmware(fw, dir.string(), true);
  fs::path sk(folder);
  std::string flags =
      fw.target == Target::uno
          ? "-mmcu=atmega328p -DF_CPU=16000000UL -Os -std=gnu99 -Wall -Wextra -Werror -ffunction-sections "
            "-fdata-sections"
          : "-mcpu=cortex-m3 -mthumb -Os -std=c99 -Wall -Wextra -Werror -ffunction-sections -fdata-sections";
  std::string inc = fmt::format("-I{} -I{}", shell_quote(sk.string()), shell_quote((sk / "src/runtime").string()));
  std::vector<std::string> srcs, objs, runtime_objs, node_objs;
  for (const auto& f : fw.files) {
    if (f.path.size() < 2 || f.path.substr(f.path.size() - 2) != ".c") continue;
    srcs.push_back((sk / f.path).string());
  }
  BuiltFirmware b;
  for (std::size_t i = 0; i < srcs.size(); ++i) {
    std::string obj = (dir / fmt::format("obj{}.o", i)).string();
    RunResult r =
        run_command(fmt::format("{} {} {} -c -o {} {}", gcc, flags, inc, shell_quote(obj), shell_quote(srcs[i])));
    if (r.status != 0) throw InputError(fmt::format("{} failed on {}:\n{}", gcc, srcs[i], r.output));
    objs.push_back(obj);
    std::string rel = fs::relative(srcs[i], sk).generic_string();
    if (rel.rfind("src/runtime/", 0) == 0) runtime_objs.push_back(obj);
    if (rel == "wncs_node.c") node_objs.push_back(obj);
  }
  b.elf = (dir / (fw.name + ".elf")).string();
  std::string link = fmt::format("{} {} -o {}", gcc, flags, shell_quote(b.elf));
  for (const auto& o : objs) {
    link.push_back(' ');
    link.append(shell_quote(o));
  }
  if (fw.target == Target::due)
    link += fmt::format(" -nostartfiles --specs=nano.specs --specs=nosys.specs -T {}",
                        shell_quote((sk / "plain/sam3x8e.ld").string()));
  link += " -Wl,--gc-sections";
  link += " -lm";
  RunResult r = run_command(link);
  if (r.status != 0) throw InputError(fmt::format("linking {} failed:\n{}", b.elf, r.output));
  std::string size_tool = fw.target == Target::uno ? "avr-size" : "arm-none-eabi-size";
  require_tool(size_tool);
  b.image = size_of(size_tool, {b.elf});
  std::string nm_tool = fw.target == Target::uno ? "avr-nm" : "arm-none-eabi-nm";
  require_tool(nm_tool);
  const std::vector<NmSymbol> elf_symbols = nm_symbols(nm_tool, {b.elf});
  b.runtime = linked_sizes(elf_symbols, nm_tool, runtime_objs);
  b.node = linked_sizes(elf_symbols, nm_tool, node_objs);
  for (const auto& sym : elf_symbols)
    if (sym.name == "k_cfg" && in_flash(sym.type)) b.node_config_flash = sym.size;
  b.sketch = sk.string();
  return b;
}

}  // namespace detail

Report measure(const Firmware& fw, const design::Design& d, const FirmwareOptions& opt, const MeasureRun& run) {
  detail::TempDir tmp;
  if (run.progress) run.progress("build", 0.0);
  detail::BuiltFirmware b = detail::build_plain(fw, tmp.path);
  Report r;
  r.target = fw.target;
  r.node = fw.node;
  r.log = opt.log && fw.node == Node::controller;
  r.ident = fw.node == Node::plant ? opt.ident : codegen::Ident::off;
  r.flash_bytes = b.image.text + b.image.data;
  r.ram_bytes = b.image.data + b.image.bss;
  // The controller: lib/runtime's code and constants, plus the node's configuration (k_cfg, the
  // gains and the tau table the runtime reads: in flash on the AVR, see WNCS_RT_ROM) in flash; the
  // runtime's and the node's variables in RAM (UART buffers and the clock are the board's).
  r.controller_flash_bytes = b.runtime.flash + b.node_config_flash;
  r.controller_ram_bytes = b.runtime.ram + b.node.ram;
  r.method = fmt::format(
      "{} -Os plain-C build linked with --gc-sections; image sizes by {}, controller sizes by "
      "{} -S over the ELF (the symbols lib/runtime and the node define: code + configuration in "
      "flash, variables in RAM)",
      target_info(fw.target).compiler, fw.target == Target::uno ? "avr-size" : "arm-none-eabi-size",
      fw.target == Target::uno ? "avr-nm" : "arm-none-eabi-nm");
  if (fw.node == Node::controller) detail::measure_steps(fw, d, opt, run, b, tmp.path, r);
  return r;
}

}  // namespace wncs::firmware
