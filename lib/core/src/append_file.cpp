#include "wncs/core/append_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "wncs/core/error.hpp"
#include "wncs/core/output.hpp"
#include "wncs/core/text.hpp"

namespace wncs {

namespace {

std::string append_label(const std::string& what, const std::string& path) {
  return what.empty() ? fmt::format("'{}'", echo(path)) : fmt::format("{} '{}'", what, echo(path));
}

[[noreturn]] void append_fail(const std::string& what, const std::string& path, int err) {
  throw InputError(fmt::format("cannot write {}: {}", append_label(what, path), std::strerror(err)));
}

}  // namespace

AppendFile::AppendFile(const std::string& path, const std::string& what) : path_(path), what_(what) {
  if (path == "-")
    throw InputError(
        fmt::format("{}: standard output (-) is not available for a file written as it is captured; "
                    "give a file name",
                    what.empty() ? "output" : what));
  check_output_target(path, what);
  const mode_t mask = ::umask(0);
  ::umask(mask);
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0666 & ~mask);
  if (fd_ >= 0) return;
  if (errno != EEXIST && errno != ELOOP) append_fail(what, path, errno);
  // The target exists (or is a symlink): write beside it, renamed over it by commit().
  check_output_target(path, what);
  struct stat st {};
  const mode_t mode = ::stat(path.c_str(), &st) == 0 ? (st.st_mode & 07777) : (0666 & ~mask);
  std::string tmpl = path + ".partial-XXXXXX";
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  fd_ = ::mkostemp(buf.data(), O_CLOEXEC);
  if (fd_ < 0) append_fail(what, path, errno);
  tmp_ = buf.data();
  if (::fchmod(fd_, mode) != 0) {
    const int err = errno;
    close_fd();
    ::unlink(tmp_.c_str());
    append_fail(what, path, err);
  }
}

AppendFile::~AppendFile() {
  if (!done_) discard();
}

void AppendFile::close_fd() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void AppendFile::append(const std::string& text) {
  if (fd_ < 0) throw InputError(fmt::format("cannot write {}: the file is closed", append_label(what_, path_)));
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      // Back to the end of the last whole append (a full disk may have taken part of this one).
      if (::ftruncate(fd_, static_cast<off_t>(bytes_)) == 0) ::lseek(fd_, static_cast<off_t>(bytes_), SEEK_SET);
      append_fail(what_, partial_path(), err);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  bytes_ += text.size();
}

void AppendFile::restart() {
  if (fd_ < 0) return;
  if (::ftruncate(fd_, 0) != 0 || ::lseek(fd_, 0, SEEK_SET) < 0) append_fail(what_, partial_path(), errno);
  bytes_ = 0;
}

void AppendFile::sync() {
  if (fd_ >= 0 && ::fsync(fd_) != 0 && errno != EINVAL) append_fail(what_, partial_path(), errno);
}

void AppendFile::commit() {
  if (done_) return;
  sync();
  const int rc = fd_ >= 0 ? ::close(fd_) : 0;
  fd_ = -1;
  if (rc != 0) append_fail(what_, partial_path(), errno);
  if (!tmp_.empty()) {
    check_output_target(path_, what_);
    if (::rename(tmp_.c_str(), path_.c_str()) != 0) append_fail(what_, path_, errno);
  }
  done_ = true;
}

void AppendFile::discard() {
  if (done_) return;
  close_fd();
  ::unlink(partial_path().c_str());
  done_ = true;
}

}  // namespace wncs
