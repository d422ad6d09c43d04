#pragma once
/// @file output.hpp
/// The one way wncs writes a file (every --csv, --events, --plot, -o, --write-config and codegen's
/// sketch files go through here):
///  - only regular files are written: a directory, device, FIFO or socket at the target is refused
///    with a clear message (the path "-" means standard output);
///  - the content goes to a fresh temporary file in the target's folder, created with mkstemp
///    (O_CREAT|O_EXCL, so a planted file or symlink at the temporary name is never followed), and is
///    renamed over the target only when complete; any failure removes the temporary file;
///  - messages carry the errno of the call that failed ("cannot write 'x': Is a directory").
/// OutputSet stages several outputs and commits them together, so a failed run writes none of them.
#include <iosfwd>
#include <string>
#include <vector>

namespace wncs {

/// Write `content` to `path` atomically. Throws InputError (also for "-": use OutputSet::commit
/// with a stream for standard output; the library never prints).
void write_file_atomic(const std::string& path, const std::string& content);

/// Throws InputError unless `path` ("-", a missing file, or an existing regular file, or a symlink
/// to one) can be the target of write_file_atomic. `what` names the option in the message ("--csv").
void check_output_target(const std::string& path, const std::string& what = "");

/// Several outputs written together: add() checks the target and stages the content in a temporary
/// file beside it; commit() renames them all into place. Destroyed without commit(), it removes every
/// staged file, so an error between add() and commit() leaves nothing behind.
class OutputSet {
 public:
  OutputSet() = default;
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet();
  void add(const std::string& path, const std::string& content, const std::string& what = "");
  /// Rename every staged file into place; outputs named "-" go to `standard_output` (an error when
  /// null). If a rename fails, the rest are removed and the message says which were already written.
  void commit(std::ostream* standard_output);

 private:
  struct Staged {
    std::string path, tmp, content, what;
    bool to_stdout = false;
  };
  std::vector<Staged> staged_;
};

}  // namespace wncs
