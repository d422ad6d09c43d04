// The runtime built for Cortex-M3, replaying a host run under qemu-system-arm (hil.hpp).
#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "internal.hpp"
#include "wncs/core/error.hpp"
#include "wncs/firmware/hil.hpp"

namespace wncs::firmware {

namespace hil {

namespace fs = std::filesystem;

namespace {

constexpr double kTicksPerInstruction = 25.6;  // 25 MHz SysTick, -icount shift=10: 1024 ns per instruction

std::uint32_t bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

void write(const fs::path& p, std::string_view s) {
  fs::create_directories(p.parent_path());
  std::ofstream f(p, std::ios::binary);
  f.write(s.data(), static_cast<std::streamsize>(s.size()));
  if (!f) throw InputError(fmt::format("cannot write {}", p.string()));
}

}  // namespace

QemuReplay replay_on_qemu(const Firmware& fw, const LoopResult& host, std::uint32_t T_ms, const std::string& workdir) {
  if (fw.node != Node::controller) throw InputError("the Cortex-M3 replay needs a controller firmware");
  detail::require_tool("arm-none-eabi-gcc");
  detail::require_tool("qemu-system-arm");
  fs::path dir = fs::path(workdir) / "qemu-replay";
  fs::create_directories(dir);
  for (const char* f : {"startup.c", "semihost.h", "mps2_an385.ld", "replay_main.c"})
    write(dir / f, codegen::template_file(fmt::format("qemu/{}", f)));
  for (const auto& f : fw.files)
    if (f.path == "wncs_config.h" || f.path.rfind("src/runtime/", 0) == 0) write(dir / f.path, f.content);
  std::string ev = "typedef struct { uint8_t kind; uint32_t t_us; uint16_t ack; uint32_t y_bits; } replay_event;\n";
  ev += fmt::format("#define REPLAY_T0_US {}u\n#define REPLAY_SEQ0 {}u\n", host.start_us, host.start_seq);
  ev += fmt::format("#define REPLAY_N {}u\nstatic const replay_event replay_events[{}] = {{\n", host.events.size(),
                    std::max<std::size_t>(1, host.events.size()));
  for (const auto& e : host.events)
    ev += fmt::format("  {{{}u, {}u, {}u, 0x{:08x}u}},\n", e.kind, e.t_us, e.ack, bits(e.y));
  if (host.events.empty()) ev += "  {0u, 0u, 0u, 0u},\n";
  ev += "};\n";
  write(dir / "replay_events.h", ev);
  std::string elf = (dir / "replay.elf").string();
  auto q = [](const fs::path& p) { return detail::shell_quote(p.string()); };
  std::string cc = fmt::format(
      "arm-none-eabi-gcc -mcpu=cortex-m3 -mthumb -Os -std=c99 -Wall -Wextra -Werror -ffunction-sections "
      "-fdata-sections "
      "-I{} -I{} -o {} {} {} {} {} -nostartfiles --specs=nano.specs --specs=nosys.specs -T {} -Wl,--gc-sections -lm",
      q(dir), q(dir / "src/runtime"), detail::shell_quote(elf), q(dir / "startup.c"), q(dir / "replay_main.c"),
      q(dir / "src/runtime/controller.c"), q(dir / "src/runtime/estimator.c"), q(dir / "mps2_an385.ld"));
  auto r = detail::run_command(cc);
  if (r.status != 0) throw InputError(fmt::format("arm-none-eabi-gcc failed:\n{}", r.output));
  r =
      detail::run_command(fmt::format("timeout 300 qemu-system-arm -M mps2-an385 -nographic -monitor none -serial none "
                                      "-semihosting-config enable=on,target=native -icount shift=10 -kernel {}",
                                      detail::shell_quote(elf)));
  if (r.status != 0)
    throw InputError(fmt::format("qemu-system-arm failed (exit {}):\n{}", r.status, r.output.substr(0, 2000)));

  QemuReplay out;
  std::istringstream in(r.output);
  std::string line;
  std::size_t i = 0;
  bool end = false;
  double period_sum = 0;
  std::uint32_t period = 0;
  while (std::getline(in, line)) {
    if (line == "END") {
      end = true;
      break;
    }
    std::istringstream ls(line);
    std::string kind;
    ls >> kind;
    if (kind != "T" && kind != "F") continue;
    while (i < host.events.size() && host.events[i].kind != (kind == "T" ? 0 : 1)) ++i;
    if (i >= host.events.size()) throw InputError("qemu replay printed more events than were replayed");
    const Event& e = host.events[i++];
    std::uint32_t p = e.t_us / 1000u / T_ms;
    if (p != period) {
      if (period_sum > 0) out.period_instructions.push_back(period_sum);
      period_sum = 0;
      period = p;
    }
    double ticks = 0;
    if (kind == "T") {
      ls >> ticks;
      out.tick_instructions.push_back(ticks / kTicksPerInstruction);
    } else {
      unsigned seq = 0;
      std::string hex;
      ls >> seq >> hex >> ticks;
      out.feedback_instructions.push_back(ticks / kTicksPerInstruction);
      ++out.compared;
      if (seq != e.seq || std::stoul(hex, nullptr, 16) != bits(e.drive)) ++out.mismatches;
    }
    period_sum += ticks / kTicksPerInstruction;
  }
  if (period_sum > 0) out.period_instructions.push_back(period_sum);
  if (!end) throw InputError(fmt::format("qemu replay did not finish:\n{}", r.output.substr(0, 2000)));
  return out;
}

}  // namespace hil

namespace detail {

void measure_due(const Firmware& fw, const BuiltFirmware&, const hil::LoopResult& host,
                 const std::filesystem::path& dir, const std::string& origin, Report& r) {
  // T in ms from the first two ticks of the host run (the events are on the ms grid).
  std::uint32_t T_ms = 20;
  for (const auto& e : host.events)
    if (e.kind == 0) {
      T_ms = e.t_us / 1000u;
      break;
    }
  hil::QemuReplay q = hil::replay_on_qemu(fw, host, T_ms, dir.string());
  r.per_step = hil::stats(q.period_instructions);
  r.tick = hil::stats(q.tick_instructions);
  r.feedback = hil::stats(q.feedback_instructions);
  r.steps = static_cast<long>(q.period_instructions.size());
  r.drives_compared = q.compared;
  r.drive_mismatches = q.mismatches;
  r.method = fmt::format(
      "{}; instructions: the host run's runtime calls ({} closed loop) replayed on the runtime built for "
      "Cortex-M3, qemu-system-arm -M mps2-an385 -icount shift=10, SysTick ticks / 25.6, summed per period T",
      r.method, origin);
}

}  // namespace detail

}  // namespace wncs::firmware
