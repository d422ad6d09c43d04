// Firmware generation: pick the templates for (target, node), fill in the board settings and, for the
// controller, the runtime configuration lib/sim runs for the same design (gains, limits, estimator, predictor table).
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cfloat>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "wncs/codegen/codegen.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/system.hpp"
#include "wncs/core/text.hpp"
#include "wncs/discretize/predictor.hpp"
#include "wncs/runtime/adaptor.hpp"
#include "wncs/runtime/controller.h"
#include "wncs/runtime/ident.h"

#include "wncs/version.hpp"

namespace wncs::codegen {

namespace {

struct Embedded {
  std::string_view path;
  std::string_view content;
};
// "runtime/src/controller.c", "runtime/include/wncs/runtime/controller.h", "template/sketch.ino", ...
const Embedded kEmbedded[] = {
#include "embedded_sources.inc"
};

std::string_view embedded(std::string_view path) {
  for (const auto& e : kEmbedded)
    if (e.path == path) return e.content;
  throw std::logic_error(fmt::format("wncs_codegen: embedded file {} missing", path));
}

constexpr std::array kTargets{
    TargetInfo{Target::uno, "uno", "Arduino UNO", "ATmega328P", "avr-gcc", 11, 2},
    TargetInfo{Target::due, "due", "Arduino DUE", "SAM3X8E", "arm-none-eabi-gcc", 9, 2},
};
constexpr std::array<std::string_view, 3> kNodes{"controller", "plant", "relay"};
constexpr std::array<long, 5> kBauds{9600, 19200, 38400, 57600, 115200};

std::string replace_all(std::string s, std::string_view from, std::string_view to) {
  std::size_t pos = 0;
  while ((pos = s.find(from, pos)) != std::string::npos) {
    s.replace(pos, from.size(), to);
    pos += to.size();
  }
  return s;
}

/// A float literal that reads back as exactly the same float.
std::string float_lit(float v) {
  // Backstop: "inf.0f" does not compile and a flushed-to-zero gain is refused at init.
  if (!std::isfinite(v) || (v != 0.0f && std::fabs(v) < FLT_MIN))
    throw InputError(
        fmt::format("a firmware constant ({:.6g}) is not a finite, normal binary32 float", static_cast<double>(v)));
  std::string s = fmt::format("{:.9g}", static_cast<double>(v));
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s + "f";
}

bool valid_name(std::string_view n) {
  if (n.empty() || n.size() > 63) return false;
  auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
  if (!alpha(n[0])) return false;
  return std::all_of(n.begin(), n.end(), [&](char c) { return alpha(c) || (c >= '0' && c <= '9'); });
}

std::string poly_text(const Poly& p) {
  if (p.is_zero()) return "0";
  std::string s;
  for (std::size_t k = 0; k < p.c.size(); ++k) {
    if (p.c[k] == 0.0) continue;
    if (s.empty())
      s += fmt::format("{:.9g}", p.c[k]);
    else
      s += fmt::format(" {} {:.9g}", p.c[k] < 0 ? '-' : '+', std::fabs(p.c[k]));
    if (k >= 1) s += " tau";
    if (k >= 2) s += fmt::format("^{}", k);
  }
  return s.empty() ? "0" : s;
}

struct ControllerPart {
  std::string init;  // the WNCS_CTRL_CONFIG_INIT macro and its comments
  CoefficientCheck check;
  std::string series, predictor;
  int n_coeffs = 1, n_pow = 1;                // the table's sizes (WNCS_RT_MAX_COEFFS / _TAU_POWERS of the firmware)
  int line = 1;                               // WNCS_RT_DSP_LINE: the DSP's delay line, 1 (unused) for the others
  wncs_predictor_kind kind = WNCS_PRED_NONE;  // WNCS_RT_ONLY_PREDICTOR
};

// The controller's configuration: exactly what lib/sim's simulate() runs for the same design
// (runtime::make_controller_config), written as the WNCS_CTRL_CONFIG_INIT macro.
ControllerPart controller_part(const design::Design& d) {
  const System& sys = d.system;
  const design::PredictorDesign& so = d.predictor;
  ControllerPart out;
  out.series = so.kind == design::PredictorKind::dsp ? "" : so.series_name;
  out.predictor = design::predictor_name(so.kind);
  const runtime::ControllerSetup setup = runtime::make_controller_config(d);
  // Float range first: a coefficient beyond FLT_MAX would become inf on the board.
  runtime::require_float_range(setup, so.series_name);
  std::string comments;
  if (setup.filter) {
    const auto& filter = *setup.filter;
    comments += fmt::format(" * Predictor G_sp(z) = (1 - G_dm(z)) G_hat(z), eqs. (9)-(11), series '{}', T = {} s:\n",
                            so.series_name, sys.T);
    for (std::size_t k = 0; k < filter.num.size(); ++k)
      comments += fmt::format(" *   num z^-{}: {}\n", k, poly_text(filter.num[k]));
    for (std::size_t k = 0; k < filter.den.size(); ++k)
      comments += fmt::format(" *   den z^-{}: {}\n", k, poly_text(filter.den[k]));
    comments += " *   (each divided by den z^-0 at the current t_m; the difference equation is eq. (12))\n";
  }
  if (setup.model) {
    const auto& zoh = *setup.model;
    comments += fmt::format(
        " * Digital Smith predictor G_sp(z) = G_zoh(z) (1 - z^-d), d = round(t_m / T){}; the plant\n"
        " * model G_zoh(z) is the ZOH discretisation of [plant] at T = {} s (tau-free, n_pow = 1):\n",
        so.fractional ? " or linearly interpolated (fractional)" : "", sys.T);
    for (std::size_t k = 0; k < zoh.num.size(); ++k) comments += fmt::format(" *   num z^-{}: {:.9g}\n", k, zoh.num[k]);
    for (std::size_t k = 0; k < zoh.den.size(); ++k) comments += fmt::format(" *   den z^-{}: {:.9g}\n", k, zoh.den[k]);
    out.line = wncs_dsp_line_size(&setup.config);
    comments += fmt::format(" *   delay line: {} samples, ceil(tm_max / T) (wncs_runtime_sizes.h)\n", out.line);
  }
  const wncs_ctrl_config& rc = setup.config;
  if (rc.drive_min < -32768.0f || rc.drive_max > 32767.0f)
    throw InputError(
        fmt::format("controller drive range [{}, {}] must lie within int16 [-32768, 32767] "
                    "(the drive frame carries it as int16){}",
                    sys.pi.drive_min, sys.pi.drive_max, d.origin.at("controller.drive_max")));

  // Evidence: the runtime's float evaluation against the exact double one on a t_m grid.
  out.check = runtime::check_float_table(setup, so);

  std::string s = "/* Controller configuration (lib/runtime wncs_ctrl_config), the one `wncs simulate` runs:\n";
  s += fmt::format(" * PI of eq. (3) / Algorithm 1: Kp = {}, Ki = {}, |I_sum| <= {}, drive in [{}, {}], r = {}.\n",
                   sys.pi.kp, sys.pi.ki, sys.pi.i_thres, sys.pi.drive_min, sys.pi.drive_max, d.setpoint);
  s += fmt::format(" * Predictor: {} (t_m clamp [{}, {}] s, CSP t_m = {} s).\n", out.predictor, so.tm_min, so.tm_max,
                   so.tm_fixed);
  s += comments + " */\n";
  s += "#define WNCS_CTRL_CONFIG_INIT \\\n  { \\\n";
  s += fmt::format("    .kp = {}, .ki = {}, .i_thres = {}, \\\n", float_lit(rc.kp), float_lit(rc.ki),
                   float_lit(rc.i_thres));
  s += fmt::format("    .drive_min = {}, .drive_max = {}, .setpoint = {}, \\\n", float_lit(rc.drive_min),
                   float_lit(rc.drive_max), float_lit(rc.setpoint));
  const char* kind = rc.predictor == WNCS_PRED_DSP   ? "WNCS_PRED_DSP"
                     : rc.predictor == WNCS_PRED_ASP ? "WNCS_PRED_ASP"
                     : rc.predictor == WNCS_PRED_CSP ? "WNCS_PRED_CSP"
                                                     : "WNCS_PRED_NONE";
  s += fmt::format("    .predictor = {}, .tm_fixed_s = {}, .tm_min_s = {}, .tm_max_s = {}, \\\n", kind,
                   float_lit(rc.tm_fixed_s), float_lit(rc.tm_min_s), float_lit(rc.tm_max_s));
  if (rc.predictor == WNCS_PRED_DSP) s += fmt::format("    .fractional = {}u, \\\n", rc.fractional);
  s += fmt::format("    .est = {{ .T_us = {}u, .tm_initial_us = {}u, .tm_cap_us = {}u }}, \\\n", rc.est.T_us,
                   rc.est.tm_initial_us, rc.est.tm_cap_us);
  s += fmt::format("    .table = {{ .n_num = {}u, .n_den = {}u, .n_pow = {}u, \\\n", rc.table.n_num, rc.table.n_den,
                   rc.table.n_pow);
  auto rows = [&](const char* field, const float(*m)[WNCS_RT_MAX_TAU_POWERS], int n) {
    std::string r = fmt::format("      .{} = {{ \\\n", field);
    for (int k = 0; k < n; ++k) {
      r += "        { ";
      for (int j = 0; j < rc.table.n_pow; ++j) r += (j ? ", " : "") + float_lit(m[k][j]);
      r += " }, \\\n";
    }
    return r + "      }, \\\n";
  };
  if (rc.table.n_num > 0) s += rows("num", rc.table.num, rc.table.n_num);
  if (rc.table.n_den > 0) s += rows("den", rc.table.den, rc.table.n_den);
  s += "    } \\\n  }\n";
  out.init = s;
  out.kind = rc.predictor;
  out.n_coeffs = std::max<int>(1, std::max(rc.table.n_num, rc.table.n_den));
  out.n_pow = std::max<int>(1, rc.table.n_pow);
  return out;
}

}  // namespace

std::string_view template_file(std::string_view name) { return embedded(fmt::format("template/{}", name)); }

const TargetInfo& target_info(Target t) {
  for (const auto& ti : kTargets)
    if (ti.id == t) return ti;
  throw std::logic_error("unknown target");
}

Target target_by_name(std::string_view name, std::string_view what) {
  for (const auto& ti : kTargets)
    if (ti.name == name) return ti.id;
  throw InputError(fmt::format("{} must be one of uno, due; got '{}'", what, echo(name)));
}

Node node_by_name(std::string_view name, std::string_view what) {
  for (std::size_t i = 0; i < kNodes.size(); ++i)
    if (kNodes[i] == name) return static_cast<Node>(i);
  throw InputError(fmt::format("{} must be one of controller, plant, relay; got '{}'", what, echo(name)));
}

std::string_view node_name(Node n) { return kNodes.at(static_cast<std::size_t>(n)); }

std::string_view ident_name(Ident i) {
  switch (i) {
    case Ident::step: return "step";
    case Ident::prbs: return "prbs";
    default: return "off";
  }
}

namespace {
using Row = OptionRow<FirmwareOptions>;
using OT = OptionType;
std::string show_num(double v) { return fmt::format("{}", v); }

const Row kRows[] = {
    {"codegen.baud", nullptr, OT::integer, nullptr, Range::positive(), "9600, 19200, 38400, 57600, 115200", "",
     "HC-05 UART rate",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view what) {
       if (std::find(kBauds.begin(), kBauds.end(), v.integer) == kBauds.end())
         throw InputError(
             fmt::format("{} must be one of 9600, 19200, 38400, 57600, 115200 (HC-05 rates the UNO's "
                         "UART reaches within 2.1 %), got {}",
                         what, v.integer));
       o.baud = static_cast<long>(v.integer);
     },
     [](const FirmwareOptions& o) { return show_num(static_cast<double>(o.baud)); }},
    {"codegen.encoder_lines", nullptr, OT::integer, nullptr, Range::closed(1, 1000), nullptr, "",
     "HC-020K slots per revolution (sensor = encoder: rev/s = pulses / (lines x T))",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view) { o.encoder_lines = static_cast<int>(v.integer); },
     [](const FirmwareOptions& o) { return show_num(o.encoder_lines); }},
    {"codegen.speed_scale", nullptr, OT::number, nullptr, Range{0.0, 1e4, true, false}, nullptr, "",
     "the plant's output (the speed, for the paper's motor) on the wire = round(y x scale), int16",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view) { o.speed_scale = v.number; },
     [](const FirmwareOptions& o) { return show_num(o.speed_scale); }},
    {"codegen.relay_seed", nullptr, OT::integer, nullptr, Range::closed(1, 4294967295.0), nullptr, "",
     "relay's xorshift32 seed",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view) {
       o.relay_seed = static_cast<std::uint32_t>(v.integer);
     },
     [](const FirmwareOptions& o) { return show_num(o.relay_seed); }},
    {"codegen.series",
     "series",
     OT::text,
     "arg",
     {},
     "a series name",
     "delay approximant of the predictor (default: [sim] series, dfr)",
     "predictor series",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view) { o.series = v.text; },
     [](const FirmwareOptions&) { return std::string("(`[sim] series`, dfr)"); }},
    {"codegen.name",
     "name",
     OT::text,
     "arg",
     {},
     "`[A-Za-z_][A-Za-z0-9_]*`",
     "sketch name (default wncs_<node>)",
     "sketch name",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view what) {
       if (!valid_name(v.text))
         throw InputError(
             fmt::format("{} must match [A-Za-z_][A-Za-z0-9_]* (at most 63 characters), got '{}'", what, echo(v.text)));
       o.name = v.text;
     },
     [](const FirmwareOptions&) { return std::string("`wncs_<node>`"); }},
    {"codegen.log",
     nullptr,
     OT::boolean,
     nullptr,
     {},
     nullptr,
     "",
     "controller node: stream its event log (tick, recv, send, t_m frames; docs/protocol.md) for `wncs capture "
     "--events`",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view) { o.log = v.boolean; },
     [](const FirmwareOptions& o) { return std::string(o.log ? "true" : "false"); }},
    {"codegen.ident",
     nullptr,
     OT::choice,
     nullptr,
     {},
     "off, step, prbs",
     "",
     "plant node: run a step or PRBS identification drive and stream (time, drive, speed) frames for `wncs "
     "capture --out` / `wncs sysid fit` (docs/protocol.md)",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view what) {
       if (v.text == "off")
         o.ident = Ident::off;
       else if (v.text == "step")
         o.ident = Ident::step;
       else if (v.text == "prbs")
         o.ident = Ident::prbs;
       else
         throw InputError(fmt::format("{} must be one of off, step, prbs, got '{}'", what, echo(v.text)));
     },
     [](const FirmwareOptions& o) { return std::string(ident_name(o.ident)); }},
    {"codegen.ident_low", nullptr, OT::number, nullptr, Range::any(), nullptr, "",
     "identification: the low drive level, whole units of the drive in [drive_min, drive_max], below `ident_high`",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view) { o.ident_low = v.number; },
     [](const FirmwareOptions& o) { return show_num(o.ident_low); }},
    {"codegen.ident_high", nullptr, OT::number, nullptr, Range::any(), nullptr, "",
     "identification: the high drive level, whole units of the drive in [drive_min, drive_max]",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view) { o.ident_high = v.number; },
     [](const FirmwareOptions& o) { return show_num(o.ident_high); }},
    {"codegen.ident_hold", nullptr, OT::duration, nullptr, Range::positive(), nullptr, "",
     "identification: step: the time at the low level first; PRBS: the time per bit [s], a whole number of T",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view) { o.ident_hold = v.number; },
     [](const FirmwareOptions& o) { return show_num(o.ident_hold) + " s"; }},
    {"codegen.ident_duration", nullptr, OT::duration, nullptr, Range::positive(), nullptr, "",
     "identification: the run's length [s], a whole number of T, at most 65535 T",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view) { o.ident_duration = v.number; },
     [](const FirmwareOptions& o) { return show_num(o.ident_duration) + " s"; }},
    {"codegen.link_timeout", nullptr, OT::duration, nullptr, Range::positive(), nullptr, "",
     "fail-safe: no valid frame for this long [s] and the plant applies `safe_drive`, the controller freezes its "
     "estimator (whole ms, at least 2 T, at most 60 s)",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view) { o.link_timeout = v.number; },
     [](const FirmwareOptions& o) {
       return o.link_timeout > 0 ? show_num(o.link_timeout) + " s" : std::string("tm_max + 3 T");
     }},
    {"codegen.safe_drive", nullptr, OT::number, nullptr, Range::any(), nullptr, "",
     "fail-safe: the plant node's drive while the link is lost, in the drive's units, in [drive_min, drive_max]",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view) { o.safe_drive = v.number; },
     [](const FirmwareOptions& o) {
       return std::isnan(o.safe_drive) ? std::string("the drive closest to 0") : show_num(o.safe_drive);
     }},
    {"codegen.actuator",
     nullptr,
     OT::choice,
     nullptr,
     {},
     "pwm, dac",
     "",
     "plant node: [drive_min, drive_max] drives the PWM (pin 11 UNO, pin 9 DUE) from 0 to 100 % duty, or (DUE) the "
     "DAC0 pin over its full 12-bit range",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view what) {
       if (v.text == "pwm")
         o.actuator = Actuator::pwm;
       else if (v.text == "dac")
         o.actuator = Actuator::dac;
       else
         throw InputError(fmt::format("{} must be one of pwm, dac, got '{}'", what, echo(v.text)));
     },
     [](const FirmwareOptions& o) { return std::string(o.actuator == Actuator::dac ? "dac" : "pwm"); }},
    {"codegen.pwm_bits", nullptr, OT::integer, nullptr, Range::closed(4, 12), nullptr, "",
     "plant node: the PWM's resolution (UNO: 8; DUE: up to 12, at the same 5.1 kHz)",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view) { o.pwm_bits = static_cast<int>(v.integer); },
     [](const FirmwareOptions& o) {
       return o.pwm_bits > 0 ? show_num(o.pwm_bits) : std::string("the board's finest (UNO 8, DUE 12)");
     }},
    {"codegen.drive_scale", nullptr, OT::number, nullptr, Range{0.0, 1e6, true, false}, nullptr, "",
     "drive on the wire = round(drive x scale), int16, the same in the controller and the plant node",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view) { o.drive_scale = v.number; },
     [](const FirmwareOptions& o) {
       return o.drive_scale > 0 ? show_num(o.drive_scale)
                                : std::string("1, or the power of ten that gives the drive range 255 steps");
     }},
    {"codegen.sensor",
     nullptr,
     OT::choice,
     nullptr,
     {},
     "encoder, analog",
     "",
     "plant node: the plant's output y = sensor_offset + sensor_scale x (the encoder's rev/s, pulses / (lines x T), "
     "or the volts at `analog_pin`: UNO 10-bit ADC of 5 V, DUE 12-bit of 3.3 V)",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view what) {
       if (v.text == "encoder")
         o.sensor = Sensor::encoder;
       else if (v.text == "analog")
         o.sensor = Sensor::analog;
       else
         throw InputError(fmt::format("{} must be one of encoder, analog, got '{}'", what, echo(v.text)));
     },
     [](const FirmwareOptions& o) { return std::string(o.sensor == Sensor::analog ? "analog" : "encoder"); }},
    {"codegen.analog_pin", nullptr, OT::integer, nullptr, Range::closed(0, 11), nullptr, "",
     "plant node, sensor = analog: the input A<n> (UNO A0..A5, DUE A0..A11)",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view) { o.analog_pin = static_cast<int>(v.integer); },
     [](const FirmwareOptions& o) { return show_num(o.analog_pin); }},
    {"codegen.sensor_scale", nullptr, OT::number, nullptr, Range::any(), nullptr, "",
     "plant node: the plant's output per rev/s (encoder) or per volt (analog), nonzero",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view) { o.sensor_scale = v.number; },
     [](const FirmwareOptions& o) { return show_num(o.sensor_scale); }},
    {"codegen.sensor_offset", nullptr, OT::number, nullptr, Range::any(), nullptr, "",
     "plant node: the plant's output at 0 rev/s or 0 V",
     [](FirmwareOptions& o, const OptionValue& v, std::string_view) { o.sensor_offset = v.number; },
     [](const FirmwareOptions& o) { return show_num(o.sensor_offset); }},
};
}  // namespace

