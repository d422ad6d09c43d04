#pragma once
// A flag's value when it was given, for the commands that hand their flags to a library's request (lib/loop and
// lib/tune request.hpp: analyze loop, design pi); nullopt when the flag is absent. A malformed number or duration
// is a usage error naming the flag.
#include <fmt/format.h>

#include <optional>
#include <string>

#include "common.hpp"

namespace wncs::cli {

inline std::optional<std::string> flag_text(const po::variables_map& vm, const char* flag) {
  return vm.count(flag) ? std::optional<std::string>(vm[flag].as<std::string>()) : std::nullopt;
}
inline std::optional<double> flag_number(const po::variables_map& vm, const char* flag) {
  return vm.count(flag) ? std::optional<double>(parse_number(vm[flag].as<std::string>(), fmt::format("--{}", flag)))
                        : std::nullopt;
}
/// Seconds, or a number with a unit (60ms).
inline std::optional<double> flag_seconds(const po::variables_map& vm, const char* flag) {
  return vm.count(flag) ? std::optional<double>(parse_duration(vm[flag].as<std::string>(), fmt::format("--{}", flag)))
                        : std::nullopt;
}
inline std::optional<int> flag_int(const po::variables_map& vm, const char* flag) {
  return vm.count(flag) ? std::optional<int>(vm[flag].as<int>()) : std::nullopt;
}

}  // namespace wncs::cli
