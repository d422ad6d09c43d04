// The option table of `wncs discretize predictor` (lib/discretize options.hpp):
// docs/discretization.md's [predictor] key table is the table's rows; the reader takes each key with its
// row's type, refuses unknown keys and bad choices naming the file and line; the flags' check accepts
// exactly each numeric row's range.
#include <gtest/gtest.h>

#include <string>

#include "test_support.hpp"
#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"
#include "wncs/discretize/options.hpp"

namespace {

using wncs::Config;
using wncs::InputError;
namespace d = wncs::discretize;

TEST(Discretize_Options, DocsKeyTableIsTheTable) {
  const std::string expected =
      wncs::key_table_markdown(d::predictor_option_table(), "predictor", d::PredictorSettings{});
  EXPECT_EQ(wncs::test::doc_key_block(std::string(WNCS_SOURCE_DIR) + "/docs/discretization.md", "predictor"), expected)
      << "docs/discretization.md's <!-- keys:predictor --> block should be:\n"
      << expected;
}

TEST(Discretize_Options, ReaderTakesEveryKeyOfTheTable) {
  const d::PredictorSettings s = d::predictor_settings_from_config(
      Config::from_string("[predictor]\nseries = \"pade\"\nseries_method = \"euler\"\nplant_method = \"given\"\n"
                          "ghat_num = [0.0831]\nghat_den = [1, -0.92]\nc_prefix = \"sp2\"\n",
                          "t.toml"));
  EXPECT_EQ(s.series, "pade");
  EXPECT_EQ(s.series_method, d::Method::euler);
  EXPECT_EQ(s.plant_method, "given");
  ASSERT_TRUE(s.ghat_num && s.ghat_den);
  EXPECT_EQ(*s.ghat_num, (std::vector<double>{0.0831}));
  EXPECT_EQ(*s.ghat_den, (std::vector<double>{1, -0.92}));
  EXPECT_EQ(s.c_prefix, "sp2");
  // Absent keys keep the defaults the docs' table shows.
  const d::PredictorSettings none =
      d::predictor_settings_from_config(Config::from_string("[sampling]\nT = 0.02\n", "t.toml"));
  EXPECT_EQ(none.series, "dfr");
  EXPECT_EQ(none.series_method, d::Method::tustin);
  EXPECT_EQ(none.plant_method, "euler");
  EXPECT_FALSE(none.ghat_num.has_value());
}

TEST(Discretize_Options, BadKeysAndValuesNameTheFileLine) {
  auto message = [](const std::string& text) {
    try {
      d::predictor_settings_from_config(Config::from_string(text, "t.toml"));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("[predictor]\nserie = \"dfr\"\n").find("serie"), std::string::npos);
  const std::string m = message("[predictor]\nplant_method = \"fooh\"\n");
  EXPECT_NE(m.find("predictor.plant_method must be one of"), std::string::npos) << m;
  EXPECT_NE(m.find("t.toml:2"), std::string::npos) << m;
  EXPECT_NE(message("[predictor]\nghat_num = [1, \"x\"]\n").find("ghat_num"), std::string::npos);
}

TEST(Discretize_Options, FlagsAcceptExactlyTheRowsRanges) {
  int checked = 0;
  for (const auto& r : d::predictor_option_table()) {
    if (r.type != wncs::OptionType::duration) continue;
    // --T: (0, inf), --tau: [0, inf)
    if (r.range.lo_open)
      EXPECT_THROW(wncs::check_option_value(r.type, r.range, 0.0, "--x"), InputError) << r.flag;
    else
      EXPECT_NO_THROW(wncs::check_option_value(r.type, r.range, 0.0, "--x")) << r.flag;
    EXPECT_THROW(wncs::check_option_value(r.type, r.range, -1e-9, "--x"), InputError) << r.flag;
    EXPECT_NO_THROW(wncs::check_option_value(r.type, r.range, 1e-9, "--x")) << r.flag;
    ++checked;
  }
  EXPECT_EQ(checked, 2);
}

}  // namespace
