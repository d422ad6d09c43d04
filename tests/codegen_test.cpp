// lib/codegen: the generated sketch (determinism, the runtime copied byte for byte, the config header's
// coefficient table against an independent derivation), the frame protocol (CRC-8 check value, every
// single-bit error caught, resynchronisation, sequence filters), atomic writing and --check.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../lib/codegen/templates/wncs_protocol.h"
#include "test_support.hpp"
#include "wncs/approx/series.hpp"
#include "wncs/codegen/codegen.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/system.hpp"
#include "wncs/discretize/predictor.hpp"
#include "wncs/sim/loop.hpp"

using namespace wncs;
using namespace wncs::codegen;
namespace fs = std::filesystem;

namespace {

// The design `wncs codegen` builds from a system file: its [sim] settings, the series of `o` applied.
Firmware generate(const Config& cfg, const FirmwareOptions& o) {
  const System sys = system_from_config(cfg);
  sim::SimOptions s = sim::design_settings(cfg, sys);
  if (!o.series.empty()) s.series = o.series;
  return codegen::generate(sim::make_design(sys, s, sim::design_source(cfg)), o);
}

const File* find(const Firmware& fw, const std::string& path) {
  for (const auto& f : fw.files)
    if (f.path == path) return &f;
  return nullptr;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// The rows of `.num = { {..}, .. }` or `.den` in wncs_config.h, parsed back with strtof.
std::vector<std::vector<float>> table_rows(const std::string& header, const std::string& field) {
  std::vector<std::vector<float>> rows;
  auto start = header.find("." + field + " = {");
  if (start == std::string::npos) return rows;
  auto end = header.find("      },", start);
  std::string block = header.substr(start, end - start);
  // rows look like "        { 1.0f, 49.0f, 954.0f }, \"; the block's first "{" opens the table itself
  std::size_t pos = block.find('{') + 1;
  while ((pos = block.find("{ ", pos)) != std::string::npos) {
    std::size_t close = block.find(" }", pos);
    std::vector<float> row;
    std::string cells = block.substr(pos + 2, close - pos - 2);
    pos = close;
    std::istringstream ss(cells);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::strtof(cell.c_str(), nullptr));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST(Codegen_Generate, IsDeterministicAndHasTheSketchLayout) {
  Config cfg = Config::builtin_default();
  for (Target t : {Target::uno, Target::due})
    for (Node n : {Node::controller, Node::plant, Node::relay}) {
      FirmwareOptions o;
      o.target = t;
      o.node = n;
      Firmware a = generate(cfg, o), b = generate(cfg, o);
      ASSERT_EQ(a.files.size(), b.files.size());
      for (std::size_t i = 0; i < a.files.size(); ++i) {
        EXPECT_EQ(a.files[i].path, b.files[i].path);
        EXPECT_EQ(a.files[i].content, b.files[i].content) << a.files[i].path;
      }
      std::string name = "wncs_" + std::string(node_name(n));
      EXPECT_EQ(a.name, name);
      EXPECT_NE(find(a, name + ".ino"), nullptr);
      EXPECT_NE(find(a, "wncs_config.h"), nullptr);
      EXPECT_NE(find(a, "plain/main.c"), nullptr);
      EXPECT_NE(find(a, "plain/Makefile"), nullptr);
      EXPECT_EQ(find(a, "src/runtime/controller.c") != nullptr, n == Node::controller);
      EXPECT_TRUE(
          std::is_sorted(a.files.begin(), a.files.end(), [](const File& x, const File& y) { return x.path < y.path; }));
      // The node's macros select exactly one node and one target.
      const std::string& h = find(a, "wncs_config.h")->content;
      EXPECT_NE(h.find(std::string("#define WNCS_NODE_") + (n == Node::controller ? "CONTROLLER 1"
                                                            : n == Node::plant    ? "PLANT 1"
                                                                                  : "RELAY 1")),
                std::string::npos);
      EXPECT_NE(h.find(std::string("#define WNCS_TARGET_") + (t == Target::uno ? "UNO 1" : "DUE 1")),
                std::string::npos);
    }
}

TEST(Codegen_Generate, CopiesTheRuntimeByteForByte) {
  // The controller gets every runtime file but the plant node's ident.c/.h; a plant node with [codegen] ident
  // gets exactly those.
  Firmware fw = generate(Config::builtin_default(), {});
  FirmwareOptions po;
  po.node = Node::plant;
  po.ident = Ident::prbs;
  Firmware plant = generate(Config::builtin_default(), po);
  fs::path rt = fs::path(WNCS_SOURCE_DIR) / "lib/runtime";
  int copied = 0, ident = 0;
  for (const auto& [dir, prefix] : {std::pair{rt / "src", std::string("src/runtime/")},
                                    std::pair{rt / "include/wncs/runtime", std::string("src/runtime/wncs/runtime/")}}) {
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      const bool is_ident = name.rfind("ident.", 0) == 0;
      const File* f = find(is_ident ? plant : fw, prefix + name);
      ASSERT_NE(f, nullptr) << e.path();
      EXPECT_EQ(f->content, slurp(e.path()));
      EXPECT_EQ(find(is_ident ? fw : plant, prefix + name), nullptr) << e.path();
      ++(is_ident ? ident : copied);
    }
  }
  EXPECT_GE(copied, 3);
  EXPECT_EQ(ident, 2);
}

TEST(Codegen_Generate, ConfigTableIsTheExactPredictorRoundedToFloat) {
  Config cfg = Config::builtin_default();
  System sys = system_from_config(cfg);
  for (const char* series : {"dfr", "pade", "paynter"}) {
    FirmwareOptions o;
    o.series = series;
    Firmware fw = generate(cfg, o);
    const std::string& h = find(fw, "wncs_config.h")->content;
    // Independent derivation: discretize::predictor_filter for the same series and plant.
    auto filt = discretize::predictor_filter(approx::series_by_name(series, &cfg), sys.plant, sys.T);
    auto num = table_rows(h, "num"), den = table_rows(h, "den");
    ASSERT_EQ(num.size(), filt.num.size()) << series;
    ASSERT_EQ(den.size(), filt.den.size()) << series;
    for (std::size_t k = 0; k < num.size(); ++k)
      for (std::size_t j = 0; j < num[k].size(); ++j)
        EXPECT_EQ(num[k][j], static_cast<float>(j < filt.num[k].c.size() ? filt.num[k].c[j] : 0.0)) << series << k << j;
    for (std::size_t k = 0; k < den.size(); ++k)
      for (std::size_t j = 0; j < den[k].size(); ++j)
        EXPECT_EQ(den[k][j], static_cast<float>(j < filt.den[k].c.size() ? filt.den[k].c[j] : 0.0)) << series << k << j;
    // Unit DC gain of G_dm makes G_sp vanish at z = 1: the numerator rows sum to zero in every tau power.
    for (std::size_t j = 0; j < num[0].size(); ++j) {
      double s = 0, scale = 0;
      for (const auto& r : num) {
        s += r[j];
        scale += std::fabs(r[j]);
      }
      EXPECT_LE(std::fabs(s), 1e-6 * (1 + scale)) << series << " tau^" << j;
    }
    // The firmware's runtime arrays are sized to exactly this table (wncs_runtime_sizes.h).
    const File* sizes = find(fw, "src/runtime/wncs/runtime/wncs_runtime_sizes.h");
    ASSERT_NE(sizes, nullptr);
    EXPECT_NE(sizes->content.find(fmt::format("#define WNCS_RT_MAX_COEFFS {}\n", std::max(num.size(), den.size()))),
              std::string::npos)
        << sizes->content;
    EXPECT_NE(sizes->content.find(fmt::format("#define WNCS_RT_MAX_TAU_POWERS {}\n", num[0].size())), std::string::npos)
        << sizes->content;
    EXPECT_EQ(fw.check.points, 201);
    EXPECT_LT(fw.check.max_abs_error, 1e-5 * (1 + fw.check.max_abs_coeff)) << series;
    EXPECT_NE(h.find(".kp = 1.69000006f"), std::string::npos);  // float(1.69) printed to round-trip
  }
}

// The digital Smith predictor's controller: its table is the plant's ZOH model in closed form
// (K/p)(1 - e^{-pT}) z^-1 / (1 - e^{-pT} z^-1) (computed here, independently of lib/discretize), the
// sizes header gives exactly the line ceil(tm_max / T) and compiles in only that predictor.
TEST(Codegen_Generate, DspControllerCarriesTheZohModelAndItsLine) {
  Config cfg = Config::builtin_default();
  const Config dsp = Config::from_string("[sim]\npredictor = \"dsp\"\n", "dsp.toml");
  for (Target t : {Target::uno, Target::due}) {
    FirmwareOptions o;
    o.target = t;
    Firmware fw = generate(dsp, o);
    EXPECT_EQ(fw.predictor, "dsp");
    const std::string h = find(fw, "wncs_config.h")->content;
    EXPECT_NE(h.find(".predictor = WNCS_PRED_DSP"), std::string::npos);
    EXPECT_NE(h.find(".fractional = 0u"), std::string::npos);
    EXPECT_NE(h.find("--predictor dsp"), std::string::npos);  // the regenerate command
    auto num = table_rows(h, "num"), den = table_rows(h, "den");
    const double a = std::exp(-3.888 * 0.02), b = 4.159 / 3.888 * (1 - a);
    ASSERT_EQ(num.size(), 2u);
    ASSERT_EQ(den.size(), 2u);
    ASSERT_EQ(num[1].size(), 1u);  // tau-free
    EXPECT_EQ(num[0][0], 0.0f);
    EXPECT_NEAR(num[1][0], b, 1e-8);
    EXPECT_EQ(den[0][0], 1.0f);
    EXPECT_NEAR(den[1][0], -a, 1e-7);
    const std::string sizes = find(fw, "src/runtime/wncs/runtime/wncs_runtime_sizes.h")->content;
    for (const char* line : {"#define WNCS_RT_MAX_COEFFS 2\n", "#define WNCS_RT_MAX_TAU_POWERS 1\n",
                             "#define WNCS_RT_DSP_LINE 50\n", "#define WNCS_RT_ONLY_PREDICTOR 3 "})
      EXPECT_NE(sizes.find(line), std::string::npos) << line << sizes;
    EXPECT_LT(fw.check.max_abs_error, 1e-7);
  }
  // A shorter tm_max gives a shorter line; an ASP firmware has none (one unused entry).
  Firmware fw =
      generate(Config::from_string("[sim]\npredictor = \"dsp\"\ntm_max = 0.5\n", "dsp.toml"), FirmwareOptions{});
  EXPECT_NE(find(fw, "src/runtime/wncs/runtime/wncs_runtime_sizes.h")->content.find("#define WNCS_RT_DSP_LINE 25\n"),
            std::string::npos);
  Firmware asp = generate(cfg, FirmwareOptions{});
  const std::string sa = find(asp, "src/runtime/wncs/runtime/wncs_runtime_sizes.h")->content;
  EXPECT_NE(sa.find("#define WNCS_RT_DSP_LINE 1\n"), std::string::npos) << sa;
  EXPECT_NE(sa.find("#define WNCS_RT_ONLY_PREDICTOR 2 "), std::string::npos) << sa;
  try {
    generate(Config::from_string("[sim]\npredictor = \"smith\"\n", "bad.toml"), FirmwareOptions{});
    ADD_FAILURE() << "an unknown predictor must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("must be one of none, csp, asp, dsp"), std::string::npos) << e.what();
  }
}

TEST(Codegen_Generate, RejectsBadInputWithOneClearMessage) {
  Config cfg = Config::builtin_default();
  EXPECT_THROW(target_by_name("mega"), InputError);
  EXPECT_THROW(node_by_name("sensor"), InputError);
  try {
    target_by_name("mega");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("uno, due"), std::string::npos);
  }
  FirmwareOptions o;
  o.name = "9lives";
  EXPECT_THROW(generate(cfg, o), InputError);
  o = {};
  o.baud = 12345;
  EXPECT_THROW(generate(cfg, o), InputError);
  // Coefficients beyond float range.
  Config huge = Config::from_string(std::string(Config::builtin_default_text()) +
                                        "\n[approx.series.huge]\nnum = [1.0, -0.5, 1e36]\nden = [1.0, 0.5, 1e36]\n",
                                    "huge.toml");
  o = {};
  o.series = "huge";
  try {
    generate(huge, o);
    ADD_FAILURE() << "no error for coefficients beyond float range";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("float range"), std::string::npos) << e.what();
  }
  // A period the 1 ms clock cannot represent.
  std::string text(Config::builtin_default_text());
  text.replace(text.find("T = 0.02"), 8, "T = 0.0205");
  EXPECT_THROW(generate(Config::from_string(text, "t.toml"), {}), InputError);
}

