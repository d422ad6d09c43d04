#pragma once
/// @file number.hpp
/// Reading one number from text, the one way every command and file reader does it.
#include <optional>
#include <string>

namespace wncs {

/// The whole of `s` as a finite double (std::stod syntax: decimal or hex, leading blanks allowed);
/// nullopt for an empty string, trailing characters, inf, nan or out of range.
std::optional<double> parse_finite(const std::string& s);

/// A duration in seconds: a finite number with an optional unit suffix s, ms or us ("20ms", "0.02s",
/// "500us", "0.02"; no suffix means seconds). nullopt for anything else. The one parser every duration
/// option and system-file key uses.
std::optional<double> parse_duration(const std::string& s);

}  // namespace wncs
