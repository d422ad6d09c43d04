// The [codegen] option table (lib/codegen codegen.hpp): docs/codegen.md's key table is the
// table's rows, and the reader refuses exactly what the rows refuse (a baud rate outside the HC-05 set, a
// sketch name that is not a C identifier, a value outside a row's range, an unknown key), naming the key.
#include <gtest/gtest.h>

#include <string>

#include "test_support.hpp"
#include "wncs/codegen/codegen.hpp"
#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"

namespace {

using wncs::Config;
using wncs::InputError;
using wncs::codegen::codegen_option_table;
using wncs::codegen::FirmwareOptions;
using wncs::codegen::options_from_config;

TEST(Codegen_Options, DocsKeyTableIsTheTable) {
  const std::string expected = wncs::key_table_markdown(codegen_option_table(), "codegen", FirmwareOptions{});
  EXPECT_EQ(wncs::test::doc_key_block(std::string(WNCS_SOURCE_DIR) + "/docs/codegen.md", "codegen"), expected)
      << "docs/codegen.md's <!-- keys:codegen --> block should be:\n"
      << expected;
}

TEST(Codegen_Options, ReaderAppliesEachRowsCheck) {
  const FirmwareOptions o = options_from_config(Config::from_string(
      "[codegen]\nbaud = 38400\nencoder_lines = 1000\nspeed_scale = 1e4\nrelay_seed = 4294967295\nname = \"n_1\"\n"
      "log = true\n",
      "t.toml"));
  EXPECT_EQ(o.baud, 38400);
  EXPECT_EQ(o.encoder_lines, 1000);
  EXPECT_EQ(o.speed_scale, 1e4);
  EXPECT_EQ(o.relay_seed, 4294967295u);
  EXPECT_EQ(o.name, "n_1");
  EXPECT_TRUE(o.log);
  for (const char* bad : {"baud = 1200", "encoder_lines = 0", "encoder_lines = 1001", "speed_scale = 0",
                          "relay_seed = 0", "relay_seed = 4294967296", "name = \"1x\"", "nmae = \"x\""}) {
    try {
      options_from_config(Config::from_string(std::string("[codegen]\n") + bad + "\n", "t.toml"));
      ADD_FAILURE() << bad << " was accepted";
    } catch (const InputError& e) {
      const std::string key = std::string(bad).substr(0, std::string(bad).find(' '));
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("t.toml"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
