#pragma once
/// @file codegen.hpp
/// Firmware for the testbed of Fig. 6 (paper section 2): the controller node AB1 (delay estimator of
/// section 3, adaptive Smith predictor of eqs. (9)-(12), PI of eq. (3) / Algorithm 1), the plant node
/// AB2 (encoder pulse counting, speed every T, PWM out) and the relay node AB3 (random delay), for the
/// Arduino UNO (ATmega328P) and the Arduino DUE (SAM3X8E). The control law is lib/runtime, copied
/// byte for byte; the generated wncs_config.h holds the gains, T, limits, estimator settings and the
/// predictor's coefficient polynomials in tau. Serial protocol: docs/protocol.md. Generation is a pure
/// function of (system file, options): same input, same bytes.
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "wncs/core/config.hpp"
#include "wncs/core/options.hpp"
#include "wncs/core/system.hpp"
#include "wncs/design/design.hpp"
#include "wncs/runtime/adaptor.hpp"

namespace wncs::codegen {

/// The boards (a table of data, see target_info()).
enum class Target { uno, due };
/// The three nodes of Fig. 6.
enum class Node { controller, plant, relay };
/// The plant node's identification drive ([codegen] ident; the values of lib/runtime's wncs_ident_kind).
enum class Ident { off = 0, step = 1, prbs = 2 };
/// "off" | "step" | "prbs".
std::string_view ident_name(Ident i);
/// The plant node's actuator ([codegen] actuator) and sensor ([codegen] sensor).
enum class Actuator { pwm, dac };
enum class Sensor { encoder, analog };

/// What the generator needs to know about a board.
struct TargetInfo {
  Target id;
  std::string_view name;      ///< "uno", "due"
  std::string_view board;     ///< "Arduino UNO", "Arduino DUE"
  std::string_view mcu;       ///< "ATmega328P", "SAM3X8E"
  std::string_view compiler;  ///< "avr-gcc", "arm-none-eabi-gcc"
  int pwm_pin;                ///< Arduino pin of the PWM output
  int encoder_pin;            ///< Arduino pin of the encoder input (an external interrupt)
};
const TargetInfo& target_info(Target t);
/// "uno" | "due"; throws InputError naming `what` and listing the targets.
Target target_by_name(std::string_view name, std::string_view what = "--target");
/// "controller" | "plant" | "relay"; throws InputError naming `what`.
Node node_by_name(std::string_view name, std::string_view what = "--node");
std::string_view node_name(Node n);

/// Options of one generation. The controller's design (predictor, series, t_m clamps, network delay
/// range for the relay) is the design::Design `wncs simulate` runs (built by the CLI from [sim]; a
/// [codegen] series / --series is applied to it there); the board settings below come from [codegen]
/// (same names) or the CLI.
struct FirmwareOptions {
  Target target = Target::uno;
  Node node = Node::controller;
  std::string series;            ///< [codegen] series: the caller applies it to the design; empty: [sim] series
  std::string name;              ///< sketch folder/file name; empty: "wncs_<node>"; [A-Za-z_][A-Za-z0-9_]*
  long baud = 115200;            ///< HC-05 UART baud: 9600, 19200, 38400, 57600 or 115200
  int encoder_lines = 20;        ///< HC-020K slots per revolution, in [1, 1000]
  double speed_scale = 100.0;    ///< speed on the wire = round(speed * scale), int16; in (0, 1e4]
  std::uint32_t relay_seed = 1;  ///< relay's xorshift32 seed, nonzero
  bool log = false;              ///< [codegen] log: the controller streams its event log (docs/protocol.md)
  /// [codegen] ident: the plant node runs an identification drive (lib/runtime ident.h) instead of applying
  /// drive frames, and streams (time, drive, speed) frames for `wncs capture --out` / `wncs sysid fit`.
  Ident ident = Ident::off;
  double ident_low = 50.0;       ///< [codegen] ident_low: drive level [PWM counts], in [0, 255), < ident_high
  double ident_high = 200.0;     ///< [codegen] ident_high: drive level [PWM counts], in (0, 255]
  double ident_hold = 0.1;       ///< [codegen] ident_hold [s]: step: time at low first; PRBS: time per bit
  double ident_duration = 10.0;  ///< [codegen] ident_duration [s]: the run, at most 65535 periods T
  /// [codegen] link_timeout [s]: a node that hears no valid frame for this long enters its fail-safe state (the
  /// plant applies safe_drive, the controller freezes its estimator); 0: the default tm_max + 3 T of the design
  /// (link_timeout_ms). Whole ms, rounded up; at least 2 T, at most 60 s.
  double link_timeout = 0.0;
  /// [codegen] safe_drive: the plant's drive in the fail-safe state, in the drive's units ([controller] drive_min ..
  /// drive_max); NaN (the default): the drive in [drive_min, drive_max] closest to 0.
  double safe_drive = std::numeric_limits<double>::quiet_NaN();
  /// [codegen] actuator: the plant node's output, the board's PWM or (DUE) its DAC0 (12 bits).
  Actuator actuator = Actuator::pwm;
  /// [codegen] pwm_bits: the PWM's resolution; 0 (the default): the board's finest (UNO 8, DUE 12). UNO: 8 only.
  int pwm_bits = 0;
  /// [codegen] drive_scale: drive on the wire = round(drive x scale), int16; 0 (the default): 1 when the drive range
  /// spans at least 255 (the paper's PWM counts), else the smallest power of ten that makes it span 255 steps.
  double drive_scale = 0.0;
  /// [codegen] sensor: what the plant node measures, encoder pulses (y = offset + scale x rev/s) or an analog input
  /// (y = offset + scale x volts at the pin).
  Sensor sensor = Sensor::encoder;
  int analog_pin = 0;          ///< [codegen] analog_pin: the analog input A<n> (UNO A0..A5, DUE A0..A11)
  double sensor_scale = 1.0;   ///< [codegen] sensor_scale: plant output per rev/s (encoder) or per volt (analog)
  double sensor_offset = 0.0;  ///< [codegen] sensor_offset: plant output at 0 rev/s or 0 V
};

/// How the plant node drives its actuator and reads its sensor, derived from the design and the options (the
/// numbers wncs_config.h holds). duty = clamp(round(wire x duty_gain + duty_offset), 0, full) maps [drive_min,
/// drive_max] onto [0, full]; y_wire = round(reading x sensor_gain + sensor_offset_wire) is the plant's output
/// x speed_scale on the wire.
struct PlantIo {
  int bits = 8;                     ///< actuator resolution
  long full = 255;                  ///< the actuator's full-scale count, 2^bits - 1
  double drive_scale = 1.0;         ///< drive on the wire = round(drive x drive_scale)
  double duty_gain = 1.0;           ///< duty per wire count
  double duty_offset = 0.0;         ///< duty at wire count 0
  double safe_drive = 0.0;          ///< in the drive's units
  long safe_duty = 0;               ///< its duty
  double volts_full = 5.0;          ///< analog: the ADC's reference [V] (UNO 5 V, DUE 3.3 V)
  long adc_levels = 1024;           ///< analog: 2^bits of the ADC (UNO 10 bits, DUE 12 bits)
  double sensor_gain = 250.0;       ///< wire counts per encoder pulse in a period, or per ADC count
  double sensor_offset_wire = 0.0;  ///< wire counts at zero pulses / ADC count 0
};
/// The plant's drive in the fail-safe state, in the drive's units: opt.safe_drive, or when it is NaN (not given)
/// the drive in [drive_min, drive_max] closest to 0 (what the firmware and `wncs simulate --outage` apply).
double safe_drive(const System& sys, const FirmwareOptions& opt);
/// Throws InputError for a combination the board cannot do (a DAC or more than 8 PWM bits on the UNO, an
/// analog pin the board lacks, a safe drive outside the drive range, a drive range that does not fit int16).
PlantIo plant_io(const design::Design& d, const FirmwareOptions& opt);

/// The fail-safe timeout the firmware uses [ms]: opt.link_timeout, or tm_max + 3 T of the design when it is 0,
/// rounded up to whole ms. Throws InputError when it is below 2 T or above 60 s.
std::uint32_t link_timeout_ms(const design::Design& d, const FirmwareOptions& opt);
/// The watchdog's timeout of every generated node [ms] (UNO: WDTO_250MS; DUE: 64 ticks of 256 Hz).
inline constexpr std::uint32_t kWatchdogMs = 250;

/// The [codegen] settings as one option table (lib/core options.hpp: key, flag, type, range, help, docs text):
/// it drives options_from_config, codegen's --series and --name, and docs/codegen.md's key table.
std::span<const OptionRow<FirmwareOptions>> codegen_option_table();

/// Read [codegen] (the keys of codegen_option_table: baud, encoder_lines, speed_scale, relay_seed, series, name,
/// log, ident, ident_low, ident_high, ident_hold, ident_duration, link_timeout, safe_drive) over `base`. Throws
/// InputError naming the key for an unknown key or a value out of range.
FirmwareOptions options_from_config(const Config& cfg, FirmwareOptions base = {});

/// One generated file; path relative to the sketch folder, '/'-separated.
struct File {
  std::string path;
  std::string content;
};

/// Evidence that the float table in wncs_config.h reproduces the exact predictor (runtime adaptor).
using CoefficientCheck = runtime::TableCheck;

/// A generated sketch folder, not yet written.
struct Firmware {
  std::string name;  ///< folder name; the sketch is <name>/<name>.ino
  Target target = Target::uno;
  Node node = Node::controller;
  std::vector<File> files;                                       ///< sorted by path
  std::string series;                                            ///< controller: the series used; else empty
  std::string predictor;                                         ///< controller: "asp" | "csp" | "none"
  CoefficientCheck check;                                        ///< controller only
  std::uint32_t relay_delay_min_ms = 0, relay_delay_max_ms = 0;  ///< relay only
  long ident_samples = 0;                                        ///< plant with ident: periods in the run
  int ident_hold_periods = 0;                                    ///< plant with ident: periods per step / bit
  int ident_prbs_order = 0;                                      ///< plant with ident = prbs: LFSR length
};

/// Generate the sketch (DIR/NAME/NAME.ino, wncs_*.c/h, wncs_config.h, src/runtime/..., plain/...).
/// Throws InputError for a bad system file or option, a predictor table that does not fit the runtime
/// (8 x 8), coefficients outside float range on the t_m grid, or a drive range outside int16.
Firmware generate(const design::Design& d, const FirmwareOptions& opt);

/// A board template embedded in the library (templates/NAME, e.g. "qemu/startup.c"), for the firmware
/// builds of lib/firmware. Throws std::logic_error for a name that is not embedded.
std::string_view template_file(std::string_view name);

/// Write `fw` to out_dir/<name> atomically: everything goes to a temporary sibling folder that is
/// renamed into place only when complete. An existing out_dir/<name> is refused (InputError) unless
/// `force`, in which case it is replaced as a whole. out_dir is created if missing. Returns the path.
std::string write_firmware(const Firmware& fw, const std::string& out_dir, bool force);

/// One difference between a folder on disk and what would be generated.
struct Difference {
  std::string path;  ///< relative to the sketch folder
  std::string what;  ///< "missing", "differs", "unexpected"
};
/// Compare `dir` (the sketch folder itself, or a folder containing <name>/) with `fw`.
/// Empty when identical. Throws InputError if dir does not exist.
std::vector<Difference> check_firmware(const Firmware& fw, const std::string& dir);

}  // namespace wncs::codegen
