#pragma once
/// @file estimate.hpp
/// Replay a logged controller event trace (from the boards or from `wncs simulate --events`) through the
/// runtime's delay estimator (section 3.1, eq. (4)): one estimate t_m per tick.
#include <optional>
#include <string>
#include <vector>

namespace wncs::sim {

enum class EventKind { send, recv, tick };

/// The unit of an event log's time column: seconds (header `t` or `t_s`) or ms (header `t_ms`, as
/// `wncs simulate --events` and `wncs capture` write it, and as the boards count).
enum class TimeUnit { s, ms };
/// "s" or "ms"; throws InputError for anything else.
TimeUnit time_unit_from_name(const std::string& name);

/// One logged event: t in seconds (>= 0, non-decreasing), seq the message a send or recv concerns (-1: none).
struct TraceEvent {
  double t = 0;
  EventKind kind = EventKind::tick;
  long seq = -1;
  int line = 0;  ///< source line, for messages
};

/// An event log as read: the events (times in seconds) and the unit its time column was in.
struct EventLog {
  std::vector<TraceEvent> events;
  TimeUnit unit = TimeUnit::s;
};

/// Read CSV with header `t,event,seq`, `t_s,event,seq` (t in seconds) or `t_ms,event,seq` (t in ms)
/// (event send | recv | tick; seq empty or -1 for "none", required for send, in [0, 65534]). '#' comments
/// and blank lines allowed. `unit`: the unit of a bare `t` column (default seconds); a header that names
/// its unit and disagrees with `unit` is an error. Throws InputError naming file:line.
EventLog read_event_log(const std::string& path, std::optional<TimeUnit> unit = std::nullopt);
/// The same from text; `source` names it in messages.
EventLog parse_event_log(const std::string& text, const std::string& source,
                         std::optional<TimeUnit> unit = std::nullopt);

/// The plausibility check of a log's time column against the sampling period T [s]: the median interval
/// between ticks should be about T. Returns a one-line description of the mismatch when it is off by a
/// factor of 100 or more (a log in ms read as seconds, or --T typed in ms), else nullopt. Fewer than 2
/// ticks: nullopt.
std::optional<std::string> check_tick_spacing(const EventLog& log, double T);

struct TickEstimate {
  double t = 0;        ///< [s]
  double tm = 0;       ///< the estimate after the tick [s]
  std::string rule;    ///< initial | normal | vacant | rejection | delayed
  int matched = 0;     ///< matched arrivals since the previous tick
  int unmatched = 0;   ///< arrivals answering nothing known
  int duplicates = 0;  ///< arrivals answering an already answered message
};

/// Feed the events in order to wncs_estimator (T in (0, 60] s: sampling period; tm_initial in [0, 3600] s).
/// The runtime counts microseconds: times are rounded to 1 us.
std::vector<TickEstimate> replay_estimator(const std::vector<TraceEvent>& events, double T, double tm_initial = 0.0);

}  // namespace wncs::sim
