#pragma once
/// @file append_file.hpp
/// The one exception to output.hpp's "written whole": a file written as the data arrive (wncs capture),
/// so that a process killed midway leaves what it had written.
#include <cstdint>
#include <string>

namespace wncs {

/// A file written as data arrives, for a run that may be killed at any moment (wncs capture):
///  - a target that does not exist is created (O_CREAT|O_EXCL) and written in place, so after a kill it
///    holds everything append() was given: each append() is one write(2) straight to the file (no user-space
///    buffer), so what is there is whole appends;
///  - a target that exists (a regular file, or a symlink to one) is left as it is until commit(): the data go
///    to a temporary file beside it (`<target>.partial-XXXXXX`, mkostemp, the target's mode), renamed over the
///    target once by commit(); after a kill the old file is intact and the new prefix is in partial_path();
///  - sync() is fsync(2); commit() syncs, closes and (when staged beside) renames;
///  - destroyed without commit() (an error ended the run), the file it created is removed.
/// "-" (standard output) is refused: the data must survive the process.
class AppendFile {
 public:
  /// Opens (creates) the file at once, so a bad target is reported before any data. `what` names the option.
  AppendFile(const std::string& path, const std::string& what);
  ~AppendFile();
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  /// Write `text` at the end. On failure (a full disk), the file is cut back to the last whole append and
  /// InputError names the errno; the file stays open (commit() keeps what is there).
  void append(const std::string& text);
  /// Empty the file (the data written so far are replaced by what follows).
  void restart();
  void sync();
  void commit();
  /// Remove what was written (nothing to keep); the target, if it existed, is left as it was.
  void discard();
  const std::string& path() const { return path_; }
  /// The file being written: path() itself, or the temporary file beside an existing target.
  const std::string& partial_path() const { return tmp_.empty() ? path_ : tmp_; }
  bool beside() const { return !tmp_.empty(); }
  std::uint64_t bytes() const { return bytes_; }

 private:
  void close_fd();
  std::string path_, what_, tmp_;
  int fd_ = -1;
  std::uint64_t bytes_ = 0;
  bool done_ = false;
};

}  // namespace wncs
