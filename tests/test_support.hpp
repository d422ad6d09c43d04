#pragma once
// Helpers shared by the tests: run the wncs executable and capture its output and exit code.
#include <sys/types.h>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace wncs::test {

struct RunResult {
  int exit_code = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

/// Run `wncs` with the given arguments (no shell; stdin is /dev/null).
RunResult run_wncs(const std::vector<std::string>& args);

/// Run `wncs ARGS --format json`, expect exit 0 (a gtest failure naming stderr otherwise) and parse stdout.
nlohmann::json run_json(std::vector<std::string> args);

/// The text between `<!-- keys:SECTION -->` and `<!-- /keys -->` in the file at `path` (a doc's key table,
/// generated from an option table: wncs::key_table_markdown); empty when absent.
std::string doc_key_block(const std::string& path, const std::string& section);
/// The text between `<!-- flags:NAME -->` and `<!-- /flags -->` in the Markdown file `path` (a command's flag
/// table, lib/core options.hpp flag_table_markdown); "" when absent.
std::string doc_flag_block(const std::string& path, const std::string& name);

/// A fresh temporary directory (removed by the OS's tmp cleaning; tests remove what they can).
std::string temp_dir();

/// Write a text file and return its path.
std::string write_temp_file(const std::string& name, const std::string& content);

/// Count the lines of a string.
int count_lines(const std::string& s);

/// The whole content of a file ("" when it cannot be read).
std::string read_file(const std::string& path);

/// Start `argv[0]` with `argv` (no shell) in the background: stdout to `out`, stderr to `err` (one file when
/// they are equal), stdin /dev/null. Returns the pid.
pid_t spawn_process(const std::vector<std::string>& argv, const std::string& out, const std::string& err);

/// Waits for `pid` at most `seconds`; past that, sends SIGINT (as Ctrl-C) and waits for it to end. Returns its
/// exit code (-1 when a signal ended it); `*timed_out` (if given) says whether the SIGINT was needed.
int wait_exit(pid_t pid, double seconds, bool* timed_out = nullptr);

/// Waits (at most `seconds`) until process `pid` holds `path` open (its /proc/PID/fd links): a loaded machine
/// can take longer than any fixed sleep to start wncs and open a port.
bool wait_until_open(pid_t pid, const std::string& path, double seconds);

}  // namespace wncs::test
