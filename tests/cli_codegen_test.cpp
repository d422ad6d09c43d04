// wncs codegen through the executable: help, writing a sketch, refusing an existing folder, --force,
// --check exit codes, bad input that writes nothing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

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

namespace {
// The words of a shell command as codegen writes it (words split at spaces, '...' quoted).
std::vector<std::string> shell_words(const std::string& s) {
  std::vector<std::string> w;
  std::string cur;
  bool quoted = false, any = false;
  for (char c : s) {
    if (c == '\'') {
      quoted = !quoted;
      any = true;
    } else if (c == ' ' && !quoted) {
      if (any) w.push_back(cur);
      cur.clear();
      any = false;
    } else {
      cur += c;
      any = true;
    }
  }
  if (any) w.push_back(cur);
  return w;
}

std::map<std::string, std::string> folder_files(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) {
      std::ifstream in(e.path(), std::ios::binary);
      m[fs::relative(e.path(), dir).string()] = std::string(std::istreambuf_iterator<char>(in), {});
    }
  return m;
}
}  // namespace

// wncs_config.h's "regenerate with" command, run as written (the system file, the predictor, the series, the
// name: a user's heater with an analog sensor, a predictor and series given as flags against the file's), writes
// the same files byte for byte, for the controller and the plant node.
TEST(Cli_Codegen, RegenerateLineReproducesTheSameFiles) {
  const std::string cfg = wncs::test::write_temp_file(
      "regen heater.toml",  // a space: the command quotes the path
      "[plant]\nnum = [0.02]\nden = [1, 0.025]\n[sampling]\nT = 0.5\n[controller]\nkp = 3\nki = 0.0375\n"
      "drive_min = 0\ndrive_max = 100\nsetpoint = 30\n[sim]\ntm_max = 8\n[codegen]\nsensor = \"analog\"\n"
      "sensor_scale = 20\n");
  const fs::path base = fs::path(wncs::test::temp_dir()) / "regen";
  fs::remove_all(base);
  for (const char* node : {"controller", "plant"}) {
    const fs::path a = base / "a", b = base / "b";
    auto w = run_wncs({"codegen", "--target", "uno", "--node", node, "--config", cfg, "--predictor", "csp", "--series",
                       "pade", "--name", "mine", "--out", a.string(), "--force"});
    ASSERT_EQ(w.exit_code, 0) << w.err;
    std::ifstream in(a / "mine" / "wncs_config.h");
    const std::string h((std::istreambuf_iterator<char>(in)), {});
    const auto from = h.find("regenerate with `"), to = h.find('`', from + 17);
    ASSERT_NE(from, std::string::npos) << h;
    const std::string command = h.substr(from + 17, to - from - 17);
    EXPECT_NE(command.find("--config '"), std::string::npos) << command;
    std::vector<std::string> args = shell_words(command);
    ASSERT_GE(args.size(), 2u);
    ASSERT_EQ(args[0], "wncs") << command;
    args.erase(args.begin());
    for (const char* more : {"--out", b.c_str(), "--force"}) args.push_back(more);
    auto again = run_wncs(args);
    ASSERT_EQ(again.exit_code, 0) << command << "\n" << again.err;
    EXPECT_EQ(folder_files(a / "mine"), folder_files(b / "mine")) << node << ": " << command;
    fs::remove_all(base);
  }
}

// --report's closed-loop run is bounded by --report-periods, whatever the file's [sim] duration (an hour of a
// heater at T = 0.5 s is 7200 periods): the report measures at most that many, the method line says so, and a
// bound outside [10, 100000] is a usage error.
TEST(Cli_Codegen, ReportRunIsBoundedByReportPeriods) {
  const std::string cfg = wncs::test::write_temp_file(
      "long-heater.toml",
      "[plant]\nnum = [0.02]\nden = [1, 0.025]\n[sampling]\nT = 0.5\n[controller]\nkp = 3\nki = 0.0375\n"
      "drive_min = 0\ndrive_max = 100\nsetpoint = 30\n[sim]\ndelay = \"uniform:0.2:0.6\"\ntm_max = 1\n"
      "duration = 3600\n");
  EXPECT_EQ(run_wncs({"codegen", "--target", "uno", "--config", cfg, "--report", "--report-periods", "9"}).exit_code,
            2);
  if (std::system("command -v avr-gcc > /dev/null 2>&1") != 0) GTEST_SKIP() << "avr-gcc not installed";
  auto r = run_wncs(
      {"codegen", "--target", "uno", "--config", cfg, "--report", "--report-periods", "30", "--format", "json"});
  if (r.exit_code != 0 && r.err.find("libsimavr") != std::string::npos) GTEST_SKIP() << r.err;
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["steps"].get<long>(), 20);
  EXPECT_LE(j["steps"].get<long>(), 31);  // 30 periods (the first has no work, a last one may start at the end)
  EXPECT_EQ(j["drive_mismatches"].get<long>(), 0);
  EXPECT_NE(
      j["method"].get<std::string>().find("for 15 s ([sim] of the system file, the first 30 periods of its 3600 s"),
      std::string::npos)
      << j["method"];
}
