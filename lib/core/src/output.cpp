#include "wncs/core/output.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ostream>
#include <vector>

#include "wncs/core/error.hpp"
#include "wncs/core/text.hpp"

namespace wncs {

namespace {

std::string label(const std::string& what, const std::string& path) {
  return what.empty() ? fmt::format("'{}'", echo(path)) : fmt::format("{} '{}'", what, echo(path));
}

[[noreturn]] void fail(const std::string& what, const std::string& path, int err) {
  throw InputError(fmt::format("cannot write {}: {}", label(what, path), std::strerror(err)));
}

const char* kind_of(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

std::string folder_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string base_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

/// Create the temporary file beside `path`, write `content`, close it; returns its name.
std::string stage(const std::string& path, const std::string& content, const std::string& what) {
  struct stat st {};
  mode_t mode;
  if (::stat(path.c_str(), &st) == 0) {
    mode = st.st_mode & 07777;
  } else {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    mode = 0666 & ~mask;
  }
  std::string base = base_of(path).substr(0, 120);
  std::string tmpl = folder_of(path) + "/." + base + ".wncs-XXXXXX";
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  // mkostemp opens with O_CREAT|O_EXCL (so never through a symlink planted at that name).
  const int fd = ::mkostemp(buf.data(), O_CLOEXEC);
  if (fd < 0) fail(what, path, errno);
  const std::string tmp(buf.data());
  auto cleanup_fail = [&](int err) {
    ::close(fd);
    ::unlink(tmp.c_str());
    fail(what, path, err);
  };
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      cleanup_fail(errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fchmod(fd, mode) != 0) cleanup_fail(errno);
  if (::fsync(fd) != 0 && errno != EINVAL) cleanup_fail(errno);
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(what, path, err);
  }
  return tmp;
}

void to_stream(std::ostream* out, const std::string& content, const std::string& what) {
  if (!out)
    throw InputError(
        fmt::format("{}: standard output (-) is not available for this output", what.empty() ? "output" : what));
  *out << content << std::flush;
  if (!*out) throw InputError(fmt::format("cannot write {}: standard output failed", label(what, "-")));
}

}  // namespace

void check_output_target(const std::string& path, const std::string& what) {
  if (path == "-") return;
  if (path.empty()) throw InputError(fmt::format("{}: the output file name is empty", what.empty() ? "output" : what));
  if (path.back() == '/') fail(what, path, EISDIR);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) {
      // A dangling symlink is replaced by the file; a missing folder is reported now.
      struct stat dir {};
      const std::string folder = folder_of(path);
      if (::stat(folder.c_str(), &dir) != 0) fail(what, path, errno);
      if (!S_ISDIR(dir.st_mode)) fail(what, path, ENOTDIR);
      return;
    }
    fail(what, path, errno);
  }
  if (S_ISDIR(st.st_mode)) fail(what, path, EISDIR);
  if (!S_ISREG(st.st_mode))
    throw InputError(
        fmt::format("cannot write {}: it is {}, not a regular file (give a file name, or - for "
                    "standard output)",
                    label(what, path), kind_of(st.st_mode)));
}

void write_file_atomic(const std::string& path, const std::string& content) {
  OutputSet set;
  set.add(path, content);
  set.commit(nullptr);
}

OutputSet::~OutputSet() {
  for (const auto& s : staged_)
    if (!s.to_stdout && !s.tmp.empty()) ::unlink(s.tmp.c_str());
}

void OutputSet::add(const std::string& path, const std::string& content, const std::string& what) {
  check_output_target(path, what);
  for (const auto& s : staged_)
    if (!s.to_stdout && s.path == path) throw InputError(fmt::format("{} is given for two outputs", label(what, path)));
  Staged s;
  s.path = path;
  s.what = what;
  if (path == "-") {
    s.to_stdout = true;
    s.content = content;
  } else {
    s.tmp = stage(path, content, what);
  }
  staged_.push_back(std::move(s));
}

void OutputSet::commit(std::ostream* standard_output) {
  std::vector<std::string> written;
  auto already = [&](const std::string& msg) {
    if (written.empty()) return msg;
    std::string list;
    for (const auto& w : written) list += (list.empty() ? "" : ", ") + echo(w);
    return fmt::format("{} (already written: {})", msg, list);
  };
  for (Staged& s : staged_) {
    if (s.to_stdout) {
      to_stream(standard_output, s.content, s.what);
      written.push_back("-");
      continue;
    }
    // The target may have changed since add(): check again just before the rename.
    try {
      check_output_target(s.path, s.what);
    } catch (const InputError& e) {
      throw InputError(already(e.what()));  // the destructor removes the remaining temporary files
    }
    if (::rename(s.tmp.c_str(), s.path.c_str()) != 0) {
      const int err = errno;
      throw InputError(already(fmt::format("cannot write {}: {}", label(s.what, s.path), std::strerror(err))));
    }
    s.tmp.clear();
    written.push_back(s.path);
  }
}

}  // namespace wncs
