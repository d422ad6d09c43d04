#pragma once
/// @file number.hpp
/// Reading one number from text, the one way every command and file reader does it.
#include <optional>
#include <string>

namespace wncs {

/// The whole of `s` as a finite double (std::stod syntax: decimal or hex, leading blanks allowed);
/// nullopt for an empty string, trailing characters, inf, nan or out of range.
std::optional<double> parse_finite(const std::string& s);

}  // namespace wncs
