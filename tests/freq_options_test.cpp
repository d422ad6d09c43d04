// The option table of `wncs analyze margins` (lib/freq options.hpp): docs/analysis.md's flag
// table is the table's rows.
#include <gtest/gtest.h>

#include <string>

#include "test_support.hpp"
#include "wncs/freq/options.hpp"

namespace {

TEST(Freq_Options, DocsFlagTableIsTheTable) {
  const std::string margins =
      wncs::flag_table_markdown(wncs::freq::margins_option_table(), wncs::freq::MarginsSettings{});
  EXPECT_EQ(wncs::test::doc_flag_block(std::string(WNCS_SOURCE_DIR) + "/docs/analysis.md", "analyze-margins"), margins)
      << "docs/analysis.md's <!-- flags:analyze-margins --> block should be:\n"
      << margins;
}

}  // namespace