TEST(Codegen_Generate, RelayDelayIsTheSimNetworkPerDirection) {
  std::string text(Config::builtin_default_text());
  text += "\n[sim]\ndelay = \"uniform:0.370:0.636\"\n";
  FirmwareOptions o;
  o.node = Node::relay;
  Firmware fw = generate(Config::from_string(text, "fig12.toml"), o);
  EXPECT_EQ(fw.relay_delay_min_ms, 185u);  // t1, t2 each uniform on [rtt_min/2, rtt_max/2]
  EXPECT_EQ(fw.relay_delay_max_ms, 318u);
  const std::string& h = find(fw, "wncs_config.h")->content;
  EXPECT_NE(h.find("#define WNCS_RELAY_DELAY_MIN_MS 185u"), std::string::npos);
}

// The link budget: a node whose frames per period do not fit in T at the baud rate is refused (the controller
// with log sends 5 frames = 450 bits per 20 ms: 22,500 baud, so 9600 and 19200 are refused, 38400 accepted).
TEST(Codegen_Generate, RefusesALinkTooSlowForTheFramesOfAPeriod) {
  Config cfg = Config::builtin_default();
  FirmwareOptions o;
  o.log = true;
  for (long baud : {9600L, 19200L}) {
    o.baud = baud;
    try {
      generate(cfg, o);
      ADD_FAILURE() << "log at " << baud << " baud accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("baud to 38400 or more, or log = false"), std::string::npos) << e.what();
    }
  }
  o.baud = 38400;
  EXPECT_NO_THROW(generate(cfg, o));
  o.log = false;  // one frame: 90 bits in 20 ms is 4500 baud
  o.baud = 9600;
  EXPECT_NO_THROW(generate(cfg, o));
  // T = 5 ms: one 9-byte frame at 9600 baud takes 9.4 ms; the plant node too.
  std::string text(Config::builtin_default_text());
  text.replace(text.find("T = 0.02"), 8, "T = 0.005");
  o.node = Node::plant;
  EXPECT_THROW(generate(Config::from_string(text, "t.toml"), o), InputError);
  o.baud = 19200;
  EXPECT_NO_THROW(generate(Config::from_string(text, "t.toml"), o));
}

