// The option table of `wncs simulate` (lib/sim options.hpp): docs/simulation.md's key
// tables are the table's rows; the file reader and the flags' check accept exactly each row's bounds; the
// reader knows every key of the table and refuses others.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include "test_support.hpp"
#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"
#include "wncs/sim/loop.hpp"
#include "wncs/sim/options.hpp"

namespace {

using wncs::Config;
using wncs::InputError;
using wncs::OptionType;
using wncs::sim::sim_option_table;
using wncs::sim::SimOptions;

TEST(Sim_Options, DocsKeyTablesAreTheTable) {
  const auto table = sim_option_table();
  for (const std::string section : {"sim", "predictor"}) {
    const std::string expected = wncs::key_table_markdown(table, section, SimOptions{});
    EXPECT_EQ(wncs::test::doc_key_block(std::string(WNCS_SOURCE_DIR) + "/docs/simulation.md", section), expected)
        << "docs/simulation.md's <!-- keys:" << section << " --> block should be:\n"
        << expected;
  }
}

TEST(Sim_Options, FileAndFlagAcceptExactlyTheRowsBounds) {
  int checked = 0;
  for (const auto& r : sim_option_table()) {
    if (r.type != OptionType::number && r.type != OptionType::duration && r.type != OptionType::integer) continue;
    const double step = r.type == OptionType::integer ? 1.0 : 1e-6;
    for (const double edge : {r.range.lo, r.range.hi}) {
      if (std::abs(edge) > 1e300) continue;
      const bool open = edge == r.range.lo ? r.range.lo_open : r.range.hi_open;
      const double outside = edge == r.range.lo ? edge - step : edge + step;
      // The flag's check (check_option_value) at the edge and beyond.
      if (open)
        EXPECT_THROW(wncs::check_option_value(r.type, r.range, edge, "--x"), InputError) << r.flag << " " << edge;
      else
        EXPECT_NO_THROW(wncs::check_option_value(r.type, r.range, edge, "--x")) << r.flag << " " << edge;
      EXPECT_THROW(wncs::check_option_value(r.type, r.range, outside, "--x"), InputError) << r.flag << " " << outside;
      ++checked;
      if (!r.key) continue;
      // The file's reader with the same values: the same verdicts, the key named in the message.
      auto file_accepts = [&](double v) {
        std::string text =
            r.type == OptionType::integer ? fmt::format("{}", static_cast<long long>(v)) : fmt::format("{:.17g}", v);
        const std::string key = r.key;
        std::string extra = key == "sim.tm_min" ? "tm_max = 3600\n" : "";  // keep tm_min <= tm_max
        const auto dot = key.find('.');
        const Config cfg = Config::from_string(
            "[" + key.substr(0, dot) + "]\n" + extra + key.substr(dot + 1) + " = " + text + "\n", "t.toml");
        try {
          wncs::sim::sim_options_from_config(cfg);
          return true;
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
          return false;
        }
      };
      EXPECT_EQ(file_accepts(edge), !open) << r.key << " = " << edge;
      EXPECT_FALSE(file_accepts(outside)) << r.key << " = " << outside;
    }
  }
  EXPECT_GT(checked, 8);
}

TEST(Sim_Options, ReaderKnowsTheTablesKeysOnly) {
  std::string text = "[sim]\n";
  for (const auto& k : wncs::option_keys(sim_option_table(), "sim"))
    text += k + " = " +
            (k == "predictor" ? "\"csp\""
             : k == "series"  ? "\"pade\""
             : k == "delay"   ? "\"constant:0.1\""
             : k == "seed"    ? "7"
             : k == "timing"  ? "\"periodic\""
                              : "0.5") +
            "\n";
  const SimOptions o = wncs::sim::sim_options_from_config(Config::from_string(text, "t.toml"));
  EXPECT_EQ(o.predictor, wncs::sim::PredictorKind::csp);
  EXPECT_EQ(o.series, "pade");
  EXPECT_EQ(o.seed, 7u);
  EXPECT_EQ(o.timing, wncs::design::Timing::periodic);
  EXPECT_DOUBLE_EQ(o.network.loss, 0.5);
  EXPECT_DOUBLE_EQ(o.tm_max, 0.5);
  EXPECT_DOUBLE_EQ(o.network.rtt_min, 0.1);
  EXPECT_THROW(wncs::sim::sim_options_from_config(Config::from_string("[sim]\nlos = 0.1\n", "t.toml")), InputError);
}

}  // namespace
