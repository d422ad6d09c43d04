// The network model of a design: delay specs (parse, validate, describe). Moved from lib/sim/src/network.cpp.
#include "wncs/design/network.hpp"

#include <fmt/format.h>

#include <algorithm>

#include <cmath>
#include <fstream>
#include <sstream>

#include "wncs/core/error.hpp"
#include "wncs/core/number.hpp"

namespace wncs::design {

namespace {

std::vector<std::string> split(std::string_view s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  out.push_back(cur);
  return out;
}

double to_number(const std::string& s, std::string_view what, std::string_view spec) {
  auto v = parse_finite(s);
  if (!v) throw InputError(fmt::format("{} '{}': '{}' is not a finite number", what, spec, s));
  return *v;
}

/// A delay of a --delay spec: seconds, or with a unit ("30ms"); wncs/core/number.hpp parse_duration.
double to_duration(const std::string& s, std::string_view what, std::string_view spec) {
  auto v = parse_duration(s);
  if (!v)
    throw InputError(fmt::format(
        "{} '{}': '{}' is not a finite number of seconds (nor a duration with a unit s, ms, us)", what, spec, s));
  return *v;
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t')) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
  return s.substr(i);
}

void read_trace(NetworkOptions& opt, const std::string& path, std::string_view what) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot read delay trace '{}'", what, path));
  std::string line;
  int lineno = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++lineno;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != "forward,backward")
        throw InputError(fmt::format("delay trace {}:{}: header must be 'forward,backward' (seconds), got '{}'", path,
                                     lineno, line));
      header = true;
      continue;
    }
    auto f = split(line, ',');
    if (f.size() != 2)
      throw InputError(
          fmt::format("delay trace {}:{}: expected 2 fields forward,backward, got '{}'", path, lineno, line));
    std::string where = fmt::format("delay trace {}:{}", path, lineno);
    double a = to_number(trim(f[0]), where, line), b = to_number(trim(f[1]), where, line);
    if (a < 0 || b < 0) throw InputError(fmt::format("{}: delays must be >= 0, got '{}'", where, line));
    opt.trace_forward.push_back(a);
    opt.trace_backward.push_back(b);
  }
  if (opt.trace_forward.empty()) throw InputError(fmt::format("delay trace '{}' has no rows", path));
  opt.trace_source = path;
}

}  // namespace

NetworkOptions parse_delay_spec(std::string_view spec, NetworkOptions opt, std::string_view what) {
  auto parts = split(spec, ':');
  const std::string& kind = parts[0];
  auto want = [&](std::size_t n, const char* form) {
    if (parts.size() != n) throw InputError(fmt::format("{} must be {}, got '{}'", what, form, spec));
  };
  if (kind == "uniform") {
    want(3, "uniform:MIN:MAX (round-trip delay bounds in s)");
    opt.model = DelayModel::uniform;
    opt.rtt_min = to_duration(parts[1], what, spec);
    opt.rtt_max = to_duration(parts[2], what, spec);
  } else if (kind == "constant") {
    want(2, "constant:RTT (s)");
    opt.model = DelayModel::constant;
    opt.rtt_min = opt.rtt_max = to_duration(parts[1], what, spec);
  } else if (kind == "bursty") {
    want(4, "bursty:MIN:MAX:BURST_MAX (s)");
    opt.model = DelayModel::bursty;
    opt.rtt_min = to_duration(parts[1], what, spec);
    opt.rtt_max = to_duration(parts[2], what, spec);
    opt.burst_max = to_duration(parts[3], what, spec);
  } else if (kind == "trace") {
    if (parts.size() < 2 || spec.size() <= 6)
      throw InputError(fmt::format("{} must be trace:FILE, got '{}'", what, spec));
    opt.model = DelayModel::trace;
    opt.trace_forward.clear();
    opt.trace_backward.clear();
    read_trace(opt, std::string(spec.substr(6)), what);
  } else {
    throw InputError(fmt::format(
        "{} must be uniform:MIN:MAX, constant:RTT, bursty:MIN:MAX:BURST_MAX or trace:FILE, got '{}'", what, spec));
  }
  if (opt.model != DelayModel::trace) {
    if (opt.rtt_min < 0)
      throw InputError(fmt::format("{}: delays must be >= 0, got {} in '{}'", what, opt.rtt_min, spec));
    if (opt.rtt_min > opt.rtt_max)
      throw InputError(
          fmt::format("{}: MIN must be <= MAX, got {} > {} in '{}'", what, opt.rtt_min, opt.rtt_max, spec));
    if (opt.model == DelayModel::bursty && opt.burst_max < opt.rtt_max)
      throw InputError(
          fmt::format("{}: BURST_MAX must be >= MAX, got {} < {} in '{}'", what, opt.burst_max, opt.rtt_max, spec));
    if (opt.rtt_max > 3600)
      throw InputError(fmt::format("{}: delays must be <= 3600 s, got {} in '{}'", what, opt.rtt_max, spec));
    if (opt.model == DelayModel::bursty && opt.burst_max > 3600)
      throw InputError(fmt::format("{}: BURST_MAX must be <= 3600 s, got {} in '{}'", what, opt.burst_max, spec));
  }
  return opt;
}