std::span<const OptionRow<FirmwareOptions>> codegen_option_table() { return kRows; }

FirmwareOptions options_from_config(const Config& cfg, FirmwareOptions base) {
  const auto table = codegen_option_table();  // the keys, their types and ranges
  cfg.require_known_keys("codegen", option_keys(table, "codegen"));
  read_options(cfg, table, base);
  if (!(base.ident_low < base.ident_high))
    cfg.fail(
        cfg.has("codegen.ident_high") ? "codegen.ident_high" : "codegen.ident_low",
        fmt::format("codegen.ident_low ({}) must be below codegen.ident_high ({})", base.ident_low, base.ident_high));
  return base;
}

std::uint32_t link_timeout_ms(const design::Design& d, const FirmwareOptions& opt) {
  const double T = d.system.T;
  const bool given = opt.link_timeout > 0;
  const double s = given ? opt.link_timeout : d.predictor.tm_max + 3.0 * T;
  const double ms = std::ceil(s * 1000.0 - 1e-6);
  if (!std::isfinite(s) || ms < std::ceil(2000.0 * T - 1e-6) || ms > 60000.0)
    throw InputError(fmt::format(
        "{} = {} s must lie in [2 T, 60 s] = [{}, 60] s (shorter trips the fail-safe in normal operation){}",
        given ? "codegen.link_timeout" : "the default link timeout tm_max + 3 T", s, 2 * T,
        given ? "" : "; set [codegen] link_timeout"));
  return static_cast<std::uint32_t>(ms);
}

