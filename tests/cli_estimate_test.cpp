// wncs estimate: Table 1 from its event log, JSON contract, bad logs.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

using wncs::test::run_wncs;

namespace {

TEST(Cli_Estimate, ReproducesTable1FromTheExampleLog) {
  auto r = run_wncs({"estimate", std::string(WNCS_SOURCE_DIR) + "/examples/table1-trace.csv", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  const std::vector<double> tm = {0, 20, 40, 60, 74, 70, 63, 50, 50};  // Table 1, column t_m (ms)
  ASSERT_EQ(j["ticks"].size(), tm.size());
  for (std::size_t k = 0; k < tm.size(); ++k) {
    EXPECT_EQ(j["ticks"][k]["t"].get<double>(), 20.0 * static_cast<double>(k));
    EXPECT_EQ(j["ticks"][k]["tm"].get<double>(), tm[k]) << "tick " << k;
    EXPECT_TRUE(j["ticks"][k].contains("rule"));
  }
  EXPECT_EQ(j["ticks"][0]["rule"], "initial");
  EXPECT_EQ(j["ticks"][1]["rule"], "vacant");
  EXPECT_EQ(j["ticks"][4]["rule"], "delayed");
}

TEST(Cli_Estimate, DuplicatesAndReorderingAreHandled) {
  auto path = wncs::test::write_temp_file("dup.csv",
                                          "t,event,seq\n0,send,0\n5,send,1\n12,recv,1\n14,recv,0\n15,recv,0\n20,tick,\n");
  auto r = run_wncs({"estimate", path, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto t = nlohmann::json::parse(r.out)["ticks"][0];
  EXPECT_EQ(t["rule"], "rejection");
  EXPECT_EQ(t["tm"].get<double>(), 14.0);  // the most recent arrival (seq 0, sent at 0)
  EXPECT_EQ(t["duplicates"], 1);
}

TEST(Cli_Estimate, BadLogsGetAClearErrorWithTheLine) {
  struct Case {
    std::string text, needle;
  };
  std::vector<Case> cases{{"time,ev\n", "header must be 't,event,seq'"},
                          {"t,event,seq\n0,jump,1\n", ":2: event must be send, recv or tick"},
                          {"t,event,seq\n5,tick,\n1,tick,\n", ":3: events must be in time order"},
                          {"t,event,seq\n0,send,\n", "a send needs its seq"},
                          {"t,event,seq\n0,send,70000\n", "seq must be an integer in [0, 65534]"},
                          {"t,event,seq\n-1,tick,\n", "t must be >= 0"},
                          {"", "empty event log"}};
  for (const auto& c : cases) {
    auto path = wncs::test::write_temp_file("bad.csv", c.text);
    auto r = run_wncs({"estimate", path});
    EXPECT_EQ(r.exit_code, 1) << c.text;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
  }
  auto missing = run_wncs({"estimate"});
  EXPECT_EQ(missing.exit_code, 2);
}

}  // namespace
