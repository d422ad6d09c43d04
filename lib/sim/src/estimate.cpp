#include "wncs/sim/estimate.hpp"

#include "wncs/core/number.hpp"
#include "wncs/core/sampling.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "wncs/core/error.hpp"
#include "wncs/core/text.hpp"
#include "wncs/runtime/controller.h"

namespace wncs::sim {

namespace {
std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t')) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
  return s.substr(i);
}
const char* unit_name(TimeUnit u) { return u == TimeUnit::ms ? "ms" : "s"; }
}  // namespace

TimeUnit time_unit_from_name(const std::string& name) {
  if (name == "s") return TimeUnit::s;
  if (name == "ms") return TimeUnit::ms;
  throw InputError(fmt::format("time unit must be s or ms, got '{}'", echo(name)));
}

EventLog parse_event_log(const std::string& text, const std::string& source, std::optional<TimeUnit> unit) {
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  bool header = false;
  EventLog log;
  log.unit = unit.value_or(TimeUnit::s);
  std::vector<TraceEvent>& out = log.events;
  double last_t = 0, last_raw = 0;
  // A log longer than the runtime's 32-bit microsecond clock (2^32 us = 4294.967296 s, 71.6 min) is read
  // whole: its times may run on past it (as `wncs capture` and `simulate --events` write them), or restart
  // from 0 where a logger wrote the wrapped clock; a step back of more than half the clock's period is that
  // wrap, unwrapped by adding the period. Any other step back is out of order.
  auto scale = [&] { return log.unit == TimeUnit::ms ? 1000.0 : 1.0; };  // the header sets the unit
  double offset = 0;
  auto bound = [&] { return 1e9 * scale(); };  // 31.7 years: far inside llround's range in us
  while (std::getline(in, line)) {
    ++lineno;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    auto where = [&] { return fmt::format("{}:{}", source, lineno); };
    if (!header) {
      std::optional<TimeUnit> named;
      if (line == "t_ms,event,seq")
        named = TimeUnit::ms;
      else if (line == "t_s,event,seq")
        named = TimeUnit::s;
      else if (line != "t,event,seq")
        throw InputError(
            fmt::format("{}: header must be 't,event,seq' or 't_s,event,seq' (t in seconds) or 't_ms,event,seq' (t in "
                        "ms), got '{}'",
                        where(), echo(line)));
      if (named && unit && *named != *unit)
        throw InputError(fmt::format("{}: the header names the time unit {} but the time unit {} was asked for",
                                     where(), unit_name(*named), unit_name(*unit)));
      if (named) log.unit = *named;
      header = true;
      continue;
    }
    std::vector<std::string> f;
    std::string cur;
    for (char c : line) {
      if (c == ',') {
        f.push_back(trim(cur));
        cur.clear();
      } else {
        cur.push_back(c);
      }
    }
    f.push_back(trim(cur));
    if (f.size() == 2) f.push_back("");
    if (f.size() != 3)
      throw InputError(fmt::format("{}: expected 3 fields t,event,seq, got '{}'", where(), echo(line)));
    TraceEvent e;
    e.line = lineno;
    const char* u = unit_name(log.unit);
    auto t = parse_finite(f[0]);
    if (!t) throw InputError(fmt::format("{}: t must be a finite number of {}, got '{}'", where(), u, echo(f[0])));
    if (*t < 0) throw InputError(fmt::format("{}: t must be >= 0 {}, got {}", where(), u, *t));
    if (*t > bound()) throw InputError(fmt::format("{}: t must be <= {:g} {}, got {}", where(), bound(), u, *t));
    if (!out.empty() && *t < last_raw) {
      const double wrap = 4294.967296 * scale();
      if (last_raw - *t > wrap / 2 && last_raw <= wrap) {
        offset += wrap;  // the 32-bit us clock wrapped
      } else {
        throw InputError(fmt::format("{}: events must be in time order, t = {} after {} {}", where(), *t, last_raw, u));
      }
    }
    last_raw = *t;
    last_t = *t + offset;
    e.t = log.unit == TimeUnit::ms ? last_t / 1000.0 : last_t;
    if (f[1] == "send")
      e.kind = EventKind::send;
    else if (f[1] == "recv")
      e.kind = EventKind::recv;
    else if (f[1] == "tick")
      e.kind = EventKind::tick;
    else
      throw InputError(fmt::format("{}: event must be send, recv or tick, got '{}'", where(), echo(f[1])));
    if (!f[2].empty() && f[2] != "-1") {
      long v = -1;
      std::size_t pos = 0;
      try {
        v = std::stol(f[2], &pos);
      } catch (const std::exception&) {
        pos = 0;
      }
      if (pos != f[2].size() || v < 0 || v > 65534)
        throw InputError(
            fmt::format("{}: seq must be an integer in [0, 65534] (or empty for none), got '{}'", where(), echo(f[2])));
      e.seq = v;
    }
    if (e.kind == EventKind::send && e.seq < 0) throw InputError(fmt::format("{}: a send needs its seq", where()));
    out.push_back(e);
  }
  if (!header)
    throw InputError(fmt::format("{}: empty event log (expected header 't,event,seq' or 't_ms,event,seq')", source));
  return log;
}