void validate(const NetworkOptions& o) {
  auto bad = [](const std::string& m) { throw InputError(m); };
  if (!std::isfinite(o.rtt_min) || o.rtt_min < 0) bad(fmt::format("network rtt_min must be >= 0, got {}", o.rtt_min));
  if (!std::isfinite(o.rtt_max) || o.rtt_max < o.rtt_min)
    bad(fmt::format("network rtt_max must be >= rtt_min ({}), got {}", o.rtt_min, o.rtt_max));
  if (!(o.loss >= 0 && o.loss <= 1)) bad(fmt::format("loss must be in [0, 1], got {}", o.loss));
  if (!(o.duplicate >= 0 && o.duplicate <= 1)) bad(fmt::format("duplicate must be in [0, 1], got {}", o.duplicate));
  if (o.model == DelayModel::bursty) {
    if (!(o.burst_max >= o.rtt_max))
      bad(fmt::format("bursty BURST_MAX must be >= MAX ({}), got {}", o.rtt_max, o.burst_max));
    if (!(o.p_good_to_bad >= 0 && o.p_good_to_bad <= 1)) bad("bursty p_good_to_bad must be in [0, 1]");
    if (!(o.p_bad_to_good > 0 && o.p_bad_to_good <= 1)) bad("bursty p_bad_to_good must be in (0, 1]");
  }
  if (o.model == DelayModel::trace) {
    if (o.trace_forward.empty() || o.trace_forward.size() != o.trace_backward.size())
      bad("delay trace must have at least one row of forward,backward");
    for (std::size_t i = 0; i < o.trace_forward.size(); ++i)
      if (!(o.trace_forward[i] >= 0) || !(o.trace_backward[i] >= 0) || !std::isfinite(o.trace_forward[i]) ||
          !std::isfinite(o.trace_backward[i]))
        bad(fmt::format("delay trace row {} must hold finite delays >= 0", i + 1));
  }
}

std::string describe(const NetworkOptions& o) {
  switch (o.model) {
    case DelayModel::constant: return fmt::format("constant:{}", o.rtt_min);
    case DelayModel::uniform: return fmt::format("uniform:{}:{}", o.rtt_min, o.rtt_max);
    case DelayModel::bursty: return fmt::format("bursty:{}:{}:{}", o.rtt_min, o.rtt_max, o.burst_max);
    case DelayModel::trace: return fmt::format("trace:{}", o.trace_source);
  }
  return "?";
}

std::optional<std::string> implausible_delays(const NetworkOptions& opt, double T, double slowest_tc) {
  double rtt_min = opt.rtt_min;
  if (opt.model == DelayModel::trace) {
    rtt_min = 1e308;
    for (std::size_t i = 0; i < opt.trace_forward.size() && i < opt.trace_backward.size(); ++i)
      rtt_min = std::min(rtt_min, opt.trace_forward[i] + opt.trace_backward[i]);
    if (opt.trace_forward.empty()) return std::nullopt;
  }
  if (!(T > 0) || !(rtt_min >= 1000 * T) || !(rtt_min >= 100 * slowest_tc)) return std::nullopt;
  return fmt::format(
      "the smallest round trip is {:g} s, {:g} sampling periods and {:g} times the plant's slowest time "
      "constant ({:.3g} s): delays are in seconds (write 30ms or 0.03 for 30 milliseconds)",
      rtt_min, rtt_min / T, slowest_tc > 0 ? rtt_min / slowest_tc : 0.0, slowest_tc);
}

}  // namespace wncs::design
