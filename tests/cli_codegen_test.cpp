// wncs codegen through the executable: help, writing a sketch, refusing an existing folder, --force,
// --check exit codes, bad input that writes nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

using wncs::test::run_wncs;
namespace fs = std::filesystem;

TEST(Cli_Codegen, HelpTeaches) {
  auto r = run_wncs({"codegen", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* s : {"--target uno|due", "--check", "--force", "--report", "Algorithm 1", "docs/protocol.md",
                        "wncs codegen --target uno --out firmware"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
}

TEST(Cli_Codegen, WritesRefusesForcesAndChecks) {
  fs::path dir = fs::path(wncs::test::temp_dir()) / "fw";
  auto w = run_wncs({"codegen", "--target", "uno", "--out", dir.string(), "--format", "json"});
  ASSERT_EQ(w.exit_code, 0) << w.err;
  auto j = nlohmann::json::parse(w.out);
  EXPECT_EQ(j["target"], "uno");
  EXPECT_EQ(j["node"], "controller");
  EXPECT_EQ(j["series"], "dfr");
  EXPECT_TRUE(fs::exists(dir / "wncs_controller" / "wncs_controller.ino"));
  EXPECT_GT(j["files"].size(), 8u);

  auto again = run_wncs({"codegen", "--target", "uno", "--out", dir.string()});
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.err.find("--force"), std::string::npos);
  EXPECT_EQ(wncs::test::count_lines(again.err), 1);

  auto ok = run_wncs({"codegen", "--target", "uno", "--check", dir.string()});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  // The same folder checked against another target differs.
  auto other = run_wncs({"codegen", "--target", "due", "--check", dir.string()});
  EXPECT_EQ(other.exit_code, 3);
  { std::ofstream(dir / "wncs_controller" / "wncs_config.h", std::ios::app) << "/* hand edit */\n"; }
  auto changed =
      run_wncs({"codegen", "--target", "uno", "--check", (dir / "wncs_controller").string(), "--format", "json"});
  EXPECT_EQ(changed.exit_code, 3);
  auto cj = nlohmann::json::parse(changed.out);
  EXPECT_FALSE(cj["up_to_date"].get<bool>());
  ASSERT_EQ(cj["differences"].size(), 1u);
  EXPECT_EQ(cj["differences"][0]["path"], "wncs_config.h");
  EXPECT_EQ(cj["differences"][0]["what"], "differs");

  auto forced = run_wncs({"codegen", "--target", "uno", "--out", dir.string(), "--force"});
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_EQ(run_wncs({"codegen", "--target", "uno", "--check", dir.string()}).exit_code, 0);
  fs::remove_all(dir);
}

TEST(Cli_Codegen, BadInputWritesNothing) {
  fs::path dir = fs::path(wncs::test::temp_dir()) / "none";
  auto t = run_wncs({"codegen", "--target", "mega", "--out", dir.string()});
  EXPECT_EQ(t.exit_code, 2);  // an unknown choice is a usage error
  EXPECT_NE(t.err.find("uno, due"), std::string::npos);
  auto n = run_wncs({"codegen", "--target", "uno", "--node", "sensor", "--out", dir.string()});
  EXPECT_EQ(n.exit_code, 2);
  EXPECT_NE(n.err.find("controller, plant, relay"), std::string::npos);
  auto missing = run_wncs({"codegen", "--out", dir.string()});
  EXPECT_EQ(missing.exit_code, 2);
  std::string sys = wncs::test::write_temp_file(
      "huge.toml", "[approx.series.huge]\nnum = [1.0, -0.5, 1e36]\nden = [1.0, 0.5, 1e36]\n");
  auto huge = run_wncs({"codegen", "--target", "uno", "--config", sys, "--series", "huge", "--out", dir.string()});
  EXPECT_EQ(huge.exit_code, 1);
  EXPECT_NE(huge.err.find("float range"), std::string::npos) << huge.err;
  EXPECT_FALSE(fs::exists(dir / "wncs_controller"));
  // The periodic controller is simulated only: the generated nodes run the per-arrival one.
  std::string periodic = wncs::test::write_temp_file("periodic.toml", "[sim]\ntiming = \"periodic\"\n");
  auto timing = run_wncs({"codegen", "--target", "uno", "--config", periodic, "--out", dir.string()});
  EXPECT_EQ(timing.exit_code, 1);
  EXPECT_NE(timing.err.find("sim.timing"), std::string::npos) << timing.err;
  EXPECT_EQ(wncs::test::count_lines(timing.err), 1);
  EXPECT_FALSE(fs::exists(dir / "wncs_controller"));
  auto check_missing = run_wncs({"codegen", "--target", "uno", "--check", (dir / "nope").string()});
  EXPECT_EQ(check_missing.exit_code, 1);
}
