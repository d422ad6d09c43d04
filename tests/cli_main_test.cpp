// The wncs executable's dispatch: --help, --version, exit codes for usage errors.
#include <gtest/gtest.h>

#include "test_support.hpp"

using wncs::test::run_wncs;

TEST(Cli_Main, HelpListsEveryCommand) {
  auto r = run_wncs({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* c : {"sysid fit", "analyze roots", "analyze tcrit", "approx compare", "approx fit",
                        "discretize predictor", "discretize plant", "simulate", "estimate", "codegen"})
    EXPECT_NE(r.out.find(c), std::string::npos) << c;
}

TEST(Cli_Main, VersionAndUsageErrors) {
  auto v = run_wncs({"--version"});
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_EQ(v.out.rfind("wncs ", 0), 0u);
  auto none = run_wncs({});
  EXPECT_EQ(none.exit_code, 2);
  auto bad = run_wncs({"frobnicate"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("unknown command 'frobnicate'"), std::string::npos);
  EXPECT_EQ(wncs::test::count_lines(bad.err), 1);
  auto sub = run_wncs({"analyze", "nope"});
  EXPECT_EQ(sub.exit_code, 2);
  EXPECT_NE(sub.err.find("roots"), std::string::npos);
  auto grp = run_wncs({"analyze", "--help"});
  EXPECT_EQ(grp.exit_code, 0);
  EXPECT_NE(grp.out.find("tcrit"), std::string::npos);
}