namespace {
/// The system file's path as one shell word inside a C comment: as it is when it needs no quoting, else in single
/// quotes (a ' as '\\'', a "*/" as "*''/" so that it cannot end the comment). A control character (a newline would
/// end the sketch's // comment) is refused.
std::string shell_word(const std::string& path) {
  const bool plain = !path.empty() && std::all_of(path.begin(), path.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) ||
           std::string_view("_./+:@%,=-").find(c) != std::string_view::npos;
  });
  if (plain) return path;
  if (std::any_of(path.begin(), path.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; }))
    throw InputError(
        fmt::format("the system file's path '{}' holds a control character: it cannot be written into the "
                    "generated files' regenerate line; rename the file",
                    echo(path)));
  std::string q = replace_all(path, "'", "'\\''");
  q = replace_all(q, "*/", "*''/");
  return "'" + q + "'";
}

/// The command that writes the same files again (wncs_config.h and the sketch say it): the system file (a file, not
/// the built-in system), the target, the node, the controller's predictor and series, the sketch name.
std::string regenerate_command(const design::Design& d, const FirmwareOptions& opt, const std::string& name) {
  std::string c = fmt::format("wncs codegen --target {} --node {}", target_info(opt.target).name, node_name(opt.node));
  if (d.origin.source != Config::builtin_default().source()) c += " --config " + shell_word(d.origin.source);
  if (opt.node == Node::controller) {
    c += fmt::format(" --predictor {}", design::predictor_name(d.predictor.kind));
    if (d.predictor.kind != design::PredictorKind::dsp) c += fmt::format(" --series {}", d.predictor.series_name);
  }
  if (!opt.name.empty()) c += fmt::format(" --name {}", name);
  return c;
}
}  // namespace

