#pragma once
/// @file config.hpp
/// The system description file (TOML; docs/system-file.md). Config is a read-only view of one parsed
/// file that every module reads its own section from. Accessors take dotted keys ("controller.kp");
/// a missing key yields the default, a wrong type or a value outside its range throws InputError
/// naming the key, the file and line, and the constraint ("controller.kp must be > 0, got -1
/// (in sys.toml:7)"). toml++ stays behind this interface so that only one translation unit parses TOML.
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace wncs {

/// An allowed interval for a number, with its wording for error messages.
struct Range {
  double lo = -1e308;
  double hi = 1e308;
  bool lo_open = false;  ///< true: value must be > lo; false: >= lo
  bool hi_open = false;
  static Range any() { return {}; }
  static Range positive() { return {0.0, 1e308, true, false}; }
  static Range non_negative() { return {0.0, 1e308, false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  bool contains(double v) const;
  /// "must be > 0", "must be in [0, 1]" ...
  std::string describe() const;
};

/// Throw InputError if v is NaN/inf or outside r: "<name> must be ..., got <v><where>".
void require_in_range(std::string_view name, double v, const Range& r, std::string_view where = {});

class Config {
 public:
  /// Parse a TOML file. Throws InputError for an unreadable, empty or malformed file (with line).
  static Config from_file(const std::string& path);
  /// Parse TOML text; `source` names it in messages.
  static Config from_string(std::string_view text, std::string source);
  /// The built-in default: the paper's system (examples/paper.toml, compiled in).
  static Config builtin_default();
  /// The text of the built-in default file.
  static std::string_view builtin_default_text();

  Config(const Config&);
  Config& operator=(const Config&);
  Config(Config&&) noexcept;
  Config& operator=(Config&&) noexcept;
  ~Config();

  /// Where the file came from ("sys.toml" or "built-in paper system").
  const std::string& source() const;
  bool has(std::string_view key) const;
  /// " (in sys.toml:12)" for a present key, " (in sys.toml)" otherwise.
  std::string where(std::string_view key) const;

  double number(std::string_view key, double fallback, const Range& r = Range::any()) const;
  std::optional<double> number_opt(std::string_view key, const Range& r = Range::any()) const;
  /// A duration in seconds: a number (seconds) or a string with a unit, "20ms", "0.02s", "500us"
  /// (parse_duration in number.hpp). The range applies to the value in seconds.
  double duration(std::string_view key, double fallback, const Range& r = Range::non_negative()) const;
  std::optional<double> duration_opt(std::string_view key, const Range& r = Range::non_negative()) const;
  /// Integer-valued key (TOML integer, or a float with integral value).
  long long integer(std::string_view key, long long fallback, const Range& r = Range::any()) const;
  bool boolean(std::string_view key, bool fallback) const;
  std::string string(std::string_view key, std::string fallback) const;
  std::optional<std::string> string_opt(std::string_view key) const;
  /// A flat array of numbers; nullopt when absent. Every element must be finite.
  std::optional<std::vector<double>> numbers(std::string_view key) const;
  /// A matrix written as an array of rows; rows must have equal length.
  std::optional<std::vector<std::vector<double>>> matrix(std::string_view key) const;
  /// An array of matrices.
  std::optional<std::vector<std::vector<std::vector<double>>>> matrices(std::string_view key) const;
  /// Names of the keys directly below a table ("approx.series" -> {"mine", ...}); empty if absent.
  std::vector<std::string> keys(std::string_view table) const;
  /// Throw InputError for any key of `table` not in `allowed` (catches typos such as "kpp").
  void require_known_keys(std::string_view table, const std::vector<std::string>& allowed) const;
  /// Throw InputError for any top-level table not in `allowed`.
  void require_known_tables(const std::vector<std::string>& allowed) const;

  /// Render a key's location for a message: " (in [controller] of sys.toml:12)".
  [[noreturn]] void fail(std::string_view key, std::string_view message) const;

 private:
  struct Impl;
  explicit Config(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace wncs
