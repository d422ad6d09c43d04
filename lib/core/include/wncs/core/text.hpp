#pragma once
/// @file text.hpp
/// Echoing user input in messages: at most `max` characters, control characters escaped, so a
/// hostile or binary value keeps a message on one readable line.
#include <cstddef>
#include <string>
#include <string_view>

namespace wncs {

/// `s` with control characters and DEL written as \n, \t, \r or \xHH and, when longer than `max`
/// characters, cut with "..." appended.
std::string echo(std::string_view s, std::size_t max = 80);

}  // namespace wncs