double safe_drive(const System& sys, const FirmwareOptions& opt) {
  return std::isnan(opt.safe_drive) ? std::clamp(0.0, sys.pi.drive_min, sys.pi.drive_max) : opt.safe_drive;
}

PlantIo plant_io(const design::Design& d, const FirmwareOptions& opt) {
  const bool uno = opt.target == Target::uno;
  const double lo = d.system.pi.drive_min, hi = d.system.pi.drive_max, range = hi - lo;
  PlantIo io;
  if (opt.actuator == Actuator::dac) {
    if (uno) throw InputError("codegen.actuator = \"dac\": the Arduino UNO has no DAC (use pwm, or --target due)");
    if (opt.pwm_bits != 0) throw InputError("codegen.pwm_bits is for actuator = \"pwm\" (the DUE's DAC has 12 bits)");
    io.bits = 12;
  } else if (uno) {
    if (opt.pwm_bits != 0 && opt.pwm_bits != 8)
      throw InputError(fmt::format("codegen.pwm_bits = {}: the UNO's PWM (Timer2) has 8 bits", opt.pwm_bits));
    io.bits = 8;
  } else {
    io.bits = opt.pwm_bits != 0 ? opt.pwm_bits : 12;
  }
  io.full = (1L << io.bits) - 1;
  // The wire's drive: fine enough for 255 steps over the range by default, and within int16.
  const double amax = std::max(std::fabs(lo), std::fabs(hi));
  if (opt.drive_scale > 0) {
    io.drive_scale = opt.drive_scale;
  } else {
    io.drive_scale = 1.0;
    while (range * io.drive_scale < 255.0 - 1e-9 && amax * io.drive_scale * 10.0 <= 32767.0) io.drive_scale *= 10.0;
  }
  if (!(amax * io.drive_scale <= 32767.0))
    throw InputError(fmt::format(
        "the drive range [{}, {}] x drive_scale {} does not fit the drive frame's int16 [-32767, 32767]: set [codegen] "
        "drive_scale to {:.6g} or less{}",
        lo, hi, io.drive_scale, 32767.0 / amax, d.origin.at("controller.drive_max")));
  io.duty_gain = static_cast<double>(io.full) / (io.drive_scale * range);
  io.duty_offset = -lo * static_cast<double>(io.full) / range;
  io.safe_drive = safe_drive(d.system, opt);
  if (!(io.safe_drive >= lo && io.safe_drive <= hi))
    throw InputError(
        fmt::format("codegen.safe_drive = {} must lie in the drive range [drive_min, drive_max] = [{}, {}]",
                    io.safe_drive, lo, hi));
  io.safe_duty = std::lround((io.safe_drive - lo) / range * static_cast<double>(io.full));
  io.volts_full = uno ? 5.0 : 3.3;
  io.adc_levels = uno ? 1024 : 4096;
  if (!std::isfinite(opt.sensor_scale) || opt.sensor_scale == 0)
    throw InputError(fmt::format("codegen.sensor_scale must be finite and nonzero, got {}", opt.sensor_scale));
  if (!std::isfinite(opt.sensor_offset))
    throw InputError(fmt::format("codegen.sensor_offset must be finite, got {}", opt.sensor_offset));
  if (opt.sensor == Sensor::analog && opt.node == Node::plant && opt.analog_pin > (uno ? 5 : 11))
    throw InputError(fmt::format("codegen.analog_pin = {}: the {} has A0..A{}", opt.analog_pin,
                                 target_info(opt.target).board, uno ? 5 : 11));
  io.sensor_gain = opt.sensor == Sensor::analog
                       ? opt.sensor_scale * io.volts_full / static_cast<double>(io.adc_levels) * opt.speed_scale
                       : opt.sensor_scale * opt.speed_scale / (opt.encoder_lines * d.system.T);
  io.sensor_offset_wire = opt.sensor_offset * opt.speed_scale;
  return io;
}

