#include "wncs/capture/log.hpp"

#include <fmt/format.h>

#include <cmath>

#include "wncs/core/error.hpp"

namespace wncs::capture {

namespace {

/// `chunk` becomes "empty the file, then the text that follows".
void restart(Chunk& chunk) {
  chunk.restart = true;
  chunk.text.clear();
}

Chunk take(Chunk& c) {
  Chunk out = std::move(c);
  c = Chunk{};
  return out;
}

}  // namespace

Recorder::Recorder(LogOptions opt) : opt_(opt) {
  if (!(opt_.T > 0 && std::isfinite(opt_.T)))
    throw InputError(fmt::format("sampling period T must be > 0 s, got {}", opt_.T));
  if (!(opt_.speed_scale > 0 && std::isfinite(opt_.speed_scale)))
    throw InputError(fmt::format("speed_scale must be > 0, got {}", opt_.speed_scale));
}

std::string Recorder::run_header() const {
  if (have_ident_)
    return fmt::format(
        "# identification run streamed by the plant node ([codegen] ident{}), captured by wncs capture:\n"
        "# t = time [s] (sample k x T, T = {} s, from the run's first sample), u = drive [PWM counts] applied from\n"
        "# t to the next row, y = speed [rps] measured at t (encoder pulses over the period ending at t / (lines x "
        "T);\n"
        "# wire value / speed_scale {}).\n"
        "t,u,y\n",
        ident_kind_ ? fmt::format(" = {}", ident_kind()) : "", opt_.T, opt_.speed_scale);
  return fmt::format(
      "# identification run captured by wncs capture: t = time [s] (the plant's sample instants, seq * T with\n"
      "# T = {} s), u = drive [PWM counts] held from t to the next row, y = speed [rps] (wire value / speed_scale\n"
      "# {}).\n"
      "t,u,y\n",
      opt_.T, opt_.speed_scale);
}

void Recorder::run_row(double t, double u, double y) {
  if (!run_header_done_) {
    run_.text += run_header();
    run_header_done_ = true;
  }
  run_.text += fmt::format("{:.6f},{},{}\n", t, u, y);
}

void Recorder::host_event(double t_ms, const char* kind, long seq) {
  if (fw_log_) return;  // the controller's own log is the one written
  if (!events_header_done_) {
    events_.text +=
        "# controller event log captured by wncs capture: t_ms = host time [ms] since the first frame, event send\n"
        "# (drive frame), recv (speed frame; seq = the drive it acknowledges) or tick (every T from the first "
        "frame)\n"
        "t_ms,event,seq\n";
    events_header_done_ = true;
  }
  events_.text += fmt::format("{:.3f},{},", t_ms, kind);
  if (seq >= 0) events_.text += std::to_string(seq);
  events_.text += '\n';
  ++stats_.event_rows;
}

void Recorder::add(double t_host, const Frame& f) {
  if (f.type == kIdentHead || f.type == kIdent) ++stats_.ident_frames;
  if (f.type == kIdentHead) {
    const double T_ms = opt_.T * 1000.0;
    if (std::fabs(f.seq - T_ms) > 1e-6 * T_ms)
      throw InputError(
          fmt::format("the plant node streams an identification run sampled every {} ms ('H' frame), "
                      "but the system file says [sampling] T = {} s: capture with the system file "
                      "the firmware was generated from (--config)",
                      f.seq, opt_.T));
    ident_samples_ = f.ack;
    ident_kind_ = f.value;
    // A new run (the board was reset): what came before belongs to another run.
    if (have_ident_) {
      restart(run_);
      run_header_done_ = false;
    }
    ident_started_ = false;
    ident_last_ = -1;
    stats_.ident = stats_.ident_gaps = 0;
    return;
  }
  if (f.type == kIdent) {
    if (ident_started_) {
      const auto d = static_cast<std::uint16_t>(f.seq - ident_seq_);
      if (d == 0 || d >= 0x8000u) {  // repeated or older: not a new sample
        ++stats_.duplicates;
        return;
      }
      stats_.ident_gaps += d - 1u;
      ident_last_ += d;
    } else {
      ident_last_ = ident_samples_ > 0 ? f.seq : 0;  // after an 'H' frame, k counts from the run's start
    }
    if (!have_ident_) {  // the plant's own run replaces the rows made of speed frames
      have_ident_ = true;
      restart(run_);
      run_header_done_ = false;
    }
    ident_started_ = true;
    ident_seq_ = f.seq;
    run_row(static_cast<double>(ident_last_) * opt_.T, static_cast<double>(static_cast<std::int16_t>(f.ack)),
            f.value / opt_.speed_scale);
    ++stats_.ident;
    return;
  }
  if (f.type == kLogTick || f.type == kLogRecv || f.type == kLogSend || f.type == kLogTm) {
    // The controller's clock [ms], 32 bits: unwrapped (it wraps after 49.7 days), so the log stays in order.
    const std::uint32_t raw = log_value(f);
    if (f.type == kLogTm) {
      fw_tm_.push_back({last_fw_tick_ms_, raw * 1e-6});
      return;
    }
    if (!have_fw_clock_) {
      have_fw_clock_ = true;
      fw_ms_ = raw;
    } else {
      fw_ms_ += static_cast<double>(static_cast<std::int32_t>(raw - fw_raw_));
    }
    fw_raw_ = raw;
    if (!fw_log_) {  // the controller's own log replaces the one made of the link's frames
      fw_log_ = true;
      restart(events_);
      stats_.event_rows = 0;
      events_.text +=
          "# controller event log streamed by the controller ([codegen] log = true), captured by wncs capture:\n"
          "# t_ms = the controller's clock [ms], event tick, recv (seq = the drive it acknowledges) or send (seq = "
          "the\n"
          "# drive)\n"
          "t_ms,event,seq\n";
    }
    const long seq = f.seq == kNoAck ? -1 : static_cast<long>(f.seq);
    if (f.type == kLogTick) last_fw_tick_ms_ = fw_ms_;
    events_.text += fmt::format("{:.0f},{},", fw_ms_,
                                f.type == kLogTick   ? "tick"
                                : f.type == kLogRecv ? "recv"
                                                     : "send");
    if (f.type != kLogTick && seq >= 0) events_.text += std::to_string(seq);
    events_.text += '\n';
    ++stats_.event_rows;
    return;
  }
  if (!have_any_) {
    have_any_ = true;
    t0_ = t_host;
    next_tick_ = t_host;
  }
  const double t_ms = (t_host - t0_) * 1000.0;
  while (next_tick_ <= t_host) {
    host_event((next_tick_ - t0_) * 1000.0, "tick", -1);
    next_tick_ += opt_.T;
  }
  if (f.type == kDrive) {
    ++stats_.drive;
    // The drive's seq unwrapped (16 bits wrap every 65536 periods): a drive seen before is a duplicate only if
    // it is the same drive, not one 65536 periods earlier.
    if (!have_drive_) {
      have_drive_ = true;
      drive_index_ = newest_drive_ = f.seq;
    } else {
      drive_index_ += static_cast<std::int16_t>(static_cast<std::uint16_t>(f.seq - last_drive_seq_));
      newest_drive_ = std::max(newest_drive_, drive_index_);
    }
    last_drive_seq_ = f.seq;
    Slot& s = drives_[f.seq % kDriveWindow];
    if (s.valid && s.seq == f.seq && s.index == drive_index_) ++stats_.duplicates;
    s = {true, f.seq, drive_index_, f.value};
    host_event(t_ms, "send", f.seq);
    return;
  }
  if (f.type != kSpeed) return;
  host_event(t_ms, "recv", f.ack == kNoAck ? -1 : static_cast<long>(f.ack));
  // The run: one row per new speed sample, in the plant's own time (seq * T, seq unwrapped).
  if (have_speed_) {
    const auto d = static_cast<std::uint16_t>(f.seq - last_speed_seq_);
    if (d == 0 || d >= 0x8000u) {  // a duplicate or an older frame (the network reordered it)
      ++stats_.duplicates;
      return;
    }
    speed_index_ += d;
  }
  have_speed_ = true;
  last_speed_seq_ = f.seq;
  // The drive this frame acknowledges was held over the period that ended at this sample: it is the input
  // of the previous row (sysid holds each row's u until the next row). Only a drive of the window counts: one
  // with the same 16-bit seq from 65536 periods before is not it.
  double u = 0.0;
  bool known = true;
  if (f.ack != kNoAck) {
    const Slot& s = drives_[f.ack % kDriveWindow];
    known = s.valid && s.seq == f.ack && newest_drive_ - s.index < static_cast<std::int64_t>(kDriveWindow);
    if (known) u = s.value;
  }
  if (pending_) {
    if (known) {
      ++stats_.speed;
      if (!have_ident_) run_row(pending_t_, u, pending_y_);
    } else {
      ++stats_.unmatched;
    }
  }
  pending_ = true;
  pending_t_ = static_cast<double>(speed_index_) * opt_.T;
  pending_y_ = f.value / opt_.speed_scale;
}

std::string Recorder::ident_kind() const {
  return ident_kind_ == 1 ? "step" : ident_kind_ == 2 ? "prbs" : ident_samples_ > 0 ? "unknown" : "";
}

Chunk Recorder::take_run() { return take(run_); }
Chunk Recorder::take_events() { return take(events_); }

std::vector<Recorder::TmSample> Recorder::take_firmware_tm() {
  std::vector<TmSample> out;
  out.swap(fw_tm_);
  return out;
}

std::string Recorder::run_trailer() const {
  if (!run_header_done_) return "";
  if (have_ident_)
    return fmt::format("# end of the capture: {} rows, {} samples missing.\n", stats_.ident, stats_.ident_gaps);
  return fmt::format("# end of the capture: {} rows.\n", stats_.speed);
}

std::string Recorder::events_trailer() const {
  if (stats_.event_rows == 0) return "";
  return fmt::format("# end of the capture: {} events.\n", stats_.event_rows);
}

}  // namespace wncs::capture