EventLog read_event_log(const std::string& path, std::optional<TimeUnit> unit) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("cannot read event log '{}'", echo(path)));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_event_log(ss.str(), path, unit);
}

std::optional<std::string> check_tick_spacing(const EventLog& log, double T) {
  std::vector<double> dt;
  double prev = -1;
  for (const auto& e : log.events) {
    if (e.kind != EventKind::tick) continue;
    if (prev >= 0) dt.push_back(e.t - prev);
    prev = e.t;
  }
  if (dt.empty() || !(T > 0)) return std::nullopt;
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  const double median = dt[dt.size() / 2];
  if (!(median > 0)) return std::nullopt;
  const double ratio = median / T;
  if (ratio >= 100)
    return fmt::format(
        "the ticks are {:g} s apart (median), {:g} times the sampling period T = {:g} s: a time column "
        "in ms read as seconds? (name the column t_ms, or pass --time-unit ms)",
        median, ratio, T);
  if (ratio <= 0.01)
    return fmt::format(
        "the ticks are {:g} s apart (median) but the sampling period T is {:g} s, {:g} times more: T typed "
        "in ms? (T is in seconds; write --T {:g}ms)",
        median, T, 1 / ratio, T);
  return std::nullopt;
}

std::vector<TickEstimate> replay_estimator(const std::vector<TraceEvent>& events, double T, double tm_initial) {
  if (!sampling_period_range().contains(T))
    throw InputError(fmt::format("sampling period T {} s, got {} s", sampling_period_range().describe(), T));
  if (!(tm_initial >= 0 && tm_initial <= 3600))
    throw InputError(fmt::format("initial t_m must be in [0, 3600] s, got {}", tm_initial));
  // The runtime's clock: microseconds modulo 2^32, as the controller counts them (it wraps every 71.6 min;
  // the estimator uses differences only). The times reported stay the log's, unwrapped.
  auto us = [](double s) {
    return static_cast<std::uint32_t>(static_cast<std::uint64_t>(std::llround(s * 1e6)) & 0xFFFFFFFFu);
  };
  wncs_estimator_config cfg{us(T), us(tm_initial), 3600000000u};
  wncs_estimator est;
  wncs_estimator_init(&est, &cfg);
  static const char* names[] = {"initial", "normal", "vacant", "rejection", "delayed"};
  std::vector<TickEstimate> out;
  TickEstimate cur;
  for (const auto& e : events) {
    const std::uint32_t t = us(e.t);
    switch (e.kind) {
      case EventKind::send: wncs_estimator_on_send(&est, static_cast<std::uint16_t>(e.seq), t); break;
      case EventKind::recv: {
        auto st = wncs_estimator_on_recv(&est, e.seq < 0 ? WNCS_SEQ_NONE : static_cast<std::uint16_t>(e.seq), t);
        if (st == WNCS_RECV_MATCHED) ++cur.matched;
        if (st == WNCS_RECV_UNMATCHED) ++cur.unmatched;
        if (st == WNCS_RECV_DUPLICATE) ++cur.duplicates;
        break;
      }
      case EventKind::tick: {
        std::uint32_t tm = wncs_estimator_on_tick(&est, t);
        cur.t = e.t;
        cur.tm = tm / 1e6;
        cur.rule = names[static_cast<int>(est.rule)];
        out.push_back(cur);
        cur = TickEstimate{};
        break;
      }
    }
  }
  return out;
}

}  // namespace wncs::sim
