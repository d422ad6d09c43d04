#include "wncs/core/number.hpp"

#include <cmath>
#include <stdexcept>

namespace wncs {

std::optional<double> parse_finite(const std::string& s) {
  std::size_t pos = 0;
  double v = 0;
  try {
    v = std::stod(s, &pos);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (pos == 0 || pos != s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<double> parse_duration(const std::string& s) {
  struct Unit {
    const char* suffix;
    double divisor;  ///< seconds = value / divisor: a division by 1000 rounds 20 / 1000 to the double 0.02
  };
  // Longest suffix first: "ms" and "us" before "s".
  for (const Unit u : {Unit{"ms", 1e3}, Unit{"us", 1e6}, Unit{"s", 1.0}}) {
    const std::string suf(u.suffix);
    if (s.size() > suf.size() && s.compare(s.size() - suf.size(), suf.size(), suf) == 0) {
      std::string body = s.substr(0, s.size() - suf.size());
      while (!body.empty() && body.back() == ' ') body.pop_back();
      auto v = parse_finite(body);
      if (!v) return std::nullopt;
      return *v / u.divisor;
    }
  }
  return parse_finite(s);
}

}  // namespace wncs
