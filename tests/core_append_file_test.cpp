// lib/core AppendFile: the file wncs capture writes as frames arrive (created in place, or beside an existing
// target and renamed over it at commit; removed when nothing is kept).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "test_support.hpp"
#include "wncs/core/append_file.hpp"
#include "wncs/core/error.hpp"

namespace fs = std::filesystem;

namespace {

int partials(const std::string& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    n += e.path().filename().string().find(".partial-") != std::string::npos;
  return n;
}

TEST(Core_AppendFile, ANewFileIsWrittenInPlaceAsItGoes) {
  const std::string dir = wncs::test::temp_dir(), f = dir + "/run.csv";
  {
    wncs::AppendFile a(f, "--out");
    EXPECT_FALSE(a.beside());
    EXPECT_EQ(a.partial_path(), f);
    a.append("h\n");
    a.append("1\n");
    EXPECT_EQ(wncs::test::read_file(f), "h\n1\n");  // there before commit: a kill now keeps it
    a.restart();
    a.append("H\n");
    a.sync();
    EXPECT_EQ(wncs::test::read_file(f), "H\n");
    EXPECT_EQ(a.bytes(), 2u);
    a.commit();
  }
  EXPECT_EQ(wncs::test::read_file(f), "H\n");
}

TEST(Core_AppendFile, AnExistingFileIsReplacedOnlyByCommit) {
  const std::string dir = wncs::test::temp_dir(), f = dir + "/run.csv";
  { std::ofstream(f) << "old\n"; }
  ::chmod(f.c_str(), 0640);
  {
    wncs::AppendFile a(f, "--out");
    ASSERT_TRUE(a.beside());
    EXPECT_EQ(a.partial_path().rfind(f + ".partial-", 0), 0u) << a.partial_path();
    a.append("new\n");
    EXPECT_EQ(wncs::test::read_file(f), "old\n");
    EXPECT_EQ(wncs::test::read_file(a.partial_path()), "new\n");
    a.commit();
  }
  EXPECT_EQ(wncs::test::read_file(f), "new\n");
  EXPECT_EQ(fs::status(f).permissions() & fs::perms::all, fs::perms(0640));
  EXPECT_EQ(partials(dir), 0);
}

TEST(Core_AppendFile, WithoutCommitNothingIsLeftAndTheOldFileStays) {
  const std::string dir = wncs::test::temp_dir();
  {
    wncs::AppendFile a(dir + "/new.csv", "--out");
    a.append("x\n");
  }  // an error ended the run: the file it created is removed
  EXPECT_FALSE(fs::exists(dir + "/new.csv"));
  { std::ofstream(dir + "/old.csv") << "old\n"; }
  {
    wncs::AppendFile a(dir + "/old.csv", "--out");
    a.append("x\n");
    a.discard();
  }
  EXPECT_EQ(wncs::test::read_file(dir + "/old.csv"), "old\n");
  EXPECT_EQ(partials(dir), 0);
}

TEST(Core_AppendFile, BadTargetsAreRefusedBeforeAnyData) {
  const std::string dir = wncs::test::temp_dir();
  EXPECT_THROW(wncs::AppendFile("-", "--out"), wncs::InputError);
  EXPECT_THROW(wncs::AppendFile("/dev/null", "--out"), wncs::InputError);
  EXPECT_THROW(wncs::AppendFile(dir, "--out"), wncs::InputError);
  EXPECT_THROW(wncs::AppendFile(dir + "/missing/x.csv", "--out"), wncs::InputError);
  // A symlink at the target is replaced at commit, not followed; what it pointed to is untouched.
  { std::ofstream(dir + "/victim") << "victim\n"; }
  fs::create_symlink(dir + "/victim", dir + "/link.csv");
  {
    wncs::AppendFile a(dir + "/link.csv", "--out");
    EXPECT_TRUE(a.beside());
    a.append("rows\n");
    a.commit();
  }
  EXPECT_FALSE(fs::is_symlink(dir + "/link.csv"));
  EXPECT_EQ(wncs::test::read_file(dir + "/link.csv"), "rows\n");
  EXPECT_EQ(wncs::test::read_file(dir + "/victim"), "victim\n");
}

}  // namespace
