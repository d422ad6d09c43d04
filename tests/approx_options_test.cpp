// The option tables of `wncs approx compare` and `wncs approx fit` (lib/approx options.hpp):
// docs/approximations.md's flag tables are the tables' rows; a value is accepted exactly inside its row's range
// (the check the flags use); the --series list and --general M,N are split as the commands read them.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "option_edges.hpp"
#include "test_support.hpp"
#include "wncs/approx/options.hpp"
#include "wncs/core/error.hpp"

namespace {

using wncs::InputError;
using wncs::OptionType;
using wncs::OptionValue;
using wncs::UsageError;
namespace approx = wncs::approx;

const std::string kDoc = std::string(WNCS_SOURCE_DIR) + "/docs/approximations.md";

TEST(Approx_Options, DocsFlagTablesAreTheTables) {
  const std::string compare = wncs::flag_table_markdown(approx::compare_option_table(), approx::CompareSettings{});
  EXPECT_EQ(wncs::test::doc_flag_block(kDoc, "approx-compare"), compare)
      << "docs/approximations.md's <!-- flags:approx-compare --> block should be:\n"
      << compare;
  const std::string fit = wncs::flag_table_markdown(approx::fit_option_table(), approx::FitSettings{});
  EXPECT_EQ(wncs::test::doc_flag_block(kDoc, "approx-fit"), fit)
      << "docs/approximations.md's <!-- flags:approx-fit --> block should be:\n"
      << fit;
}

TEST(Approx_Options, ValuesAcceptedExactlyInsideTheRowsRanges) {
  // compare: tau, horizon (0 and inf), fallback-horizon, average-over, plot-tau; fit: order (1, 6), tau, plot-tau
  EXPECT_EQ(wncs::test::check_edges(approx::compare_option_table()), 8);  // --tau and --average-over end at 3600 s
  EXPECT_EQ(wncs::test::check_edges(approx::fit_option_table()), 5);
  // --horizon's range ends at a closed infinity: "inf" is the infinite-horizon ISE (nullopt in IseOptions).
  const auto& horizon = approx::compare_option_table()[2];
  ASSERT_STREQ(horizon.flag, "horizon");
  EXPECT_NO_THROW(wncs::check_option_value(horizon.type, horizon.range, INFINITY, "--horizon"));
  approx::CompareSettings s;
  OptionValue v;
  v.number = 5;
  horizon.set(s, v, "--horizon");
  EXPECT_EQ(s.compare.ise.horizon, 5.0);
  v.number = INFINITY;
  horizon.set(s, v, "--horizon");
  EXPECT_FALSE(s.compare.ise.horizon.has_value());
}

TEST(Approx_Options, SeriesListKeepsParenthesisedCommas) {
  EXPECT_EQ(approx::split_series_list("dfr, pade(2,2),,ise( 1 , 2 ) ,marshall"),
            (std::vector<std::string>{"dfr", "pade(2,2)", "ise( 1,2 )", "marshall"}));
  EXPECT_TRUE(approx::split_series_list(" , ").empty());
}

TEST(Approx_Options, GeneralFormIsMThenN) {
  const auto rows = approx::fit_option_table();
  const auto* general = &rows[1];
  ASSERT_STREQ(general->flag, "general");
  approx::FitSettings s;
  OptionValue v;
  v.text = "1,3";
  general->set(s, v, "--general");
  EXPECT_FALSE(s.fit.all_pass);
  EXPECT_EQ(s.fit.m, 1);
  EXPECT_EQ(s.fit.n, 3);
  for (const char* bad : {"3,2", "1", "1,2,3", "a,2", "0,7", "1.5,2"}) {
    v.text = bad;
    EXPECT_THROW(general->set(s, v, "--general"), UsageError) << bad;
  }
}

}  // namespace
