#include "wncs/core/text.hpp"

#include <fmt/format.h>

namespace wncs {

std::string echo(std::string_view s, std::size_t max) {
  std::string out;
  std::size_t shown = 0;
  for (char ch : s) {
    if (shown >= max) return out + "...";
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\n')
      out += "\\n";
    else if (c == '\t')
      out += "\\t";
    else if (c == '\r')
      out += "\\r";
    else if (c < 0x20 || c == 0x7f)
      out += fmt::format("\\x{:02x}", c);
    else
      out += ch;
    ++shown;
  }
  return out;
}

}  // namespace wncs
