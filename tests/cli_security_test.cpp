// Hostile input never runs a command and never replaces what is not a regular file:
// file names, series names and config strings with backquotes, $(..), system("..."), newlines and
// quotes go through the real commands; a marker file that `touch` would create must not appear.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "test_support.hpp"

namespace fs = std::filesystem;
using wncs::test::run_wncs;

namespace {

bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

/// Names that would run `touch MARKER` if any text reached gnuplot (or a shell) as code.
std::vector<std::string> hostile(const std::string& marker) {
  return {"a`touch " + marker + "`b",
          "c$(touch " + marker + ")d",
          "e\"; system(\"touch " + marker + "\"); \"f",
          "g'; system('touch " + marker + "'); 'h",
          "i\nsystem(\"touch " + marker + "\")\nj",
          "k\\'`touch " + marker + "`",
          "l@x \\\" ' ; ! touch " + marker};
}

}  // namespace

TEST(Cli_Security, HostilePlotFileNamesRunNothingAndTheImageIsWritten) {
  if (!have_gnuplot()) GTEST_SKIP() << "no gnuplot";
  const std::string dir = wncs::test::temp_dir();
  const std::string marker = "wncs_pwned_marker";  // relative: gnuplot runs in this process's folder
  fs::remove(marker);
  const std::string log = std::string(WNCS_SOURCE_DIR) + "/examples/motor-step.csv";
  const std::vector<std::vector<std::string>> commands{{"analyze", "roots", "--tau", "0.1"},
                                                       {"approx", "compare", "--series", "pade"},
                                                       {"simulate", "--duration", "1"},
                                                       {"sysid", "fit", log}};
  int n = 0;
  for (const auto& cmd : commands) {
    for (const auto& name : hostile(marker)) {
      const std::string ext = std::vector<std::string>{".svg", ".png", ".pdf"}[static_cast<std::size_t>(n++ % 3)];
      const std::string path = dir + "/" + std::to_string(n) + name + ext;
      auto args = cmd;
      args.push_back("--plot");
      args.push_back(path);
      const auto r = run_wncs(args);
      EXPECT_EQ(r.exit_code, 0) << cmd[0] << " " << name << ": " << r.err;
      EXPECT_TRUE(fs::is_regular_file(path)) << name;
      if (fs::is_regular_file(path)) {
        EXPECT_GT(fs::file_size(path), 500u) << name;
      }
      EXPECT_FALSE(fs::exists(marker)) << "ran a command: " << cmd[0] << " --plot " << name;
      EXPECT_FALSE(fs::exists(dir + "/" + marker)) << name;
    }
  }
  // Nothing but the images: no temporary files beside them.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(e.path().filename().string().find(".wncs-"), std::string::npos) << e.path();
  }
  EXPECT_EQ(files, n);
  fs::remove_all(dir);
}

