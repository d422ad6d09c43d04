// wncs codegen with [codegen] ident: the plant node gets lib/runtime's ident.c/.h and the run's
// configuration; the controller and the relay are unchanged; bad ident keys are one clear message, nothing
// written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_support.hpp"

using wncs::test::run_wncs;
namespace fs = std::filesystem;

namespace {

std::string ident_slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

TEST(Cli_CodegenIdent, PlantNodeGetsTheIdentRuntimeAndItsConfiguration) {
  const std::string cfg = wncs::test::write_temp_file(
      "ident.toml",
      "[codegen]\nident = \"prbs\"\nident_low = 60\nident_high = 180\nident_hold = \"60ms\"\n"
      "ident_duration = \"9s\"\n");
  const fs::path dir = fs::path(wncs::test::temp_dir()) / "fw-ident";
  for (const char* node : {"plant", "controller"}) {
    auto r =
        run_wncs({"codegen", "--target", "uno", "--node", node, "--config", cfg, "--out", dir.string(), "--force"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const fs::path plant = dir / "wncs_plant";
  const std::string h = ident_slurp(plant / "wncs_config.h");
  EXPECT_NE(h.find("#define WNCS_IDENT 2"), std::string::npos) << h;
  // 9 s / 0.02 s = 450 samples, 60 ms / 20 ms = 3 periods per bit: 150 bits, the smallest covering
  // maximum-length register has 8 bits (255 >= 150 > 127).
  for (const char* line :
       {"#define WNCS_IDENT_SAMPLES 450u\n", "#define WNCS_IDENT_LOW 60\n", "#define WNCS_IDENT_HIGH 180\n",
        "#define WNCS_IDENT_HOLD 3u\n", "#define WNCS_IDENT_ORDER 8u\n"})
    EXPECT_NE(h.find(line), std::string::npos) << line << h;
  // lib/runtime's ident files, byte for byte.
  EXPECT_EQ(ident_slurp(plant / "src/runtime/ident.c"),
            ident_slurp(fs::path(WNCS_SOURCE_DIR) / "lib/runtime/src/ident.c"));
  EXPECT_EQ(ident_slurp(plant / "src/runtime/wncs/runtime/ident.h"),
            ident_slurp(fs::path(WNCS_SOURCE_DIR) / "lib/runtime/include/wncs/runtime/ident.h"));
  EXPECT_FALSE(fs::exists(plant / "src/runtime/controller.c"));
  // The controller of the same system file: its runtime only, WNCS_IDENT 0.
  const fs::path ctl = dir / "wncs_controller";
  EXPECT_TRUE(fs::exists(ctl / "src/runtime/controller.c"));
  EXPECT_FALSE(fs::exists(ctl / "src/runtime/ident.c"));
  EXPECT_NE(ident_slurp(ctl / "wncs_config.h").find("#define WNCS_IDENT 0"), std::string::npos);
}

TEST(Cli_CodegenIdent, WithoutIdentThePlantHasNoRuntime) {
  const fs::path dir = fs::path(wncs::test::temp_dir()) / "fw-plain-plant";
  auto r = run_wncs({"codegen", "--target", "uno", "--node", "plant", "--out", dir.string(), "--force"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / "wncs_plant/src"));
  EXPECT_NE(ident_slurp(dir / "wncs_plant/wncs_config.h").find("#define WNCS_IDENT 0"), std::string::npos);
}

TEST(Cli_CodegenIdent, BadIdentKeysNameTheKeyAndWriteNothing) {
  const struct {
    const char* toml;
    const char* message;
  } cases[] = {
      {"[codegen]\nident = \"chirp\"\n", "codegen.ident must be one of off, step, prbs, got 'chirp'"},
      {"[codegen]\nident = \"step\"\nident_low = 200\nident_high = 100\n", "must be below codegen.ident_high"},
      {"[codegen]\nident = \"step\"\nident_high = 300\n", "codegen.ident_high"},
      {"[codegen]\nident = \"prbs\"\nident_hold = \"30ms\"\n", "ident_hold must be a whole number of sampling periods"},
      {"[codegen]\nident = \"prbs\"\nident_duration = 2000\n", "ident_duration must be a whole number of sampling"},
      {"[codegen]\nident = \"step\"\nident_hold = 10\nident_duration = 10\n", "must be shorter than ident_duration"},
      {"[codegen]\nident = \"step\"\nident_low = 10.5\n", "whole drive levels"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const std::string cfg = wncs::test::write_temp_file("bad-ident-" + std::to_string(i) + ".toml", c.toml);
    const fs::path dir = fs::path(wncs::test::temp_dir()) / ("fw-bad-ident-" + std::to_string(i++));
    auto r = run_wncs({"codegen", "--target", "uno", "--node", "plant", "--config", cfg, "--out", dir.string()});
    EXPECT_EQ(r.exit_code, 1) << c.toml << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.toml << r.err;
    EXPECT_EQ(wncs::test::count_lines(r.err), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir / "wncs_plant")) << c.toml;
  }
}
