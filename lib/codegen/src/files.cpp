// Writing a generated sketch atomically, and comparing a folder on disk with what would be generated.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include "wncs/codegen/codegen.hpp"
#include "wncs/core/error.hpp"

namespace wncs::codegen {

namespace fs = std::filesystem;

namespace {

void write_text(const fs::path& p, const std::string& content) {
  fs::create_directories(p.parent_path());
  std::ofstream f(p, std::ios::binary);
  f.write(content.data(), static_cast<std::streamsize>(content.size()));
  f.close();
  if (!f) throw InputError(fmt::format("cannot write {}", p.string()));
}

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// A build output of the generated Makefiles (what the generated .gitignore lists): arduino-mk's build-<board>/
/// folder and the plain-C build's .elf, .hex, .bin, .o and .map files in plain/.
bool is_build_output(const std::string& rel) {
  if (rel.rfind("build-", 0) == 0 && rel.find('/') != std::string::npos) return true;
  if (rel.rfind("plain/", 0) != 0 || rel.find('/', 6) != std::string::npos) return false;
  for (const char* ext : {".elf", ".hex", ".bin", ".o", ".map"}) {
    const std::string e(ext);
    if (rel.size() > e.size() && rel.compare(rel.size() - e.size(), e.size(), e) == 0) return true;
  }
  return false;
}

fs::path unique_sibling(const fs::path& dir, const std::string& name, const char* tag) {
  for (int i = 0;; ++i) {
    fs::path p = dir / fmt::format(".{}.{}{}.{}", name, tag, static_cast<long>(::getpid()), i);
    if (!fs::exists(p)) return p;
  }
}

}  // namespace

std::string write_firmware(const Firmware& fw, const std::string& out_dir, bool force) {
  std::error_code ec;
  fs::path out = out_dir.empty() ? fs::path(".") : fs::path(out_dir);
  if (fs::exists(out) && !fs::is_directory(out))
    throw InputError(fmt::format("--out {} exists and is not a folder", out.string()));
  fs::create_directories(out, ec);
  if (ec) throw InputError(fmt::format("cannot create --out folder {}: {}", out.string(), ec.message()));
  fs::path target = out / fw.name;
  bool exists = fs::exists(fs::symlink_status(target));
  if (exists && !force)
    throw InputError(
        fmt::format("output folder {} exists; refusing to overwrite it (use --force to replace it)", target.string()));
  // The staging folder is made by mkdtemp (atomic, never an existing path or a planted symlink).
  std::string tmpl = (out / fmt::format(".{}.tmp-XXXXXX", fw.name)).string();
  if (!::mkdtemp(tmpl.data()))
    throw InputError(fmt::format("cannot create a staging folder in {}: {}", out.string(), std::strerror(errno)));
  fs::path tmp(tmpl);
  try {
    for (const auto& f : fw.files) write_text(tmp / f.path, f.content);
    fs::permissions(tmp, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec | fs::perms::others_read |
                             fs::perms::others_exec);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  if (exists) {
    fs::path old = unique_sibling(out, fw.name, "old");
    fs::rename(target, old, ec);
    if (ec) {
      fs::remove_all(tmp, ec);
      throw InputError(fmt::format("cannot replace {}", target.string()));
    }
    fs::rename(tmp, target, ec);
    if (ec) {
      fs::rename(old, target, ec);  // put the old one back
      fs::remove_all(tmp, ec);
      throw InputError(fmt::format("cannot replace {}", target.string()));
    }
    fs::remove_all(old, ec);
  } else {
    fs::rename(tmp, target, ec);
    if (ec) {
      fs::remove_all(tmp, ec);
      throw InputError(fmt::format("cannot create {}: {}", target.string(), ec.message()));
    }
  }
  return target.string();
}

std::vector<Difference> check_firmware(const Firmware& fw, const std::string& dir) {
  fs::path d(dir);
  if (!fs::is_directory(d)) throw InputError(fmt::format("--check {}: no such folder", dir));
  if (!fs::exists(d / (fw.name + ".ino")) && fs::is_directory(d / fw.name)) d /= fw.name;
  std::vector<Difference> diffs;
  std::set<std::string> expected;
  for (const auto& f : fw.files) {
    expected.insert(f.path);
    fs::path p = d / f.path;
    if (!fs::is_regular_file(p))
      diffs.push_back({f.path, "missing"});
    else if (read_text(p) != f.content)
      diffs.push_back({f.path, "differs"});
  }
  std::vector<std::string> extra;
  for (const auto& e : fs::recursive_directory_iterator(d)) {
    if (!e.is_regular_file()) continue;
    std::string rel = fs::relative(e.path(), d).generic_string();
    if (!expected.count(rel) && !is_build_output(rel)) extra.push_back(rel);
  }
  std::sort(extra.begin(), extra.end());
  for (auto& x : extra) diffs.push_back({x, "unexpected"});
  return diffs;
}

}  // namespace wncs::codegen
