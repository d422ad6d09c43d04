// The option tables of `wncs analyze roots` and `wncs analyze tcrit` (lib/tds options.hpp):
// docs/analysis.md's flag tables are the tables' rows; each numeric row accepts exactly its range (the check
// the flags use); the setters store what the commands pass to the library.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "option_edges.hpp"
#include "test_support.hpp"
#include "wncs/core/error.hpp"
#include "wncs/tds/options.hpp"

namespace {

using wncs::InputError;
using wncs::OptionType;
using wncs::OptionValue;
namespace tds = wncs::tds;

const std::string kDoc = std::string(WNCS_SOURCE_DIR) + "/docs/analysis.md";

TEST(Tds_Options, DocsFlagTablesAreTheTables) {
  const std::string roots = wncs::flag_table_markdown(tds::roots_option_table(), tds::RootsSettings{});
  EXPECT_EQ(wncs::test::doc_flag_block(kDoc, "analyze-roots"), roots)
      << "docs/analysis.md's <!-- flags:analyze-roots --> block should be:\n"
      << roots;
  const std::string tcrit = wncs::flag_table_markdown(tds::tcrit_option_table(), tds::TcritSettings{});
  EXPECT_EQ(wncs::test::doc_flag_block(kDoc, "analyze-tcrit"), tcrit)
      << "docs/analysis.md's <!-- flags:analyze-tcrit --> block should be:\n"
      << tcrit;
}

TEST(Tds_Options, FlagsAcceptExactlyTheRowsRanges) {
  // roots: tau, sweep (>= 0), count [1, 1000], order [0, 2000], threads [1, 64]; tcrit: max-tau (0, 1e6], require > 0
  EXPECT_EQ(wncs::test::check_edges(tds::roots_option_table()), 8);
  EXPECT_EQ(wncs::test::check_edges(tds::tcrit_option_table()), 3);
}

TEST(Tds_Options, SettersStoreWhatTheLibraryTakes) {
  tds::RootsSettings s;
  OptionValue v;
  for (const auto& r : tds::roots_option_table()) {
    const std::string flag = wncs::option_flag_name(r.flag);
    if (flag == "method") {
      v.text = "sparse";
      r.set(s, v, "--method");
      EXPECT_EQ(s.roots.path, tds::Path::sparse);
      v.text = "qr";
      EXPECT_THROW(r.set(s, v, "--method"), InputError);
    } else if (flag == "order") {
      v.integer = 1;  // inside [0, 2000] but neither automatic nor a usable order
      EXPECT_THROW(r.set(s, v, "--order"), InputError);
      v.integer = 12;
      r.set(s, v, "--order");
      EXPECT_EQ(s.roots.order, 12);
    } else if (flag == "count") {
      v.integer = 7;
      r.set(s, v, "--count");
      EXPECT_EQ(s.roots.count, 7);
    }
  }
}

}  // namespace