TEST(Cli_Security, HostileSeriesNamesInASystemFileAreRefusedAndRunNothing) {
  const std::string dir = wncs::test::temp_dir();
  const std::string marker = dir + "/PWNED";
  for (const auto& name : hostile(marker)) {
    // TOML basic string: escape backslash, quote and newline so the file itself parses.
    std::string key;
    for (char c : name) {
      if (c == '\\' || c == '"') key += '\\';
      if (c == '\n') {
        key += "\\n";
      } else {
        key += c;
      }
    }
    const std::string cfg = dir + "/evil.toml";
    std::ofstream(cfg) << "[approx.series.\"" << key << "\"]\nnum = [1, -0.5]\nden = [1, 0.5]\n[sim]\nseries = \""
                       << key << "\"\n";
    for (const auto& args : std::vector<std::vector<std::string>>{
             {"simulate", "--config", cfg, "--duration", "1", "--plot", dir + "/s.svg"},
             {"approx", "compare", "--config", cfg, "--plot", dir + "/a.svg"}}) {
      const auto r = run_wncs(args);
      EXPECT_EQ(r.exit_code, 1) << r.err;
      EXPECT_NE(r.err.find("a series name may hold only letters, digits"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find("evil.toml"), std::string::npos) << r.err;
      EXPECT_EQ(wncs::test::count_lines(r.err), 1) << r.err;  // control characters escaped, one line
      EXPECT_FALSE(fs::exists(marker)) << name;
      EXPECT_FALSE(fs::exists(dir + "/s.svg"));
    }
  }
  fs::remove_all(dir);
}

TEST(Cli_Security, SeriesNamesAreConsistentAndBuiltinsCannotBeShadowed) {
  const std::string dotted =
      wncs::test::write_temp_file("ab.toml", "[approx.series.\"a.b\"]\nnum = [1]\nden = [1, 1]\n");
  auto r = run_wncs({"approx", "compare", "--config", dotted, "--series", "a.b"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("series named 'a.b'"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("unknown delay series"), std::string::npos) << r.err;  // no "unknown ... known: a.b"
  const std::string shadow =
      wncs::test::write_temp_file("pade.toml", "[approx.series.pade]\nnum = [1]\nden = [1, 1]\n");
  r = run_wncs({"approx", "compare", "--config", shadow, "--series", "pade"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("approx.series.pade clashes with the built-in series 'pade'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pade.toml:1"), std::string::npos) << r.err;
}

TEST(Cli_Security, AGnuplotFailureShowsGnuplotsReason) {
  const std::string dir = wncs::test::temp_dir();
  const std::string fake = dir + "/gnuplot";
  std::ofstream(fake) << "#!/bin/sh\necho '\"plot.gp\" line 3: the fake gnuplot refuses' >&2\nexit 1\n";
  fs::permissions(fake, fs::perms::owner_all);
  const std::string old_path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", (dir + ":" + old_path).c_str(), 1);
  auto r = run_wncs({"analyze", "roots", "--tau", "0.1", "--plot", dir + "/x.svg"});
  fs::remove(fake);
  ::setenv("PATH", dir.c_str(), 1);  // no gnuplot at all
  auto none = run_wncs({"analyze", "roots", "--tau", "0.1", "--plot", dir + "/y.svg"});
  ::setenv("PATH", old_path.c_str(), 1);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("gnuplot failed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("line 3: the fake gnuplot refuses"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/x.svg"));
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.err.find("needs gnuplot"), std::string::npos) << none.err;
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

TEST(Cli_Security, WritersRefuseNonRegularTargetsAndAFailedRunWritesNothing) {
  const std::string dir = wncs::test::temp_dir();
  const std::string fifo = dir + "/pipe.csv", sub = dir + "/isdir.csv", csv = dir + "/s.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  fs::create_directory(sub);
  fs::create_directory(dir + "/d.svg");
  struct Case {
    std::vector<std::string> args;
    std::string needle;
  };
  for (const Case& c : std::vector<Case>{
           {{"simulate", "--duration", "1", "--csv", "/dev/null"}, "--csv '/dev/null': it is a character device"},
           {{"simulate", "--duration", "1", "--events", fifo}, "it is a FIFO"},
           {{"simulate", "--duration", "1", "--csv", sub}, "cannot write --csv '" + sub + "': Is a directory"},
           {{"analyze", "roots", "--tau", "0.1", "--plot", dir + "/d.svg"}, "Is a directory"},
           {{"simulate", "--duration", "1", "--csv", csv, "--plot", dir + "/bad.eps"}, ".svg, .png or .pdf"},
           {{"simulate", "--duration", "1", "--csv", csv, "--events", sub}, "Is a directory"},
           {{"discretize", "predictor", "-o", sub}, "Is a directory"},
       }) {
    const auto r = run_wncs(c.args);
    EXPECT_EQ(r.exit_code, 1) << c.args.back() << ": " << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("Success"), std::string::npos) << r.err;
    EXPECT_EQ(wncs::test::count_lines(r.err), 1) << r.err;
  }
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));  // the device was not replaced by a regular file
  ASSERT_EQ(::stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_FALSE(fs::exists(csv));  // the failed runs wrote none of their outputs
  EXPECT_TRUE(fs::is_empty(sub));
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 3);  // pipe.csv, isdir.csv, d.svg: no temporary file left
  // "-" is standard output.
  const auto out = run_wncs({"simulate", "--duration", "1", "--csv", "-", "--format", "json"});
  EXPECT_EQ(out.exit_code, 0) << out.err;
  EXPECT_EQ(out.out.rfind("t,setpoint,speed", 0), 0u) << out.out.substr(0, 80);
  fs::remove_all(dir);
}
