#pragma once
/// @file estimate.hpp
/// Replay a logged controller event trace (from the boards or from `wncs simulate --events`) through the
/// runtime's delay estimator (section 3.1, eq. (4)): one estimate t_m per tick.
#include <string>
#include <vector>

namespace wncs::sim {

enum class EventKind { send, recv, tick };

/// One logged event: t in ms (>= 0, non-decreasing), seq the message a send or recv concerns (-1: none).
struct TraceEvent {
  double t_ms = 0;
  EventKind kind = EventKind::tick;
  long seq = -1;
  int line = 0;  ///< source line, for messages
};

/// Read CSV with header `t,event,seq` (event send | recv | tick; seq empty or -1 for "none", required for
/// send, in [0, 65534]). '#' comments and blank lines allowed. Throws InputError naming file:line.
std::vector<TraceEvent> read_event_log(const std::string& path);
/// The same from text; `source` names it in messages.
std::vector<TraceEvent> parse_event_log(const std::string& text, const std::string& source);

struct TickEstimate {
  double t_ms = 0;
  double tm_ms = 0;     ///< the estimate after the tick
  std::string rule;     ///< initial | normal | vacant | rejection | delayed
  int matched = 0;      ///< matched arrivals since the previous tick
  int unmatched = 0;    ///< arrivals answering nothing known
  int duplicates = 0;   ///< arrivals answering an already answered message
};

/// Feed the events in order to wncs_estimator (T_ms > 0: sampling period; tm_initial_ms >= 0).
std::vector<TickEstimate> replay_estimator(const std::vector<TraceEvent>& events, double T_ms, double tm_initial_ms = 0.0);

}  // namespace wncs::sim