Firmware generate(const design::Design& d, const FirmwareOptions& opt) {
  const TargetInfo& ti = target_info(opt.target);
  Firmware fw;
  fw.target = opt.target;
  fw.node = opt.node;
  fw.name = opt.name.empty() ? fmt::format("wncs_{}", node_name(opt.node)) : opt.name;
  if (!valid_name(fw.name))
    throw InputError(
        fmt::format("--name must match [A-Za-z_][A-Za-z0-9_]* (at most 63 characters), got '{}'", echo(fw.name)));
  if (!std::isfinite(opt.speed_scale) || opt.speed_scale <= 0 || opt.speed_scale > 1e4)
    throw InputError(fmt::format("speed_scale must be in (0, 1e4], got {}", opt.speed_scale));
  if (std::find(kBauds.begin(), kBauds.end(), opt.baud) == kBauds.end())
    throw InputError(fmt::format("baud must be one of 9600, 19200, 38400, 57600, 115200, got {}", opt.baud));
  if (opt.encoder_lines < 1 || opt.encoder_lines > 1000)
    throw InputError(fmt::format("encoder_lines must be in [1, 1000], got {}", opt.encoder_lines));
  if (opt.relay_seed == 0) throw InputError("relay_seed must be nonzero (xorshift32 has no zero state)");

  const System& sys = d.system;
  double t_ms = sys.T * 1000.0;
  if (std::fabs(t_ms - std::round(t_ms)) > 1e-9 * std::max(1.0, t_ms) || std::round(t_ms) < 1 || t_ms > 60000)
    throw InputError(
        fmt::format("sampling.T must be a whole number of milliseconds in [0.001, 60] s for the boards' "
                    "1 ms clock, got {}{}",
                    sys.T, d.origin.at("sampling.T")));
  design::validate_binary32(d);  // the same float check simulate runs (the boards compute in float)

  std::string source = std::filesystem::path(d.origin.source).filename().string();
  const std::string command = regenerate_command(d, opt, fw.name);

  // The relay emulates the network of [sim] delay: each direction's delay t1, t2 uniform on [rtt_min/2, rtt_max/2].
  double d_lo = 0, d_hi = 0;
  const design::NetworkOptions& net = d.network;
  switch (net.model) {
    case design::DelayModel::constant: d_lo = d_hi = net.rtt_min / 2; break;
    case design::DelayModel::uniform:
      d_lo = net.rtt_min / 2;
      d_hi = net.rtt_max / 2;
      break;
    default:
      if (opt.node == Node::relay)
        throw InputError(fmt::format("the relay node emulates constant or uniform delays; [sim] delay is '{}'{}",
                                     design::describe(net), d.origin.at("sim.delay")));
  }
  // The plant node's identification run: whole periods, levels as PWM counts (lib/runtime ident.h).
  const bool ident = opt.node == Node::plant && opt.ident != Ident::off;
  if (ident) {
    if (!(opt.ident_low >= sys.pi.drive_min && opt.ident_high <= sys.pi.drive_max && opt.ident_low < opt.ident_high) ||
        opt.ident_low != std::round(opt.ident_low) || opt.ident_high != std::round(opt.ident_high))
      throw InputError(
          fmt::format("codegen.ident_low and codegen.ident_high must be whole drive levels with drive_min <= low < "
                      "high <= drive_max = [{}, {}], got {} and {}",
                      sys.pi.drive_min, sys.pi.drive_max, opt.ident_low, opt.ident_high));
    const double hold = opt.ident_hold / sys.T, n = opt.ident_duration / sys.T;
    if (!(std::fabs(hold - std::round(hold)) <= 1e-6 * hold && std::round(hold) >= 1 && hold <= 65535))
      throw InputError(
          fmt::format("ident_hold must be a whole number of sampling periods T = {} s (1 to 65535), "
                      "got {} s",
                      sys.T, opt.ident_hold));
    if (!(std::fabs(n - std::round(n)) <= 1e-6 * n && std::round(n) >= 2 && n <= 65535))
      throw InputError(
          fmt::format("ident_duration must be a whole number of sampling periods T = {} s (2 to 65535 "
                      "of them), got {} s",
                      sys.T, opt.ident_duration));
    fw.ident_samples = std::lround(n);
    fw.ident_hold_periods = static_cast<int>(std::lround(hold));
    if (opt.ident == Ident::step && fw.ident_hold_periods >= fw.ident_samples)
      throw InputError(
          fmt::format("ident = step: ident_hold ({} s, before the step) must be shorter than "
                      "ident_duration ({} s)",
                      opt.ident_hold, opt.ident_duration));
    if (opt.ident == Ident::prbs)
      fw.ident_prbs_order = wncs_ident_prbs_order(static_cast<std::uint16_t>(fw.ident_samples),
                                                  static_cast<std::uint16_t>(fw.ident_hold_periods));
  }
  // The link budget: what the node transmits per period T must fit in T at the baud rate (10 bits per byte, 8N1),
  // else its UART queue grows without bound. Controller: a drive frame per feedback (one per period), with log 4
  // log frames more (tick, t_m, recv, send); plant: a speed frame (ident: a sample frame); relay: both directions.
  {
    const int frames = opt.node == Node::controller ? (opt.log ? 5 : 1) : opt.node == Node::plant ? 1 : 2;
    const double bits = frames * 9.0 * 10.0, need = bits / sys.T;
    if (need > static_cast<double>(opt.baud)) {
      const bool log = opt.log && opt.node == Node::controller;
      const auto fast =
          std::find_if(kBauds.begin(), kBauds.end(), [&](long b) { return static_cast<double>(b) >= need; });
      const std::string fix =
          fast != kBauds.end() ? fmt::format("set [codegen] baud to {} or more{}", *fast, log ? ", or log = false" : "")
                               : std::string(log ? "no HC-05 rate is fast enough: log = false, or a longer sampling.T"
                                                 : "no HC-05 rate is fast enough: use a longer sampling.T");
      throw InputError(fmt::format(
          "the {} node sends {} frame{} per period ({} bits{}) and at {} baud that takes {:.3g} ms, longer than T = {} "
          "ms: {}",
          node_name(opt.node), frames, frames > 1 ? "s" : "", bits, log ? ", with log" : "", opt.baud,
          bits / static_cast<double>(opt.baud) * 1000.0, t_ms, fix));
    }
  }
  const std::uint32_t timeout_ms = link_timeout_ms(d, opt);
  const PlantIo io = plant_io(d, opt);
  fw.relay_delay_min_ms = static_cast<std::uint32_t>(std::lround(d_lo * 1000.0));
  fw.relay_delay_max_ms = static_cast<std::uint32_t>(std::lround(d_hi * 1000.0));

  std::string h = fmt::format(
      "/* wncs_config.h: the {} node for the {} ({}), generated by wncs codegen {} from {}.\n"
      " * Do not edit: regenerate with `{}`. */\n"
      "#ifndef WNCS_CONFIG_H\n#define WNCS_CONFIG_H\n\n",
      node_name(opt.node), ti.board, ti.mcu, WNCS_VERSION, source, command);
  h += fmt::format("#define WNCS_TARGET_UNO {}\n#define WNCS_TARGET_DUE {}\n", opt.target == Target::uno ? 1 : 0,
                   opt.target == Target::due ? 1 : 0);
  h += fmt::format("#define WNCS_NODE_CONTROLLER {}\n#define WNCS_NODE_PLANT {}\n#define WNCS_NODE_RELAY {}\n\n",
                   opt.node == Node::controller ? 1 : 0, opt.node == Node::plant ? 1 : 0,
                   opt.node == Node::relay ? 1 : 0);
  h += fmt::format("#define WNCS_BAUD {}UL          /* HC-05 UART, 8N1 (docs/protocol.md) */\n", opt.baud);
  h += fmt::format("#define WNCS_T_MS {}u            /* sampling period T = {} s ([sampling] T) */\n",
                   std::lround(t_ms), sys.T);
  h += fmt::format("#define WNCS_PWM_PIN {}          /* PWM output (L293D enable on the plant node) */\n", ti.pwm_pin);
  h += fmt::format("#define WNCS_ENCODER_PIN {}       /* HC-020K output, external interrupt */\n", ti.encoder_pin);
  h += fmt::format("#define WNCS_ENCODER_LINES {}u   /* encoder slots per revolution */\n", opt.encoder_lines);
  h += fmt::format("#define WNCS_SPEED_SCALE {}  /* speed on the wire = round(speed * scale), int16 */\n",
                   float_lit(static_cast<float>(opt.speed_scale)));
  h += fmt::format(
      "#define WNCS_SPEED_INV_SCALE {}  /* 1 / WNCS_SPEED_SCALE: the controller multiplies (a division costs ~500 AVR "
      "cycles) */\n",
      float_lit(static_cast<float>(1.0 / opt.speed_scale)));
  h += fmt::format(
      "#define WNCS_LINK_TIMEOUT_MS {}u /* [codegen] link_timeout{}: no valid frame for this long -> fail-safe "
      "(docs/protocol.md) */\n",
      timeout_ms,
      opt.link_timeout > 0 ? std::string()
                           : fmt::format(" (default tm_max + 3 T = {} + 3 x {} s)", d.predictor.tm_max, sys.T));
  h += fmt::format(
      "#define WNCS_SAFE_DRIVE {} /* [codegen] safe_drive {}{}: the plant's drive while the link is lost, on the wire "
      "*/\n",
      std::lround(io.safe_drive * io.drive_scale), io.safe_drive, std::isnan(opt.safe_drive) ? " (default)" : "");
  h += fmt::format("#define WNCS_SAFE_DUTY {}u /* its actuator count */\n", io.safe_duty);
  h += fmt::format(
      "/* The drive: [controller] drive_min .. drive_max = [{}, {}] is the actuator's 0 .. {} ({} bits{}); on the wire "
      "round(drive x {}) ([codegen] drive_scale{}) */\n",
      sys.pi.drive_min, sys.pi.drive_max, io.full, io.bits,
      opt.actuator == Actuator::dac ? ", DAC0" : fmt::format(", PWM on pin {}", ti.pwm_pin), io.drive_scale,
      opt.drive_scale > 0 ? "" : ", default");
  h += fmt::format("#define WNCS_DRIVE_SCALE {}\n#define WNCS_DRIVE_SCALED {}\n",
                   float_lit(static_cast<float>(io.drive_scale)), io.drive_scale != 1.0 ? 1 : 0);
  h += fmt::format("#define WNCS_ACTUATOR_DAC {}\n#define WNCS_ACTUATOR_BITS {}\n#define WNCS_ACTUATOR_FULL {}u\n",
                   opt.actuator == Actuator::dac ? 1 : 0, io.bits, io.full);
  h += fmt::format(
      "#define WNCS_DUTY_GAIN {} /* actuator count = clamp(round(wire x gain + offset), 0, full) */\n"
      "#define WNCS_DUTY_OFFSET {}\n",
      float_lit(static_cast<float>(io.duty_gain)),
      io.duty_offset == 0 ? std::string("0.0f") : float_lit(static_cast<float>(io.duty_offset)));
  if (opt.node == Node::plant) {
    h += opt.sensor == Sensor::analog
             ? fmt::format(
                   "/* The plant's output y = {} + {} x volts at A{} ([codegen] sensor = analog, sensor_offset, "
                   "sensor_scale; {}-bit ADC of {} V); on the wire round(y x speed_scale) */\n",
                   opt.sensor_offset, opt.sensor_scale, opt.analog_pin, io.adc_levels == 1024 ? 10 : 12, io.volts_full)
             : fmt::format(
                   "/* The plant's output y = {} + {} x rev/s, rev/s = pulses / (lines x T) ([codegen] sensor = "
                   "encoder, sensor_offset, sensor_scale); on the wire round(y x speed_scale) */\n",
                   opt.sensor_offset, opt.sensor_scale);
    h += fmt::format("#define WNCS_SENSOR_ANALOG {}\n#define WNCS_ANALOG_PIN {}\n",
                     opt.sensor == Sensor::analog ? 1 : 0, opt.analog_pin);
    h += fmt::format(
        "#define WNCS_SENSOR_GAIN {} /* wire counts per {} */\n#define WNCS_SENSOR_OFFSET {}\n",
        float_lit(static_cast<float>(io.sensor_gain)), opt.sensor == Sensor::analog ? "ADC count" : "pulse",
        io.sensor_offset_wire == 0 ? std::string("0.0f") : float_lit(static_cast<float>(io.sensor_offset_wire)));
  }
  h += fmt::format("#define WNCS_WATCHDOG_MS {}u /* a main loop stalled this long resets the board */\n", kWatchdogMs);
  h += fmt::format("#define WNCS_RELAY_DELAY_MIN_MS {}u /* relay: per-frame delay, uniform ([sim] delay {}) */\n",
                   fw.relay_delay_min_ms, design::describe(net));
  h += fmt::format("#define WNCS_RELAY_DELAY_MAX_MS {}u\n", fw.relay_delay_max_ms);
  h += fmt::format(
      "#define WNCS_RELAY_LOSS_PER_65536 {}u /* relay: per-frame loss probability * 65536 ([sim] loss) */\n",
      std::lround(std::clamp(net.loss, 0.0, 1.0) * 65535.0));
  h += fmt::format("#define WNCS_RELAY_SEED {}u\n", opt.relay_seed);
  h += fmt::format(
      "#define WNCS_LOG {}  /* [codegen] log: the controller streams tick/recv/send and t_m frames (docs/protocol.md) "
      "*/\n",
      opt.log && opt.node == Node::controller ? 1 : 0);
  h += fmt::format(
      "#define WNCS_IDENT {}  /* [codegen] ident: the plant node's identification run, 0 off, 1 step, 2 prbs "
      "(docs/protocol.md) */\n",
      ident ? static_cast<int>(opt.ident) : 0);
  if (ident) {
    const long period_bits = (1L << fw.ident_prbs_order) - 1;
    h += fmt::format("/* lib/runtime wncs_ident_config: {}, {} periods of T ({} s), drive {} / {} PWM counts, {} */\n",
                     ident_name(opt.ident), fw.ident_samples, opt.ident_duration, opt.ident_low, opt.ident_high,
                     opt.ident == Ident::step
                         ? fmt::format("step after {} periods ({} s)", fw.ident_hold_periods, opt.ident_hold)
                         : fmt::format("{} periods ({} s) per bit, {}-bit LFSR (period {} bits)", fw.ident_hold_periods,
                                       opt.ident_hold, fw.ident_prbs_order, period_bits));
    h += fmt::format("#define WNCS_IDENT_SAMPLES {}u\n#define WNCS_IDENT_LOW {}\n#define WNCS_IDENT_HIGH {}\n",
                     fw.ident_samples, std::lround(opt.ident_low), std::lround(opt.ident_high));
    h += fmt::format("#define WNCS_IDENT_HOLD {}u\n#define WNCS_IDENT_ORDER {}u\n", fw.ident_hold_periods,
                     fw.ident_prbs_order);
  }
  h += "\n";
  std::string sizes;  // the controller's wncs_runtime_sizes.h
  if (opt.node == Node::controller) {
    ControllerPart cp = controller_part(d);
    h += cp.init;
    const std::string what =
        cp.kind == WNCS_PRED_DSP
            ? fmt::format(
                  "the digital Smith\n"
                  " * predictor's plant model needs {} coefficients (tau-free: 1 term) and its delay line {} entries\n"
                  " * (wncs_dsp_line_size: ceil(tm_max / T), at least the model's own history)",
                  cp.n_coeffs, cp.line)
            : fmt::format(
                  "the predictor's series '{}' needs {} filter\n"
                  " * coefficients with tau polynomials of {} terms, and no delay line (1 unused entry)",
                  cp.series, cp.n_coeffs, cp.n_pow);
    sizes = fmt::format(
        "/* Array sizes of lib/runtime for this firmware: {}\n"
        " * (the host build's defaults are 8, 8 and 512). controller.h includes this file from its own\n"
        " * folder, so every translation unit sees the same sizes.\n"
        " * Generated by wncs codegen: do not edit, regenerate. */\n"
        "#ifndef WNCS_RUNTIME_SIZES_H\n#define WNCS_RUNTIME_SIZES_H\n"
        "#define WNCS_RT_MAX_COEFFS {}\n#define WNCS_RT_MAX_TAU_POWERS {}\n#define WNCS_RT_DSP_LINE {}\n"
        "#define WNCS_RT_ONLY_PREDICTOR {} /* {}: the other predictors' code and state are left out */\n#endif\n",
        what, cp.n_coeffs, cp.n_pow, cp.line, static_cast<int>(cp.kind), cp.predictor);
    fw.series = cp.series;
    fw.predictor = cp.predictor;
    fw.check = cp.check;
  }
  h += "\n#endif\n";

  auto tpl = [&](std::string_view name) {
    std::string s(embedded(fmt::format("template/{}", name)));
    s = replace_all(s, "@NAME@", fw.name);
    s = replace_all(s, "@NODE@", node_name(opt.node));
    s = replace_all(s, "@BOARD@", ti.board);
    s = replace_all(s, "@TARGET@", ti.name);
    s = replace_all(s, "@COMMAND@", command);
    s = replace_all(s, "@BAUD@", std::to_string(opt.baud));
    s = replace_all(s, "@PWM_PIN@", std::to_string(ti.pwm_pin));
    s = replace_all(s, "@ENC_PIN@", std::to_string(ti.encoder_pin));
    return s;
  };
  fw.files.push_back({fw.name + ".ino", tpl("sketch.ino")});
  // What the generated Makefiles build (`codegen --check` ignores the same files, files.cpp is_build_output).
  fw.files.push_back({".gitignore",
                      "# Build outputs of the generated Makefiles; `wncs codegen --check` ignores them too.\n"
                      "/build-*/\n/plain/*.elf\n/plain/*.hex\n/plain/*.bin\n/plain/*.o\n/plain/*.map\n"});
  fw.files.push_back({"wncs_config.h", h});
  fw.files.push_back({"wncs_board.h", tpl("wncs_board.h")});
  fw.files.push_back({"wncs_node.h", tpl("wncs_node.h")});
  fw.files.push_back({"wncs_node.c", tpl(fmt::format("node_{}.c", node_name(opt.node)))});
  fw.files.push_back({"wncs_protocol.h", tpl("wncs_protocol.h")});
  fw.files.push_back({"wncs_protocol.c", tpl("wncs_protocol.c")});
  // lib/runtime, byte for byte: src/runtime/<file>.c and src/runtime/wncs/runtime/<file>.h; the controller's
  // files (controller, estimator) to the controller, ident.c/.h to a plant node with an identification run.
  if (opt.node == Node::controller || ident) {
    for (const auto& e : kEmbedded) {
      std::string_view p = e.path;
      const bool is_ident = p.find("/ident.") != std::string_view::npos;
      if (is_ident != ident) continue;
      if (p.rfind("runtime/src/", 0) == 0)
        fw.files.push_back({fmt::format("src/runtime/{}", p.substr(12)), std::string(e.content)});
      else if (p.rfind("runtime/include/", 0) == 0)
        fw.files.push_back({fmt::format("src/runtime/{}", p.substr(16)), std::string(e.content)});
    }
  }
  if (opt.node == Node::controller) fw.files.push_back({"src/runtime/wncs/runtime/wncs_runtime_sizes.h", sizes});
  // What the Arduino users' tools need: arduino-mk (Makefile, compiles src/runtime too) and arduino-cli (sketch.yaml).
  fw.files.push_back({"Makefile", tpl(fmt::format("arduino/Makefile.{}", ti.name))});
  fw.files.push_back({"sketch.yaml", tpl(fmt::format("arduino/sketch.yaml.{}", ti.name))});
  fw.files.push_back({"plain/main.c", tpl("plain/main.c")});
  fw.files.push_back({"plain/Makefile", tpl(fmt::format("plain/Makefile.{}", ti.name))});
  fw.files.push_back(
      {fmt::format("plain/wncs_board_{}.c", ti.name), tpl(fmt::format("plain/wncs_board_{}.c", ti.name))});
  if (opt.target == Target::due) {
    fw.files.push_back({"plain/startup_due.c", tpl("plain/startup_due.c")});
    fw.files.push_back({"plain/sam3x8e.ld", tpl("plain/sam3x8e.ld")});
  }
  std::sort(fw.files.begin(), fw.files.end(), [](const File& a, const File& b) { return a.path < b.path; });
  return fw;
}

}  // namespace wncs::codegen
