#include "wncs/core/config.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "wncs/core/error.hpp"
#include "wncs/core/number.hpp"
#include "wncs/core/text.hpp"

namespace wncs {

namespace {
// Generated at build time from examples/paper.toml (see lib/core/CMakeLists.txt).
#include "paper_toml.inc"

std::string fmt_num(double v) { return fmt::format("{:.6g}", v); }

/// toml++ builds and destroys nested tables and arrays recursively: a header `[a.a. ... .a]` with 100,000 parts
/// overflowed the stack in every command. The raw text is checked first, in one linear pass that skips strings
/// and comments: at most kMaxKeyParts parts in a dotted key or table header, kMaxNesting open brackets and braces,
/// and kMaxKeys keys in the file. A system file needs a handful of each.
constexpr int kMaxKeyParts = 16;
constexpr std::size_t kMaxNesting = 16;
constexpr long kMaxKeys = 100000;

void check_toml_shape(std::string_view s, const std::string& source) {
  int line = 1, dots = 0;
  long keys = 0;
  std::string open;       // the open brackets: 'h' a table header, '[' an array, '{' an inline table
  bool in_value = false;  // after '=' (or inside an array): dots there belong to numbers (1.5) and times
  auto fail = [&](const std::string& what) { throw InputError(fmt::format("{}:{}: {}", echo(source), line, what)); };
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n; ++i) {
    const char c = s[i];
    if (c == '\n') {
      ++line;
      if (open.empty()) in_value = false;  // a key = value line ends here (an array value may span lines)
      dots = 0;
    } else if (c == '#') {  // a comment, to the end of the line
      while (i + 1 < n && s[i + 1] != '\n') ++i;
    } else if (c == '"' || c == '\'') {  // a basic or literal string, one-line or multi-line (three quotes)
      const bool multi = i + 2 < n && s[i + 1] == c && s[i + 2] == c;
      for (i += multi ? 3 : 1; i < n; ++i) {
        if (s[i] == '\n') {
          if (!multi) break;  // unterminated: toml++ reports it
          ++line;
        } else if (c == '"' && s[i] == '\\') {
          if (i + 1 < n && s[i + 1] == '\n') ++line;
          ++i;
        } else if (s[i] == c && (!multi || (i + 2 < n && s[i + 1] == c && s[i + 2] == c))) {
          if (multi) i += 2;
          break;
        }
      }
      if (i < n && s[i] == '\n') --i;  // the newline is counted by the outer loop
    } else if (c == '.') {
      const bool key = open.empty() ? !in_value : open.back() == 'h' || (open.back() == '{' && !in_value);
      if (key && ++dots >= kMaxKeyParts)
        fail(fmt::format("a key or table header has more than {} dotted parts; a system file nests a few tables",
                         kMaxKeyParts));
    } else if (c == '[' || c == '{') {
      if (open.size() >= kMaxNesting)
        fail(fmt::format("more than {} nested brackets or braces; a system file nests a few tables and arrays",
                         kMaxNesting));
      const bool header = c == '[' && !in_value && (open.empty() || open.back() == 'h');
      open.push_back(header ? 'h' : c);
      in_value = c == '[' && !header;
      dots = 0;
    } else if (c == ']' || c == '}') {
      if (!open.empty()) {
        const char was = open.back();
        open.pop_back();
        in_value = was != 'h';  // an array or inline table was the value of a key
      }
      dots = 0;
    } else if (c == '=') {
      if (++keys > kMaxKeys) fail(fmt::format("more than {} keys; a system file is a short text file", kMaxKeys));
      in_value = true;
      dots = 0;
    } else if (c == ',') {
      if (!open.empty() && open.back() == '{') in_value = false;  // the next key of an inline table
      dots = 0;
    }
  }
}
}  // namespace

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Range::describe() const {
  const bool has_lo = lo > -1e307, has_hi = hi < 1e307;
  if (has_lo && has_hi)
    return fmt::format("must be in {}{}, {}{}", lo_open ? "(" : "[", fmt_num(lo), fmt_num(hi), hi_open ? ")" : "]");
  if (has_lo) return fmt::format("must be {} {}", lo_open ? ">" : ">=", fmt_num(lo));
  if (has_hi) return fmt::format("must be {} {}", hi_open ? "<" : "<=", fmt_num(hi));
  return "must be a finite number";
}

void require_in_range(std::string_view name, double v, const Range& r, std::string_view where) {
  if (r.contains(v)) return;
  throw InputError(fmt::format("{} {}, got {}{}", name, r.describe(), fmt_num(v), where));
}

struct Config::Impl {
  toml::table root;
  std::string source;
};

