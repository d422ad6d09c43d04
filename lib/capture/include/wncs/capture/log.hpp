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
///
///  The recorder streams: add() turns each frame into the CSV text it completes, which take_run() and
///  take_events() hand out (and forget), so memory stays bounded however long the capture runs (a window of
///  the last kDriveWindow drives is kept to match acknowledgements). A Chunk with `restart` replaces what was
///  taken before (the run became the plant's own identification run, a new 'H' frame began another one, or the
///  controller's own log replaced the link-derived one): the text after it starts with the header again.
///  Every chunk is whole lines, the header before any row.
#include <array>
#include <cstdint>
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
  std::uint64_t event_rows = 0;    ///< rows of the event log (of the log being written: firmware or link)
};

/// CSV text produced since the last take: `restart` = empty the file first (the text begins with a header).
struct Chunk {
  bool restart = false;
  std::string text;
  bool empty() const { return !restart && text.empty(); }
};

/// Chunks applied in order to a string, as a file receives them (tests, small captures).
struct Text {
  std::string s;
  void apply(const Chunk& c) {
    if (c.restart) s.clear();
    s += c.text;
  }
};

/// Drives remembered for matching a speed frame's acknowledgement (by the drive's unwrapped seq).
inline constexpr std::size_t kDriveWindow = 1024;

class Recorder {
 public:
  explicit Recorder(LogOptions opt);  ///< throws InputError for T <= 0 or speed_scale <= 0
  /// A frame received at host time t_host [s] (non-decreasing). Throws InputError for an 'H' frame whose T is
  /// not LogOptions::T (a capture with another system file than the firmware's would mis-scale time).
  void add(double t_host, const Frame& f);
  /// The identification run's text since the last call (header first, with a comment naming units).
  Chunk take_run();
  /// The event log's text since the last call (column t_ms: ms, a unit `wncs estimate` reads from the header).
  Chunk take_events();
  /// The closing comment of a capture that ended cleanly (row counts), for the run and the event log.
  std::string run_trailer() const;
  std::string events_trailer() const;
  std::size_t run_rows() const { return have_ident_ ? stats_.ident : stats_.speed; }
  /// The run comes from the plant's identification stream ('I' frames seen).
  bool has_ident_run() const { return have_ident_; }
  /// An 'H' frame announced a run and its last sample has arrived.
  bool ident_complete() const { return ident_samples_ > 0 && ident_last_ + 1 >= ident_samples_; }
  /// "step" / "prbs" from the 'H' frame ("" before one).
  std::string ident_kind() const;
  /// The controller's own log was on the link ('T'/'R'/'S' frames seen).
  bool has_firmware_log() const { return fw_log_; }
  /// t_m [s] the controller reported after each tick ('M' frames), with the tick's time [ms] (the controller's
  /// clock, unwrapped past 2^32 ms); taken (and forgotten) like the CSV text.
  struct TmSample {
    double t_ms, tm_s;
  };
  std::vector<TmSample> take_firmware_tm();
  const LogStats& stats() const { return stats_; }

 private:
  struct Slot {
    bool valid = false;
    std::uint16_t seq = 0;
    std::int64_t index = 0;  ///< unwrapped seq
    std::int16_t value = 0;
  };
  void run_row(double t, double u, double y);
  void host_event(double t_ms, const char* kind, long seq);
  std::string run_header() const;
  LogOptions opt_;
  // Drives, by unwrapped seq, in a window of the newest kDriveWindow.
  std::array<Slot, kDriveWindow> drives_{};
  bool have_drive_ = false;
  std::uint16_t last_drive_seq_ = 0;
  std::int64_t drive_index_ = 0, newest_drive_ = 0;
  bool have_speed_ = false;
  std::uint16_t last_speed_seq_ = 0;
  std::int64_t speed_index_ = 0;  ///< unwrapped seq of the newest speed frame, from 0 at the first
  bool pending_ = false;          ///< the newest sample, waiting for the drive that followed it
  double pending_t_ = 0, pending_y_ = 0;
  bool have_any_ = false;
  double t0_ = 0, next_tick_ = 0;
  // The controller's own log: its ms clock (32 bits) unwrapped.
  bool fw_log_ = false, have_fw_clock_ = false;
  std::uint32_t fw_raw_ = 0;
  double fw_ms_ = 0, last_fw_tick_ms_ = 0;
  std::vector<TmSample> fw_tm_;
  LogStats stats_;
  // Text not yet taken.
  Chunk run_, events_;
  bool run_header_done_ = false, events_header_done_ = false;
  // The plant's identification run:
  std::int64_t ident_samples_ = 0;  ///< from the 'H' frame (0: none seen)
  int ident_kind_ = 0;
  bool have_ident_ = false;
  bool ident_started_ = false;  ///< an 'I' frame since the last 'H'
  std::uint16_t ident_seq_ = 0;
  std::int64_t ident_last_ = -1;  ///< unwrapped k of the newest 'I' frame
};

}  // namespace wncs::capture
