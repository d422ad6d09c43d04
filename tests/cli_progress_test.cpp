// Progress on stderr: shown when stderr is a terminal, never on a pipe, silenced by
// --quiet; one implementation (cli/progress.hpp). wncs runs here with its stderr on the slave of a
// pseudo-terminal the test made (as a user's shell gives it), WNCS_PROGRESS_DELAY_MS=0 so that a short job
// shows it too; the master side is what the user would see.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "test_support.hpp"

using wncs::test::run_wncs;

namespace {

struct PtyRun {
  int exit_code = -1;
  std::string err;  ///< what the terminal showed (stderr)
};

PtyRun run_on_pty(const std::vector<std::string>& args) {
  PtyRun res;
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) return res;
  const std::string name = ::ptsname(master);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setsid();
    const int slave = ::open(name.c_str(), O_RDWR);
    const int null_fd = ::open("/dev/null", O_RDWR);
    if (slave < 0 || null_fd < 0) ::_exit(126);
    ::dup2(null_fd, 0);
    ::dup2(null_fd, 1);  // stdout: not a terminal (the result; progress goes to stderr only)
    ::dup2(slave, 2);
    ::setenv("WNCS_PROGRESS_DELAY_MS", "0", 1);
    std::vector<char*> argv;
    std::string exe = WNCS_EXE;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::chdir(WNCS_SOURCE_DIR);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  bool exited = false;
  char buf[4096];
  for (;;) {
    pollfd p{master, POLLIN, 0};
    if (::poll(&p, 1, 100) > 0) {
      const ssize_t n = ::read(master, buf, sizeof buf);
      if (n > 0) {
        res.err.append(buf, static_cast<std::size_t>(n));
        continue;
      }
      if (exited) break;  // EIO: the slave is closed
    } else if (exited) {
      break;
    }
    if (!exited && ::waitpid(pid, &status, WNOHANG) == pid) exited = true;
  }
  ::close(master);
  res.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return res;
}

struct ProgressCase {
  std::vector<std::string> args;
  std::string shows;  ///< the progress line's text
};

std::vector<ProgressCase> cases() {
  return {
      {{"simulate", "--scenario", "fig12", "--duration", "5", "--runs", "300"}, "simulate: "},
      {{"analyze", "roots", "--sweep", "0.001:0.6:0.001"}, "analyze roots: "},
      {{"sysid", "fit", "examples/motor-step.csv"}, "sysid fit: "},
      {{"design", "pi", "--objective", "abscissa", "--runs", "20"}, "design pi --objective abscissa: "},
  };
}

TEST(Cli_Progress, ShownOnATerminalAndSilencedByQuiet) {
  for (const auto& c : cases()) {
    SCOPED_TRACE(c.args[0] + " " + c.args[1]);
    const PtyRun r = run_on_pty(c.args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find(c.shows), std::string::npos) << r.err;
    EXPECT_NE(r.err.find('\r'), std::string::npos);  // one line rewritten in place, erased at the end
    auto quiet = c.args;
    quiet.push_back("--quiet");
    const PtyRun q = run_on_pty(quiet);
    ASSERT_EQ(q.exit_code, 0) << q.err;
    EXPECT_EQ(q.err.find(c.shows), std::string::npos) << q.err;
  }
}

TEST(Cli_Progress, NeverOnAPipe) {
  ::setenv("WNCS_PROGRESS_DELAY_MS", "0", 1);
  for (const auto& c : cases()) {
    auto args = c.args;
    if (args[0] == "sysid") args[2] = std::string(WNCS_SOURCE_DIR) + "/" + args[2];
    const auto r = run_wncs(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err.find(c.shows), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  }
  ::unsetenv("WNCS_PROGRESS_DELAY_MS");
}

// codegen --report runs avr-gcc and simavr (about 10 s): its stages on the terminal.
TEST(Cli_Progress, CodegenReportShowsItsStages) {
  if (std::system("command -v avr-gcc > /dev/null 2>&1") != 0) GTEST_SKIP() << "avr-gcc not installed";
  const PtyRun r = run_on_pty({"codegen", "--target", "uno", "--report"});
  if (r.exit_code != 0 && r.err.find("libsimavr") != std::string::npos) GTEST_SKIP() << r.err;
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("codegen --report: building with avr-gcc"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("codegen --report: simavr "), std::string::npos) << r.err;
}

}  // namespace
