// lib/core output.hpp: the one file writer. Regular files only, mkstemp temporary files, errno in
// messages, nothing left behind on failure, OutputSet commits all or nothing.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "test_support.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/number.hpp"
#include "wncs/core/output.hpp"
#include "wncs/core/text.hpp"

namespace fs = std::filesystem;

namespace {

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const wncs::InputError& e) {
    return e.what();
  }
  return "";
}

/// Every entry of `dir` (names only), so a test can see that no temporary file was left.
std::vector<std::string> entries(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(CoreOutput, WritesAndReplacesARegularFileKeepingItsMode) {
  const std::string dir = wncs::test::temp_dir(), f = dir + "/a.csv";
  wncs::write_file_atomic(f, "one\n");
  EXPECT_EQ(slurp(f), "one\n");
  ::chmod(f.c_str(), 0640);
  wncs::write_file_atomic(f, "two\n");
  EXPECT_EQ(slurp(f), "two\n");
  struct stat st {};
  ASSERT_EQ(::stat(f.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  EXPECT_EQ(entries(dir), std::vector<std::string>{"a.csv"});
  fs::remove_all(dir);
}

TEST(CoreOutput, RefusesDirectoriesDevicesAndFifosWithTheRealReason) {
  const std::string dir = wncs::test::temp_dir();
  const std::string sub = dir + "/isdir.csv";
  fs::create_directory(sub);
  std::string m = message_of([&] { wncs::write_file_atomic(sub, "x"); });
  EXPECT_NE(m.find("Is a directory"), std::string::npos) << m;
  EXPECT_EQ(m.find("Success"), std::string::npos) << m;
  // As root a rename over /dev/null would replace the device: it must be refused, not replaced.
  m = message_of([&] { wncs::write_file_atomic("/dev/null", "x"); });
  EXPECT_NE(m.find("character device"), std::string::npos) << m;
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  const std::string fifo = dir + "/pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  m = message_of([&] { wncs::write_file_atomic(fifo, "x"); });  // must not block on the FIFO either
  EXPECT_NE(m.find("FIFO"), std::string::npos) << m;
  ASSERT_EQ(::stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  m = message_of([&] { wncs::write_file_atomic(dir + "/missing/x.csv", "x"); });
  EXPECT_NE(m.find("No such file or directory"), std::string::npos) << m;
  m = message_of([&] { wncs::write_file_atomic(dir + "/isdir.csv/", "x"); });
  EXPECT_NE(m.find("Is a directory"), std::string::npos) << m;
  // Nothing was left behind by any of the failures.
  EXPECT_EQ(entries(dir), (std::vector<std::string>{"isdir.csv", "pipe"}));
  EXPECT_TRUE(fs::is_empty(sub));
  fs::remove_all(dir);
}

TEST(CoreOutput, PlantedSymlinksRedirectNothing) {
  const std::string dir = wncs::test::temp_dir();
  const std::string victim = dir + "/victim", target = dir + "/out.csv";
  { std::ofstream(victim) << "precious\n"; }
  // The old writer used the predictable name PATH.tmpPID: a symlink planted there is now ignored.
  const std::string old_tmp = target + ".tmp" + std::to_string(::getpid());
  fs::create_symlink(victim, old_tmp);
  wncs::write_file_atomic(target, "data\n");
  EXPECT_EQ(slurp(victim), "precious\n");
  EXPECT_EQ(slurp(target), "data\n");
  EXPECT_FALSE(fs::is_symlink(target));
  // A symlink at the target itself is replaced by the new file; what it pointed to is untouched.
  const std::string link = dir + "/link.csv";
  fs::create_symlink(victim, link);
  wncs::write_file_atomic(link, "new\n");
  EXPECT_FALSE(fs::is_symlink(link));
  EXPECT_EQ(slurp(link), "new\n");
  EXPECT_EQ(slurp(victim), "precious\n");
  // A symlink to a device is refused like the device.
  const std::string devlink = dir + "/dev.csv";
  fs::create_symlink("/dev/null", devlink);
  EXPECT_NE(message_of([&] { wncs::write_file_atomic(devlink, "x"); }).find("character device"), std::string::npos);
  EXPECT_TRUE(fs::is_symlink(devlink));
  fs::remove_all(dir);
}

TEST(CoreOutput, OutputSetWritesAllOrNothing) {
  const std::string dir = wncs::test::temp_dir();
  fs::create_directory(dir + "/d");
  {
    wncs::OutputSet set;
    set.add(dir + "/a.csv", "a\n", "--csv");
    EXPECT_NE(message_of([&] { set.add(dir + "/d", "b\n", "--events"); }).find("--events"), std::string::npos);
    // The run fails here: the set goes out of scope without commit.
  }
  EXPECT_EQ(entries(dir), std::vector<std::string>{"d"});  // a.csv not written, its temporary file removed
  {
    wncs::OutputSet set;
    set.add(dir + "/a.csv", "a\n");
    set.add(dir + "/b.csv", "b\n");
    EXPECT_FALSE(fs::exists(dir + "/a.csv"));  // staged, not yet in place
    std::ostringstream console;
    set.add("-", "to stdout\n");
    set.commit(&console);
    EXPECT_EQ(console.str(), "to stdout\n");
  }
  EXPECT_EQ(slurp(dir + "/a.csv"), "a\n");
  EXPECT_EQ(slurp(dir + "/b.csv"), "b\n");
  EXPECT_EQ(entries(dir), (std::vector<std::string>{"a.csv", "b.csv", "d"}));
  // The same path twice is a mistake worth a message.
  wncs::OutputSet twice;
  twice.add(dir + "/c.csv", "1");
  EXPECT_NE(message_of([&] { twice.add(dir + "/c.csv", "2"); }).find("two outputs"), std::string::npos);
  fs::remove_all(dir);
}

TEST(CoreText, EchoShortensAndEscapes) {
  EXPECT_EQ(wncs::echo("a\nb\tc\x01"), "a\\nb\\tc\\x01");
  EXPECT_EQ(wncs::echo(std::string(100, 'x')), std::string(80, 'x') + "...");
  EXPECT_EQ(wncs::echo("plain"), "plain");
}

TEST(CoreNumber, ParseDurationReadsSecondsAndUnitSuffixes) {
  using wncs::parse_duration;
  EXPECT_EQ(*parse_duration("20ms"), 0.02);  // the same double as the literal: 20 / 1000 is correctly rounded
  EXPECT_EQ(*parse_duration("0.02s"), 0.02);
  EXPECT_EQ(*parse_duration("20000us"), 0.02);
  EXPECT_EQ(*parse_duration("20 ms"), 0.02);
  EXPECT_EQ(*parse_duration("0.02"), 0.02);
  EXPECT_EQ(*parse_duration("-1s"), -1.0);  // the sign is the caller's range check
  for (const char* bad : {"", "ms", "s", "20m", "20 parsecs", "20ms5", "1e400ms", "nans", "inf", "20mss"})
    EXPECT_FALSE(parse_duration(bad).has_value()) << bad;
}
