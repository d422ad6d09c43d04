// wncs codegen: write the Arduino sketch of one testbed node (lib/codegen), check a folder against it,
// or report the firmware's flash, RAM and cycles per control step on simulated hardware.
#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "commands.hpp"
#include "options.hpp"
#include "progress.hpp"
#include "render/fields.hpp"
#include "render/table.hpp"
#include "wncs/codegen/codegen.hpp"
#include "wncs/core/system.hpp"
#include "wncs/firmware/report.hpp"
#include "wncs/sim/loop.hpp"

namespace wncs::cli {

namespace {

constexpr std::string_view kSynopsis =
    "--target uno|due [--node controller|plant|relay] [--predictor KIND] [--series NAME] [--out DIR]\n"
    "                    [--force] [--check DIR] [--report [--report-periods N]] [--config FILE]\n"
    "                    [--format table|json]";

constexpr std::string_view kDescription =
    "Write a ready Arduino sketch folder DIR/NAME (NAME.ino, the node's C sources, the runtime of\n"
    "lib/runtime unchanged in src/runtime/ with wncs_runtime_sizes.h sizing its arrays to the series,\n"
    "and wncs_config.h with the gains, T, limits, estimator settings and the predictor's coefficient\n"
    "polynomials in tau (dsp: the plant's ZOH model and a delay line), kept in flash on the UNO) for one\n"
    "node of the paper's testbed (Fig. 6): the controller AB1 (delay estimator + adaptive Smith\n"
    "predictor + PI, Algorithm 1; --predictor dsp: the digital Smith predictor instead), the\n"
    "plant AB2 (encoder or analog input, the plant's output every T, the drive onto the PWM or DAC) or the\n"
    "relay AB3 (random delay of [sim] delay).\n"
    "plain/ holds the same node without the Arduino core (register-level board code, main.c, Makefile).\n"
    "The controller is configured exactly as `wncs simulate` runs it ([controller], [sampling], [sim]).\n"
    "Serial protocol (frames, checksum, what a node does with bad frames): docs/protocol.md.\n\n"
    "Generation is deterministic and atomic: files go to a temporary folder renamed into place; an\n"
    "existing DIR/NAME is refused unless --force. --check DIR compares DIR (the sketch folder or its\n"
    "parent) with what would be generated and exits 3 if anything differs (for CI).\n"
    "--report compiles the node with the target's gcc (avr-gcc or arm-none-eabi-gcc, -Os) and prints\n"
    "flash and RAM of the image (avr-size / arm-none-eabi-size) and of the controller's own code,\n"
    "configuration and variables (nm -S on the linked ELF); for the controller it also runs the\n"
    "firmware on simulated hardware over a closed-loop run (the system file's [sim] delay, seed and\n"
    "duration, at most --report-periods periods T; fig12's when the file gives no delay) and gives the\n"
    "cycles per control period in simavr (uno) or the instructions under qemu-system-arm (due), and how\n"
    "many drives differ from the host run of the same runtime (0 expected). Progress on stderr (a\n"
    "terminal, after 1 s; --quiet). Nothing is written with --report.\n\n"
    "Defaults: --node controller, --out ., --series from [sim] series (dfr), NAME = wncs_<node>;\n"
    "board settings from [codegen] (baud 115200, encoder_lines 20, speed_scale 100, relay_seed 1; the plant\n"
    "node's actuator and sensor: [drive_min, drive_max] onto the PWM's full range, the encoder's rev/s, or\n"
    "actuator, pwm_bits, drive_scale, sensor, analog_pin, sensor_scale, sensor_offset: docs/codegen.md).\n"
    "Exit codes: 0 ok, 1 bad input (nothing written), 2 usage, 3 --check found differences.";

constexpr std::string_view kExamples =
    "  wncs codegen --target uno --out firmware            # firmware/wncs_controller/wncs_controller.ino\n"
    "  wncs codegen --target uno --node plant --out firmware\n"
    "  wncs codegen --target due --series pade --out firmware --force\n"
    "  wncs codegen --target uno --predictor dsp --report\n"
    "  wncs codegen --target uno --out firmware --check firmware   # exit 3 if out of date\n"
    "  wncs codegen --target uno --report --format json";

nlohmann::json summary_json(const codegen::Firmware& fw, const std::string& folder) {
  nlohmann::json j;
  j["target"] = codegen::target_info(fw.target).name;
  j["node"] = codegen::node_name(fw.node);
  j["name"] = fw.name;
  j["folder"] = folder;
  j["files"] = nlohmann::json::array();
  for (const auto& f : fw.files) j["files"].push_back({{"path", f.path}, {"bytes", f.content.size()}});
  if (fw.node == codegen::Node::controller) {
    j["predictor"] = fw.predictor;
    j["series"] = fw.series;
    j["coefficient_check"] = {{"tm_min", fw.check.tm_lo},
                              {"tm_max", fw.check.tm_hi},
                              {"points", fw.check.points},
                              {"max_abs_error", fw.check.max_abs_error},
                              {"max_abs_coeff", fw.check.max_abs_coeff}};
  }
  if (fw.node == codegen::Node::relay)
    j["relay_delay_ms"] = {{"min", fw.relay_delay_min_ms}, {"max", fw.relay_delay_max_ms}};
  return j;
}

/// The --report figures as one field list: the JSON keys (sorted, as scripts read them: {"target",
/// "flash_bytes", "ram_bytes", "controller_flash_bytes", "cycles": {min, mean, max}}, "instructions"
/// for the due) and the table's rows (a human label where the key is terse).
render::Fields report_fields(const firmware::Report& r) {
  using render::Field;
  auto count = [](std::string name, long v, std::string label = {}, Field::Show show = Field::Show::all) {
    return Field{std::move(name), "", v, std::to_string(v), show, std::move(label)};
  };
  render::Fields f{render::text("target", std::string(codegen::target_info(r.target).name)),
                   render::text("node", std::string(codegen::node_name(r.node))),
                   count("flash_bytes", r.flash_bytes),
                   count("ram_bytes", r.ram_bytes),
                   count("controller_flash_bytes", r.controller_flash_bytes),
                   count("controller_ram_bytes", r.controller_ram_bytes)};
  if (r.node == codegen::Node::controller)  // [codegen] log: its frames are in the sizes and cycles above
    f.push_back(Field{"log", "", r.log, r.log ? "on" : "off", Field::Show::all, "log ([codegen] log)"});
  if (r.node == codegen::Node::plant)  // [codegen] ident: the run's code (lib/runtime ident.c) is in the sizes above
    f.push_back(Field{"ident", "", std::string(codegen::ident_name(r.ident)), std::string(codegen::ident_name(r.ident)),
                      Field::Show::all, "ident ([codegen] ident)"});
  const std::string unit = r.target == codegen::Target::uno ? "cycles" : "instructions";
  auto stats = [](const firmware::Stats& s) {
    return nlohmann::json{{"min", s.min}, {"mean", s.mean}, {"max", s.max}};
  };
  if (r.node == codegen::Node::controller) {
    f.push_back(render::json_only(unit, stats(r.per_step)));
    f.push_back(render::json_only("tick_" + unit, stats(r.tick)));
    f.push_back(render::json_only("feedback_" + unit, stats(r.feedback)));
  }
  if (r.steps > 0) {
    f.push_back(render::text_only(unit + " min", render::num(r.per_step.min)));
    f.push_back(render::text_only(unit + " mean", render::num(r.per_step.mean)));
    f.push_back(render::text_only(unit + " max", render::num(r.per_step.max)));
  }
  if (r.node == codegen::Node::controller || r.steps > 0) {
    const Field::Show show = r.node != codegen::Node::controller ? Field::Show::text_only
                             : r.steps > 0                       ? Field::Show::all
                                                                 : Field::Show::json_only;
    f.push_back(count("steps", r.steps, "control periods measured", show));
    f.push_back(count("drives_compared", r.drives_compared, "drives compared with the host run", show));
    f.push_back(count("drive_mismatches", r.drive_mismatches, "of which differ", show));
  }
  f.push_back(render::json_only("method", r.method));
  return f;
}

/// The flags.
void add_codegen_flags(po::options_description& desc) {
  desc.add_options()("target", po::value<std::string>(), "board: uno (ATmega328P) or due (SAM3X8E) (required)")(
      "node", po::value<std::string>()->default_value("controller"), "controller (AB1), plant (AB2) or relay (AB3)")(
      "predictor", po::value<std::string>(),
      "none | csp | asp | dsp (digital Smith predictor: ZOH plant model and a delay line of ceil(tm_max / T) "
      "samples, no series) (default: [sim] predictor, asp)");
  add_flags(desc, codegen::codegen_option_table(), "series", "name");  // lib/codegen's option table
  desc.add_options()("out", po::value<std::string>()->default_value("."), "folder that receives NAME/")(
      "force", po::bool_switch(), "replace an existing DIR/NAME")(
      "check", po::value<std::string>(), "compare this folder with what would be generated; exit 3 on difference")(
      "report", po::bool_switch(), "compile and measure flash, RAM and cycles per control step (writes nothing)")(
      "report-periods", po::value<long>()->default_value(500),
      "--report: the closed-loop run measures at most this many control periods T (of the [sim] duration), "
      "in [10, 100000]")("quiet,q", po::bool_switch(),
                         "no progress line on stderr for --report (shown only on a terminal, after 1 s)");
}

/// What the command line asks for: the design, the board settings, and what to do with the firmware.
struct Request {
  po::variables_map vm;
  bool json = false;
  sim::SimOptions settings;
  codegen::FirmwareOptions opt;
  design::Design design;
  bool file_network = false;  ///< the system file gives [sim] delay (--report runs it)
};

/// --target, --node, --series, --name and --predictor over [codegen] and [sim] of the system file; the
/// design built once (sim::make_design), as simulate builds it. nullopt: --help was shown.
std::optional<Request> parse_request(const Args& args) {
  po::options_description desc("Options");
  add_codegen_flags(desc);
  auto parsed = parse(args, desc, kSynopsis, kDescription, kExamples);
  if (!parsed) return std::nullopt;
  const auto& vm = parsed->vm;
  if (!vm.count("target")) throw UsageError("--target is required (uno or due); see 'wncs codegen --help'");
  if (parsed->format == Format::csv) throw UsageError("--format csv is not available for codegen (table or json)");
  if (vm.count("check") && vm["report"].as<bool>()) throw UsageError("--check and --report cannot be combined");
  Request q;
  q.vm = vm;
  q.json = parsed->format == Format::json;
  const Config cfg = load_config(*parsed);
  q.opt = codegen::options_from_config(cfg);
  q.opt.target = usage_choice([&] { return codegen::target_by_name(vm["target"].as<std::string>()); });
  q.opt.node = usage_choice([&] { return codegen::node_by_name(vm["node"].as<std::string>()); });
  apply_flags(vm, codegen::codegen_option_table(), q.opt);
  const System sys = system_from_config(cfg);
  // As simulate refuses it (lib/sim validate): firmware sampling a settled plant cannot control it.
  implausible(implausible_sampling(sys, sys.T, "sampling.T"), false);
  q.settings = sim::design_settings(cfg, sys);
  q.file_network = cfg.has("sim.delay");
  if (!q.opt.series.empty()) q.settings.series = q.opt.series;
  if (vm.count("predictor"))
    q.settings.predictor = usage_choice([&] { return sim::predictor_from_name(vm["predictor"].as<std::string>()); });
  q.design = sim::make_design(sys, q.settings, sim::design_source(cfg));
  if (q.design.timing != design::Timing::per_arrival)
    throw InputError(
        "sim.timing = \"periodic\" is simulated only: the generated nodes run the per-arrival controller of "
        "Algorithm 1 (set sim.timing = \"per-arrival\" or leave it out to generate firmware)");
  return q;
}

/// --check DIR: the differences as a table or JSON; exit 3 when there are any.
int run_check(const Request& q, const codegen::Firmware& fw) {
  const std::string dir = q.vm["check"].as<std::string>();
  auto diffs = codegen::check_firmware(fw, dir);
  if (q.json) {
    nlohmann::json j;
    j["folder"] = dir;
    j["up_to_date"] = diffs.empty();
    j["differences"] = nlohmann::json::array();
    for (const auto& d : diffs) j["differences"].push_back({{"path", d.path}, {"what", d.what}});
    std::cout << j.dump(2) << "\n";
  } else {
    render::Table t({"file", "status"});
    for (const auto& d : diffs) t.add({d.path, d.what});
    if (!diffs.empty()) t.print(std::cout);
  }
  if (!diffs.empty()) {
    std::cerr << fmt::format(
        "{} differs from what wncs codegen would generate ({} file(s)); regenerate with "
        "--out ... --force\n",
        dir, diffs.size());
    return static_cast<int>(ExitCode::requirement_not_met);
  }
  std::cerr << fmt::format("{} is up to date\n", dir);
  return 0;
}

/// --report: build and measure the node over a closed-loop run (lib/firmware), with progress on a terminal.
/// The run's network, seed and duration are the system file's [sim] when it gives a delay, else fig12's.
int run_report(const Request& q, const codegen::Firmware& fw) {
  const sim::SimOptions fig12 = q.file_network ? q.settings : sim::scenario("fig12", q.settings);
  Progress progress(q.vm["quiet"].as<bool>());
  // Bounded work: at most --report-periods control periods of the run (simavr runs about 0.5 s of a board per s).
  const long periods = q.vm["report-periods"].as<long>();
  if (periods < 10 || periods > 100000)
    throw UsageError(fmt::format("--report-periods must be in [10, 100000], got {}", periods));
  const double T = q.design.system.T;
  const double duration = std::min(fig12.duration, static_cast<double>(periods) * T);
  firmware::MeasureRun mrun{
      fig12.network,
      fig12.seed,
      duration,
      fmt::format("{}{}", q.file_network ? "[sim] of the system file" : "fig12",
                  duration < fig12.duration ? fmt::format(", the first {} periods of its {} s", periods, fig12.duration)
                                            : std::string()),
      {}};
  mrun.progress = [&](const std::string& stage, double t) {
    if (!progress.enabled()) return;
    if (stage == "build")
      progress.update(fmt::format("codegen --report: building with {}", codegen::target_info(fw.target).compiler));
    else if (stage == "qemu")
      progress.update("codegen --report: counting instructions under qemu-system-arm");
    else
      progress.update(fmt::format("codegen --report: {} {:.1f}/{} s", stage, t, duration));
  };
  firmware::Report r = firmware::measure(fw, q.design, q.opt, mrun);
  progress.done();
  const render::Fields f = report_fields(r);
  if (q.json)
    std::cout << nlohmann::json(render::to_json(f)).dump(2) << "\n";  // nlohmann::json: keys sorted
  else
    render::print_table(std::cout, f, "quantity", "value");
  std::cerr << "method: " << r.method << "\n";
  return 0;
}

/// Write the sketch folder, list its files, and say how well the float coefficients match.
int run_write(const Request& q, const codegen::Firmware& fw) {
  std::string folder = codegen::write_firmware(fw, q.vm["out"].as<std::string>(), q.vm["force"].as<bool>());
  if (q.json) {
    std::cout << summary_json(fw, folder).dump(2) << "\n";
  } else {
    render::Table t({"file", "bytes"});
    for (const auto& f : fw.files) t.add({f.path, std::to_string(f.content.size())});
    t.print(std::cout);
  }
  std::cerr << fmt::format("wrote {} ({} files): open {}/{}.ino in the Arduino IDE ({}), or build plain/ with make\n",
                           folder, fw.files.size(), folder, fw.name, codegen::target_info(fw.target).board);
  if (fw.node == codegen::Node::controller && fw.predictor == "dsp")
    std::cerr << fmt::format("predictor dsp: the float ZOH model matches the double one within {:.3g}\n",
                             fw.check.max_abs_error);
  else if (fw.node == codegen::Node::controller && fw.check.points > 0)
    std::cerr << fmt::format(
        "predictor '{}' ({}): float table matches the exact coefficients within {:.3g} over "
        "t_m in [{}, {}] s\n",
        fw.series, fw.predictor, fw.check.max_abs_error, fw.check.tm_lo, fw.check.tm_hi);
  return 0;
}

}  // namespace

int cmd_codegen(const Args& args) {
  const std::optional<Request> q = parse_request(args);
  if (!q) return 0;
  const codegen::Firmware fw = codegen::generate(q->design, q->opt);
  if (q->vm.count("check")) return run_check(*q, fw);
  if (q->vm["report"].as<bool>()) return run_report(*q, fw);
  return run_write(*q, fw);
}

}  // namespace wncs::cli