Config::Config(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Config::Config(const Config& o) : impl_(std::make_unique<Impl>(*o.impl_)) {}
Config& Config::operator=(const Config& o) {
  if (this != &o) impl_ = std::make_unique<Impl>(*o.impl_);
  return *this;
}
Config::Config(Config&&) noexcept = default;
Config& Config::operator=(Config&&) noexcept = default;
Config::~Config() = default;

Config Config::from_string(std::string_view text, std::string source) {
  auto impl = std::make_unique<Impl>();
  impl->source = std::move(source);
  bool blank = true;
  for (char ch : text)
    if (!std::isspace(static_cast<unsigned char>(ch))) blank = false;
  if (blank) throw InputError(fmt::format("{}: the system file is empty", echo(impl->source)));
  check_toml_shape(text, impl->source);
  try {
    impl->root = toml::parse(text, impl->source);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: malformed TOML: {}", echo(impl->source), e.source().begin.line,
                                 e.source().begin.column, echo(e.description(), 200)));
  }
  return Config(std::move(impl));
}

Config Config::from_file(const std::string& path) {
  // A system file is small: read at most kMaxSystemFile bytes (so --config /dev/zero cannot exhaust
  // memory), and say what the path is when it is not a regular file.
  constexpr std::size_t kMaxSystemFile = 4u << 20;
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(st))
    throw InputError(fmt::format("cannot read system file '{}': Is a directory", echo(path)));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("cannot open system file '{}': {}", echo(path), std::strerror(errno)));
  std::string text;
  char buf[65536];
  while (in) {
    in.read(buf, sizeof buf);
    text.append(buf, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxSystemFile)
      throw InputError(fmt::format("system file '{}' is larger than {} MB; a system file is a short text file",
                                   echo(path), kMaxSystemFile >> 20));
  }
  if (in.bad()) throw InputError(fmt::format("cannot read system file '{}'", echo(path)));
  if (text.find('\0') != std::string::npos)
    throw InputError(fmt::format("system file '{}' holds NUL bytes: it is not a text file", echo(path)));
  return from_string(text, path);
}

std::string_view Config::builtin_default_text() { return kPaperToml; }

Config Config::builtin_default() { return from_string(kPaperToml, "built-in paper system"); }

const std::string& Config::source() const { return impl_->source; }

namespace {
const toml::node* find(const toml::table& root, std::string_view key) { return root.at_path(key).node(); }
}  // namespace

bool Config::has(std::string_view key) const { return find(impl_->root, key) != nullptr; }

std::string Config::where(std::string_view key) const {
  const toml::node* n = find(impl_->root, key);
  if (n && n->source().begin.line > 0) return fmt::format(" (in {}:{})", echo(impl_->source), n->source().begin.line);
  return fmt::format(" (in {})", echo(impl_->source));
}

void Config::fail(std::string_view key, std::string_view message) const {
  throw InputError(fmt::format("{} {}{}", key, message, where(key)));
}

namespace {
double as_number(const Config& cfg, std::string_view key, const toml::node& n) {
  if (auto v = n.as_floating_point()) return v->get();
  if (auto v = n.as_integer()) return static_cast<double>(v->get());
  cfg.fail(key,
           fmt::format("must be a number, got a {}", toml::impl::node_type_friendly_names[static_cast<int>(n.type())]));
}
}  // namespace

std::optional<double> Config::number_opt(std::string_view key, const Range& r) const {
  const toml::node* n = find(impl_->root, key);
  if (!n) return std::nullopt;
  double v = as_number(*this, key, *n);
  if (!r.contains(v)) fail(key, fmt::format("{}, got {}", r.describe(), fmt_num(v)));
  return v;
}

std::optional<double> Config::duration_opt(std::string_view key, const Range& r) const {
  const toml::node* n = find(impl_->root, key);
  if (!n) return std::nullopt;
  double v = 0;
  if (auto str = n->as_string()) {
    auto d = parse_duration(str->get());
    if (!d)
      fail(key, fmt::format("must be a duration: seconds, or a number with a unit s, ms or us (\"20ms\"), got "
                            "'{}'",
                            echo(str->get())));
    v = *d;
  } else if (n->is_number()) {
    v = as_number(*this, key, *n);
  } else {
    fail(key, "must be a duration: seconds, or a string with a unit s, ms or us (\"20ms\")");
  }
  if (!r.contains(v)) fail(key, fmt::format("{} s, got {} s", r.describe(), fmt_num(v)));
  return v;
}

double Config::duration(std::string_view key, double fallback, const Range& r) const {
  return duration_opt(key, r).value_or(fallback);
}

double Config::number(std::string_view key, double fallback, const Range& r) const {
  return number_opt(key, r).value_or(fallback);
}

