#include "wncs/capture/log.hpp"

#include <fmt/format.h>

#include <cmath>

#include "wncs/core/error.hpp"

namespace wncs::capture {

Recorder::Recorder(LogOptions opt) : opt_(opt) {
  if (!(opt_.T > 0 && std::isfinite(opt_.T)))
    throw InputError(fmt::format("sampling period T must be > 0 s, got {}", opt_.T));
  if (!(opt_.speed_scale > 0 && std::isfinite(opt_.speed_scale)))
    throw InputError(fmt::format("speed_scale must be > 0, got {}", opt_.speed_scale));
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
    ident_rows_.clear();
    have_ident_ = false;
    ident_last_ = -1;
    stats_.ident = stats_.ident_gaps = 0;
    return;
  }
  if (f.type == kIdent) {
    if (have_ident_) {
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
    have_ident_ = true;
    ident_seq_ = f.seq;
    ident_rows_.push_back({static_cast<double>(ident_last_) * opt_.T,
                           static_cast<double>(static_cast<std::int16_t>(f.ack)), f.value / opt_.speed_scale});
    ++stats_.ident;
    return;
  }
  if (f.type == kLogTick || f.type == kLogRecv || f.type == kLogSend) {
    const double t_ms = log_value(f);
    const long seq = f.seq == kNoAck ? -1 : static_cast<long>(f.seq);
    if (f.type == kLogTick) last_fw_tick_ms_ = t_ms;
    fw_events_.push_back({t_ms,
                          f.type == kLogTick   ? "tick"
                          : f.type == kLogRecv ? "recv"
                                               : "send",
                          f.type == kLogTick ? -1 : seq});
    return;
  }
  if (f.type == kLogTm) {
    fw_tm_.push_back({last_fw_tick_ms_, log_value(f) * 1e-6});
    return;
  }
  if (!have_any_) {
    have_any_ = true;
    t0_ = t_host;
    next_tick_ = t_host;
  }
  const double t_ms = (t_host - t0_) * 1000.0;
  while (next_tick_ <= t_host) {
    events_.push_back({(next_tick_ - t0_) * 1000.0, "tick", -1});
    next_tick_ += opt_.T;
  }
  if (f.type == kDrive) {
    ++stats_.drive;
    if (drives_.count(f.seq)) ++stats_.duplicates;
    drives_[f.seq] = f.value;
    events_.push_back({t_ms, "send", f.seq});
    return;
  }
  if (f.type != kSpeed) return;
  events_.push_back({t_ms, "recv", f.ack == kNoAck ? -1 : static_cast<long>(f.ack)});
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
  // of the previous row (sysid holds each row's u until the next row).
  double u = 0.0;
  bool known = true;
  if (f.ack != kNoAck) {
    const auto it = drives_.find(f.ack);
    known = it != drives_.end();
    if (known) u = it->second;
  }
  if (pending_) {
    if (known) {
      rows_.push_back({pending_t_, u, pending_y_});
      ++stats_.speed;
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

std::string Recorder::run_csv() const {
  if (!ident_rows_.empty()) {
    std::string s = fmt::format(
        "# identification run streamed by the plant node ([codegen] ident{}), captured by wncs capture:\n"
        "# t = time [s] (sample k x T, T = {} s, from the run's first sample), u = drive [PWM counts] applied from\n"
        "# t to the next row, y = speed [rps] measured at t (encoder pulses over the period ending at t / (lines x "
        "T);\n"
        "# wire value / speed_scale {}). {} rows, {} samples missing.\n"
        "t,u,y\n",
        ident_kind_ ? fmt::format(" = {}", ident_kind()) : "", opt_.T, opt_.speed_scale, ident_rows_.size(),
        stats_.ident_gaps);
    for (const auto& r : ident_rows_) s += fmt::format("{:.6f},{},{}\n", r.t, r.u, r.y);
    return s;
  }
  std::string s = fmt::format(
      "# identification run captured by wncs capture: t = time [s] (the plant's sample instants, seq * T with\n"
      "# T = {} s), u = drive [PWM counts] held from t to the next row, y = speed [rps] (wire value / speed_scale\n"
      "# {}). {} rows.\n"
      "t,u,y\n",
      opt_.T, opt_.speed_scale, rows_.size());
  for (const auto& r : rows_) s += fmt::format("{:.6f},{},{}\n", r.t, r.u, r.y);
  return s;
}

std::string Recorder::events_csv() const {
  if (!fw_events_.empty()) {
    std::string s =
        "# controller event log streamed by the controller ([codegen] log = true), captured by wncs capture:\n"
        "# t_ms = the controller's clock [ms], event tick, recv (seq = the drive it acknowledges) or send (seq = the\n"
        "# drive)\n"
        "t_ms,event,seq\n";
    for (const auto& e : fw_events_) {
      s += fmt::format("{:.0f},{},", e.t_ms, e.kind);
      if (e.seq >= 0) s += std::to_string(e.seq);
      s += '\n';
    }
    return s;
  }
  std::string s =
      "# controller event log captured by wncs capture: t_ms = host time [ms] since the first frame, event send\n"
      "# (drive frame), recv (speed frame; seq = the drive it acknowledges) or tick (every T from the first frame)\n"
      "t_ms,event,seq\n";
  for (const auto& e : events_) {
    s += fmt::format("{:.3f},{},", e.t_ms, e.kind);
    if (e.seq >= 0) s += std::to_string(e.seq);
    s += '\n';
  }
  return s;
}

}  // namespace wncs::capture
