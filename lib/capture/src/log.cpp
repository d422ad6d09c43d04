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

std::string Recorder::run_csv() const {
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