// The fail-safe settings reach wncs_config.h: the default timeout is tm_max + 3 T (1 + 0.06 s for the built-in
// system), a given one is rounded up to whole ms; below 2 T (it would trip in normal operation), above 60 s, or a
// safe drive outside the drive range is refused.
TEST(Codegen_Generate, FailSafeTimeoutAndSafeDriveInTheConfigHeader) {
  Config cfg = Config::builtin_default();
  for (Node n : {Node::controller, Node::plant, Node::relay}) {
    FirmwareOptions o;
    o.node = n;
    const std::string h = find(generate(cfg, o), "wncs_config.h")->content;  // a copy: the Firmware is a temporary
    EXPECT_NE(h.find("#define WNCS_LINK_TIMEOUT_MS 1060u"), std::string::npos) << h;
    EXPECT_NE(h.find("#define WNCS_SAFE_DRIVE 0 "), std::string::npos);
    EXPECT_NE(h.find("#define WNCS_SAFE_DUTY 0u"), std::string::npos);
    EXPECT_NE(h.find("#define WNCS_WATCHDOG_MS 250u"), std::string::npos);
  }
  std::string text(Config::builtin_default_text());
  text += "\n[codegen]\nlink_timeout = \"250.4ms\"\nsafe_drive = 30\n";
  const Config given = Config::from_string(text, "fs.toml");
  FirmwareOptions o = options_from_config(given);
  o.node = Node::plant;
  const std::string h = find(generate(given, o), "wncs_config.h")->content;  // a copy: the Firmware is a temporary
  EXPECT_NE(h.find("#define WNCS_LINK_TIMEOUT_MS 251u"), std::string::npos) << h;
  EXPECT_NE(h.find("#define WNCS_SAFE_DRIVE 30 "), std::string::npos);
  EXPECT_NE(h.find("#define WNCS_SAFE_DUTY 30u"), std::string::npos);
  o.link_timeout = 0.039;  // below 2 T = 0.04 s
  EXPECT_THROW(generate(given, o), InputError);
  o.link_timeout = 61;
  EXPECT_THROW(generate(given, o), InputError);
  o.link_timeout = 0;
  for (double bad : {256.0, -1.0}) {  // outside the drive range [0, 255]
    o.safe_drive = bad;
    EXPECT_THROW(generate(given, o), InputError) << bad;
  }
}

