#pragma once
/// @file log.hpp
/// What `wncs capture` makes of the frames it saw on a serial link: the two logs the other commands read.
///  - the identification run for `wncs sysid fit` (columns t,u,y): one row per speed frame, t = the plant's
///    sampling instant seq * T [s] (the plant sends one speed frame per period, seq +1 each, so the
///    plant's clock is exact where the host's arrival time jitters), u = the drive held from that sample to
///    the next: the one the NEXT speed frame acknowledges (the value of the drive frame with seq = its ack;
///    0 for ack 0xFFFF, no drive yet), y = value / speed_scale. The newest sample has no row until the next
///    speed frame says which drive followed it;
///  - the controller event log for `wncs estimate` (columns t_ms,event,seq, t in ms of the host clock):
///    drive frame = send of its seq, speed frame = recv acknowledging its ack, and a tick every T from the
///    first frame (the link carries no ticks; the estimator's rules need them). When the controller streams its
///    own log ([codegen] log = true: 'T', 'R', 'S' frames), the event log is that one instead, in the
///    controller's clock, and its 'M' frames give the t_m it computed at each tick (firmware_tm()).
///  When the plant node streams its own identification run ([codegen] ident: 'H', then 'I' frames), the run is
///  that one instead: one row per sample k, t = k * T [s] (k unwrapped), u = the drive the plant applied from that
///  sample on, y = the speed it measured there; the 'H' frame's T must be the system file's T.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "wncs/capture/frames.hpp"

namespace wncs::capture {

struct LogOptions {
  double T = 0.02;             ///< the plant's sampling period [s], > 0
  double speed_scale = 100.0;  ///< speed on the wire = speed * speed_scale
};

struct LogStats {
  std::uint64_t speed = 0;         ///< rows of the run (speed frames whose following drive is known)
  std::uint64_t drive = 0;         ///< drive frames recorded
  std::uint64_t duplicates = 0;    ///< frames whose seq was seen before (not a new row of the run)
  std::uint64_t unmatched = 0;     ///< samples followed by a speed frame acknowledging a drive not seen (no row)
  std::uint64_t ident = 0;         ///< rows of the plant's identification run ('I' frames, duplicates excluded)
  std::uint64_t ident_gaps = 0;    ///< samples of that run missing between the rows (lost frames)
  std::uint64_t ident_frames = 0;  ///< 'H' and 'I' frames seen (all runs, duplicates included)
};

class Recorder {
 public:
  explicit Recorder(LogOptions opt);  ///< throws InputError for T <= 0 or speed_scale <= 0
  /// A frame received at host time t_host [s] (non-decreasing). Throws InputError for an 'H' frame whose T is
  /// not LogOptions::T (a capture with another system file than the firmware's would mis-scale time).
  void add(double t_host, const Frame& f);
  /// The identification run, with a comment header naming units; empty rows are never written.
  std::string run_csv() const;
  /// The event log (column t_ms: ms, a unit `wncs estimate` reads from the header).
  std::string events_csv() const;
  std::size_t run_rows() const { return ident_rows_.empty() ? rows_.size() : ident_rows_.size(); }
  /// The run comes from the plant's identification stream ('I' frames seen).
  bool has_ident_run() const { return !ident_rows_.empty(); }
  /// An 'H' frame announced a run and its last sample has arrived.
  bool ident_complete() const { return ident_samples_ > 0 && ident_last_ + 1 >= ident_samples_; }
  /// "step" / "prbs" from the 'H' frame ("" before one).
  std::string ident_kind() const;
  /// The controller's own log was on the link ('T'/'R'/'S' frames seen).
  bool has_firmware_log() const { return !fw_events_.empty(); }
  /// t_m [s] the controller reported after each tick, with the tick's time [ms].
  struct TmSample {
    double t_ms, tm_s;
  };
  const std::vector<TmSample>& firmware_tm() const { return fw_tm_; }
  const LogStats& stats() const { return stats_; }

 private:
  struct Row {
    double t, u, y;
  };
  struct Event {
    double t_ms;
    const char* kind;
    long seq;  ///< -1: empty
  };
  LogOptions opt_;
  std::map<std::uint16_t, std::int16_t> drives_;  ///< drive seq -> value
  bool have_speed_ = false;
  std::uint16_t last_speed_seq_ = 0;
  std::int64_t speed_index_ = 0;  ///< unwrapped seq of the newest speed frame, from 0 at the first
  bool pending_ = false;          ///< the newest sample, waiting for the drive that followed it
  double pending_t_ = 0, pending_y_ = 0;
  bool have_any_ = false;
  double t0_ = 0, next_tick_ = 0;
  std::vector<Row> rows_;
  std::vector<Event> events_;
  std::vector<Event> fw_events_;  ///< from the controller's own log frames
  std::vector<TmSample> fw_tm_;
  double last_fw_tick_ms_ = 0;
  LogStats stats_;
  // The plant's identification run:
  std::vector<Row> ident_rows_;
  std::int64_t ident_samples_ = 0;  ///< from the 'H' frame (0: none seen)
  int ident_kind_ = 0;
  bool have_ident_ = false;
  std::uint16_t ident_seq_ = 0;
  std::int64_t ident_last_ = -1;  ///< unwrapped k of the newest 'I' frame
};

}  // namespace wncs::capture