long long Config::integer(std::string_view key, long long fallback, const Range& r) const {
  const toml::node* n = find(impl_->root, key);
  if (!n) return fallback;
  double v = as_number(*this, key, *n);
  if (v != std::floor(v)) fail(key, fmt::format("must be a whole number, got {}", fmt_num(v)));
  if (!r.contains(v)) fail(key, fmt::format("{}, got {}", r.describe(), fmt_num(v)));
  // A double holds every whole number up to 2^53 exactly; beyond that (and far beyond, where the
  // conversion to long long is undefined) the value is refused rather than rounded or wrapped.
  constexpr double kExact = 9007199254740992.0;  // 2^53
  if (std::fabs(v) > kExact)
    fail(key, fmt::format("must be a whole number of magnitude at most 2^53, got {}", fmt_num(v)));
  return static_cast<long long>(v);
}

bool Config::boolean(std::string_view key, bool fallback) const {
  const toml::node* n = find(impl_->root, key);
  if (!n) return fallback;
  if (auto v = n->as_boolean()) return v->get();
  fail(key, "must be true or false");
}

std::optional<std::string> Config::string_opt(std::string_view key) const {
  const toml::node* n = find(impl_->root, key);
  if (!n) return std::nullopt;
  if (auto v = n->as_string()) return v->get();
  fail(key, "must be a string");
}

std::string Config::string(std::string_view key, std::string fallback) const {
  return string_opt(key).value_or(std::move(fallback));
}

namespace {
std::vector<double> as_vector(const Config& cfg, std::string_view key, const toml::node& n) {
  const toml::array* a = n.as_array();
  if (!a) cfg.fail(key, "must be an array of numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    double v;
    if (auto f = e.as_floating_point())
      v = f->get();
    else if (auto k = e.as_integer())
      v = static_cast<double>(k->get());
    else
      cfg.fail(key, fmt::format("must be an array of numbers (element {} is not a number)", i + 1));
    if (!std::isfinite(v)) cfg.fail(key, fmt::format("must hold finite numbers (element {} is {})", i + 1, v));
    out.push_back(v);
  }
  return out;
}

std::vector<std::vector<double>> as_matrix(const Config& cfg, std::string_view key, const toml::node& n) {
  const toml::array* a = n.as_array();
  if (!a || a->empty()) cfg.fail(key, "must be a non-empty matrix written as an array of rows, e.g. [[1, 0], [0, 1]]");
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 0; i < a->size(); ++i) {
    if (!a->get(i)->is_array()) cfg.fail(key, "must be a matrix written as an array of rows, e.g. [[1, 0], [0, 1]]");
    rows.push_back(as_vector(cfg, key, *a->get(i)));
    if (rows.back().size() != rows.front().size())
      cfg.fail(key, fmt::format("has rows of different lengths ({} and {})", rows.front().size(), rows.back().size()));
  }
  if (rows.front().empty()) cfg.fail(key, "must have at least one column");
  return rows;
}
}  // namespace

std::optional<std::vector<double>> Config::numbers(std::string_view key) const {
  const toml::node* n = find(impl_->root, key);
  if (!n) return std::nullopt;
  return as_vector(*this, key, *n);
}

std::optional<std::vector<std::vector<double>>> Config::matrix(std::string_view key) const {
  const toml::node* n = find(impl_->root, key);
  if (!n) return std::nullopt;
  return as_matrix(*this, key, *n);
}

std::optional<std::vector<std::vector<std::vector<double>>>> Config::matrices(std::string_view key) const {
  const toml::node* n = find(impl_->root, key);
  if (!n) return std::nullopt;
  const toml::array* a = n->as_array();
  if (!a) fail(key, "must be an array of matrices, e.g. [ [[1, 0], [0, 1]] ]");
  std::vector<std::vector<std::vector<double>>> out;
  for (std::size_t i = 0; i < a->size(); ++i) out.push_back(as_matrix(*this, key, *a->get(i)));
  return out;
}

std::vector<std::string> Config::keys(std::string_view table) const {
  const toml::node* n = find(impl_->root, table);
  std::vector<std::string> out;
  if (!n) return out;
  const toml::table* t = n->as_table();
  if (!t) fail(table, "must be a table");
  for (auto&& [k, v] : *t) out.emplace_back(k.str());
  return out;
}

void Config::require_known_keys(std::string_view table, const std::vector<std::string>& allowed) const {
  for (const auto& k : keys(table)) {
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == k;
    if (!ok) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      std::string full = fmt::format("{}.{}", table, k);
      throw InputError(fmt::format("unknown key '{}' in [{}]{}; known keys: {}", k, table, where(full), list));
    }
  }
}

void Config::require_known_tables(const std::vector<std::string>& allowed) const {
  for (auto&& [k, v] : impl_->root) {
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == k.str();
    if (!ok) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(fmt::format("unknown table or key '{}'{}; known: {}", k.str(), where(k.str()), list));
    }
  }
}

}  // namespace wncs