// The design codegen builds from a system file, for plant_io.
design::Design design_of(const Config& cfg) {
  const System sys = system_from_config(cfg);
  return sim::make_design(sys, sim::design_settings(cfg, sys), sim::design_source(cfg));
}

const char* kHeater =
    "[plant]\nnum = [0.02]\nden = [1, 0.025]\n[sampling]\nT = 0.5\n[controller]\nkp = 3\nki = 0.0375\n"
    "drive_min = 0\ndrive_max = 100\nsetpoint = 30\n";

// The plant node's I/O against hand computations: the paper's motor is the identity on the UNO (drive 0..255 =
// PWM 0..255, 2.5 rps per pulse at 20 lines and T = 20 ms, x 100 on the wire); on the DUE the same drive spans
// 12 bits; a heater's 0..100 % travels x 10 and drives 255 / 1000 of a count per wire count; an analog sensor's
// gain is scale x Vref / 2^bits x speed_scale.
TEST(Codegen_PlantIo, MapsTheDriveRangeOntoTheActuatorAndTheSensorOntoTheOutput) {
  const design::Design paper = design_of(Config::builtin_default());
  FirmwareOptions o;
  o.node = Node::plant;
  PlantIo io = plant_io(paper, o);
  EXPECT_EQ(io.bits, 8);
  EXPECT_EQ(io.full, 255);
  EXPECT_EQ(io.drive_scale, 1.0);
  EXPECT_EQ(io.duty_gain, 1.0);
  EXPECT_EQ(io.duty_offset, 0.0);
  EXPECT_EQ(io.safe_duty, 0);
  EXPECT_DOUBLE_EQ(io.sensor_gain, 100.0 / (20 * 0.02));  // 250 wire counts per pulse
  EXPECT_EQ(io.sensor_offset_wire, 0.0);
  o.target = Target::due;
  io = plant_io(paper, o);
  EXPECT_EQ(io.bits, 12);
  EXPECT_EQ(io.full, 4095);
  EXPECT_DOUBLE_EQ(io.duty_gain, 4095.0 / 255.0);
  o.pwm_bits = 10;
  EXPECT_EQ(plant_io(paper, o).full, 1023);

  const design::Design heater = design_of(Config::from_string(kHeater, "heater.toml"));
  o = {};
  o.node = Node::plant;
  io = plant_io(heater, o);
  EXPECT_EQ(io.drive_scale, 10.0);  // 100 x 10 = 1000 >= 255 steps; x 1 would give 101
  EXPECT_DOUBLE_EQ(io.duty_gain, 255.0 / 1000.0);
  EXPECT_DOUBLE_EQ(1000 * io.duty_gain + io.duty_offset, 255.0);  // drive_max -> full
  o.sensor = Sensor::analog;
  o.sensor_scale = 20;
  o.sensor_offset = -10;
  io = plant_io(heater, o);
  EXPECT_DOUBLE_EQ(io.sensor_gain, 20 * 5.0 / 1024 * 100);  // 9.765625 wire counts per ADC count
  EXPECT_DOUBLE_EQ(io.sensor_offset_wire, -1000.0);
  // A drive range that does not start at 0, and a given scale: [-50, 50] x 100.
  std::string text(kHeater);
  text.replace(text.find("drive_min = 0"), 13, "drive_min = -50");
  text.replace(text.find("drive_max = 100"), 15, "drive_max = 50");
  const design::Design two_way = design_of(Config::from_string(text, "two-way.toml"));
  o = {};
  o.drive_scale = 100;
  io = plant_io(two_way, o);
  EXPECT_NEAR(-5000 * io.duty_gain + io.duty_offset, 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(5000 * io.duty_gain + io.duty_offset, 255.0);
  EXPECT_DOUBLE_EQ(0 * io.duty_gain + io.duty_offset, 127.5);
  EXPECT_EQ(io.safe_drive, 0.0);  // the default: the drive closest to 0
  EXPECT_EQ(io.safe_duty, 128);
}

TEST(Codegen_PlantIo, RefusesWhatTheBoardCannotDo) {
  const design::Design paper = design_of(Config::builtin_default());
  auto refused = [&](FirmwareOptions o, const std::string& says) {
    try {
      plant_io(paper, o);
      ADD_FAILURE() << "accepted: " << says;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  FirmwareOptions o;
  o.node = Node::plant;
  o.actuator = Actuator::dac;
  refused(o, "no DAC");
  o = {};
  o.pwm_bits = 10;
  refused(o, "8 bits");
  o = {};
  o.node = Node::plant;
  o.sensor = Sensor::analog;
  o.analog_pin = 6;
  refused(o, "A0..A5");
  o = {};
  o.drive_scale = 1000;  // 255 x 1000 > 32767
  refused(o, "int16");
  o = {};
  o.safe_drive = 300;
  refused(o, "drive range");
  o = {};
  o.sensor_scale = 0;
  refused(o, "nonzero");
  // The DUE takes what the UNO refuses.
  o = {};
  o.node = Node::plant;
  o.target = Target::due;
  o.actuator = Actuator::dac;
  o.sensor = Sensor::analog;
  o.analog_pin = 11;
  EXPECT_EQ(plant_io(paper, o).full, 4095);
}

// The plant node's wncs_config.h holds the mapping's constants as floats that read back exactly.
TEST(Codegen_PlantIo, ConfigHeaderHoldsTheMapping) {
  Config cfg = Config::from_string(std::string(kHeater) +
                                       "[codegen]\nsensor = \"analog\"\nanalog_pin = 2\n"
                                       "sensor_scale = 20\nsensor_offset = -10\n",
                                   "heater.toml");
  FirmwareOptions o = options_from_config(cfg);
  o.node = Node::plant;
  const std::string h = find(generate(cfg, o), "wncs_config.h")->content;
  for (const char* line :
       {"#define WNCS_DRIVE_SCALE 10.0f", "#define WNCS_DRIVE_SCALED 1", "#define WNCS_ACTUATOR_FULL 255u",
        "#define WNCS_DUTY_GAIN 0.254999995f", "#define WNCS_DUTY_OFFSET 0.0f", "#define WNCS_SENSOR_ANALOG 1",
        "#define WNCS_ANALOG_PIN 2", "#define WNCS_SENSOR_GAIN 9.765625f", "#define WNCS_SENSOR_OFFSET -1000.0f"})
    EXPECT_NE(h.find(line), std::string::npos) << line << "\n" << h;
  // The controller scales its drive the same way.
  o.node = Node::controller;
  const std::string c = find(generate(cfg, o), "wncs_config.h")->content;
  EXPECT_NE(c.find("#define WNCS_DRIVE_SCALE 10.0f"), std::string::npos);
  EXPECT_NE(c.find("#define WNCS_DRIVE_SCALED 1"), std::string::npos);
}

TEST(Codegen_Protocol, Crc8MatchesTheCatalogueCheckValue) {
  // CRC-8/SMBUS (poly 0x07, init 0): check value of "123456789" is 0xF4 (Williams' catalogue).
  const char* s = "123456789";
  EXPECT_EQ(wncs_crc8(reinterpret_cast<const uint8_t*>(s), 9), 0xF4);
}

TEST(Codegen_Protocol, RoundTripsAndCatchesEverySingleBitError) {
  wncs_frame f{WNCS_FRAME_SPEED, 0xBEEF, 0x1234, -12345};
  uint8_t w[WNCS_FRAME_LEN];
  wncs_frame_encode(&f, w);
  wncs_parser p;
  wncs_parser_init(&p);
  wncs_frame g{};
  int got = 0;
  for (auto b : w) got += wncs_parser_feed(&p, b, &g);
  ASSERT_EQ(got, 1);
  EXPECT_EQ(g.type, f.type);
  EXPECT_EQ(g.seq, f.seq);
  EXPECT_EQ(g.ack, f.ack);
  EXPECT_EQ(g.value, f.value);
  for (unsigned byte = 1; byte < WNCS_FRAME_LEN; ++byte)
    for (unsigned bit = 0; bit < 8; ++bit) {
      uint8_t c[WNCS_FRAME_LEN];
      std::copy(w, w + WNCS_FRAME_LEN, c);
      c[byte] ^= static_cast<uint8_t>(1u << bit);
      wncs_parser_init(&p);
      int ok = 0;
      for (auto b : c) ok += wncs_parser_feed(&p, b, &g);
      EXPECT_EQ(ok, 0) << "byte " << byte << " bit " << bit;
      // ... and the next good frame is received.
      int next = 0;
      for (auto b : w) next += wncs_parser_feed(&p, b, &g);
      EXPECT_EQ(next, 1) << "byte " << byte << " bit " << bit;
    }
}

TEST(Codegen_Protocol, ResynchronisesAfterGarbage) {
  wncs_parser p;
  wncs_parser_init(&p);
  wncs_frame f{WNCS_FRAME_DRIVE, 7, 0xFFFF, 200}, g{};
  uint8_t w[WNCS_FRAME_LEN];
  wncs_frame_encode(&f, w);
  const uint8_t junk[] = {0x00, 0xA5, 0x13, 0xA5, 0xA5, 0x77, 0x01};
  int got = 0;
  for (auto b : junk) got += wncs_parser_feed(&p, b, &g);
  for (int rep = 0; rep < 3; ++rep)
    for (auto b : w) got += wncs_parser_feed(&p, b, &g);
  EXPECT_GE(got, 2);  // the junk may swallow the first frame's start, never more than that
  EXPECT_EQ(g.seq, 7);
  EXPECT_EQ(g.value, 200);
}

TEST(Codegen_Protocol, SequenceFilters) {
  wncs_seq_filter s;
  wncs_seq_filter_init(&s);
  // accept_once: each seq once, late ones within 31, across the 16-bit wrap.
  EXPECT_TRUE(wncs_seq_accept_once(&s, 65534));
  EXPECT_TRUE(wncs_seq_accept_once(&s, 1));       // newer across the wrap
  EXPECT_TRUE(wncs_seq_accept_once(&s, 65535));   // late but within the window
  EXPECT_FALSE(wncs_seq_accept_once(&s, 65535));  // duplicate
  EXPECT_FALSE(wncs_seq_accept_once(&s, 1));      // duplicate of the newest
  EXPECT_TRUE(wncs_seq_accept_once(&s, 0));
  EXPECT_TRUE(wncs_seq_accept_once(&s, 40));
  EXPECT_FALSE(wncs_seq_accept_once(&s, 5));  // 35 older than the newest: too late
  EXPECT_EQ(s.stale, 3);
  // accept_newest: strictly increasing only.
  wncs_seq_filter_init(&s);
  EXPECT_TRUE(wncs_seq_accept_newest(&s, 10));
  EXPECT_FALSE(wncs_seq_accept_newest(&s, 9));
  EXPECT_FALSE(wncs_seq_accept_newest(&s, 10));
  EXPECT_TRUE(wncs_seq_accept_newest(&s, 11));
}

TEST(Codegen_Write, IsAtomicRefusesAnExistingFolderAndCheckFindsDifferences) {
  fs::path dir = fs::path(test::temp_dir()) / "out";
  Firmware fw = generate(Config::builtin_default(), {});
  std::string folder = write_firmware(fw, dir.string(), false);
  EXPECT_EQ(fs::path(folder), dir / "wncs_controller");
  EXPECT_TRUE(check_firmware(fw, dir.string()).empty());
  EXPECT_TRUE(check_firmware(fw, folder).empty());
  EXPECT_THROW(write_firmware(fw, dir.string(), false), InputError);
  // Nothing but the sketch folder: no temporary folder left behind.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1);
  // Edit, delete, add: --check names all three.
  { std::ofstream(fs::path(folder) / "wncs_node.c", std::ios::app) << "// edited\n"; }
  fs::remove(fs::path(folder) / "wncs_protocol.h");
  { std::ofstream(fs::path(folder) / "notes.txt") << "x\n"; }
  auto d = check_firmware(fw, dir.string());
  ASSERT_EQ(d.size(), 3u);
  std::map<std::string, std::string> m;
  for (auto& x : d) m[x.path] = x.what;
  EXPECT_EQ(m["wncs_node.c"], "differs");
  EXPECT_EQ(m["wncs_protocol.h"], "missing");
  EXPECT_EQ(m["notes.txt"], "unexpected");
  // --force replaces the folder as a whole.
  write_firmware(fw, dir.string(), true);
  EXPECT_TRUE(check_firmware(fw, dir.string()).empty());
  // The Makefiles' build outputs (the generated .gitignore lists them) are not differences; other files are.
  const std::string& ignore = find(fw, ".gitignore")->content;
  for (const char* p : {"/build-*/", "/plain/*.elf", "/plain/*.hex", "/plain/*.bin", "/plain/*.o", "/plain/*.map"})
    EXPECT_NE(ignore.find(p), std::string::npos) << p;
  fs::create_directories(fs::path(folder) / "build-uno" / "src");
  for (const char* p : {"build-uno/wncs_controller.hex", "build-uno/src/x.o", "plain/wncs_controller.elf",
                        "plain/wncs_controller.hex", "plain/main.o"})
    std::ofstream(fs::path(folder) / p) << "x\n";
  EXPECT_TRUE(check_firmware(fw, dir.string()).empty());
  std::ofstream(fs::path(folder) / "plain" / "notes.txt") << "x\n";
  std::ofstream(fs::path(folder) / "wncs_controller.elf") << "x\n";  // not where a Makefile writes it
  EXPECT_EQ(check_firmware(fw, dir.string()).size(), 2u);
  EXPECT_THROW(check_firmware(fw, (dir / "nope").string()), InputError);
  fs::remove_all(dir);
}
