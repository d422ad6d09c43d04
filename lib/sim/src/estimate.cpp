#include "wncs/sim/estimate.hpp"

#include "wncs/core/number.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "wncs/core/error.hpp"
#include "wncs/runtime/controller.h"

namespace wncs::sim {

namespace {
std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t')) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
  return s.substr(i);
}
}  // namespace

std::vector<TraceEvent> parse_event_log(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  bool header = false;
  std::vector<TraceEvent> out;
  double last_t = 0;
  while (std::getline(in, line)) {
    ++lineno;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    auto where = [&] { return fmt::format("{}:{}", source, lineno); };
    if (!header) {
      if (line != "t,event,seq")
        throw InputError(fmt::format("{}: header must be 't,event,seq' (t in ms), got '{}'", where(), line));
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
    if (f.size() != 3) throw InputError(fmt::format("{}: expected 3 fields t,event,seq, got '{}'", where(), line));
    TraceEvent e;
    e.line = lineno;
    auto t = parse_finite(f[0]);
    if (!t) throw InputError(fmt::format("{}: t must be a finite number of ms, got '{}'", where(), f[0]));
    e.t_ms = *t;
    if (e.t_ms < 0) throw InputError(fmt::format("{}: t must be >= 0 ms, got {}", where(), e.t_ms));
    if (e.t_ms > 4294967.0) throw InputError(fmt::format("{}: t must be <= 4294967 ms (the 32-bit us clock), got {}", where(), e.t_ms));
    if (!out.empty() && e.t_ms < last_t)
      throw InputError(fmt::format("{}: events must be in time order, t = {} after {}", where(), e.t_ms, last_t));
    last_t = e.t_ms;
    if (f[1] == "send")
      e.kind = EventKind::send;
    else if (f[1] == "recv")
      e.kind = EventKind::recv;
    else if (f[1] == "tick")
      e.kind = EventKind::tick;
    else
      throw InputError(fmt::format("{}: event must be send, recv or tick, got '{}'", where(), f[1]));
    if (!f[2].empty() && f[2] != "-1") {
      long v = -1;
      std::size_t pos = 0;
      try {
        v = std::stol(f[2], &pos);
      } catch (const std::exception&) {
        pos = 0;
      }
      if (pos != f[2].size() || v < 0 || v > 65534)
        throw InputError(fmt::format("{}: seq must be an integer in [0, 65534] (or empty for none), got '{}'", where(), f[2]));
      e.seq = v;
    }
    if (e.kind == EventKind::send && e.seq < 0) throw InputError(fmt::format("{}: a send needs its seq", where()));
    out.push_back(e);
  }
  if (!header) throw InputError(fmt::format("{}: empty event log (expected header 't,event,seq')", source));
  return out;
}

std::vector<TraceEvent> read_event_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("cannot read event log '{}'", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_event_log(ss.str(), path);
}

std::vector<TickEstimate> replay_estimator(const std::vector<TraceEvent>& events, double T_ms, double tm_initial_ms) {
  if (!(T_ms > 0 && T_ms <= 60000)) throw InputError(fmt::format("sampling period T must be in (0, 60000] ms, got {}", T_ms));
  if (!(tm_initial_ms >= 0 && tm_initial_ms <= 3.6e6))
    throw InputError(fmt::format("initial t_m must be in [0, 3600000] ms, got {}", tm_initial_ms));
  auto us = [](double ms) { return static_cast<std::uint32_t>(std::llround(ms * 1000.0)); };
  wncs_estimator_config cfg{us(T_ms), us(tm_initial_ms), 3600000000u};
  wncs_estimator est;
  wncs_estimator_init(&est, &cfg);
  static const char* names[] = {"initial", "normal", "vacant", "rejection", "delayed"};
  std::vector<TickEstimate> out;
  TickEstimate cur;
  for (const auto& e : events) {
    const std::uint32_t t = us(e.t_ms);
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
        cur.t_ms = e.t_ms;
        cur.tm_ms = tm / 1000.0;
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
