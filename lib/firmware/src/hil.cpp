// The closed loop of hil.hpp: one world model (plant node, motor, network, faults) on a 1 ms grid, and
// two controllers behind it — the host build of lib/runtime, and the UNO firmware in libsimavr.
#include "wncs/firmware/hil.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "wncs/core/error.hpp"
#include "wncs/discretize/stepper.hpp"
#include "wncs_protocol.h"

#ifdef WNCS_HAVE_SIMAVR
#include "avr_sim.hpp"
#endif

namespace wncs::firmware::hil {

namespace {

struct Wire {
  std::uint8_t b[WNCS_FRAME_LEN];
  bool corrupt = false;
};

/// The controller side of the loop, advanced one millisecond at a time.
class ControllerUnderTest {
 public:
  virtual ~ControllerUnderTest() = default;
  /// Run ms t: `now` are the frames whose last byte arrives during ms t, `next` those of ms t+1
  /// (the firmware must start receiving them during ms t). Returns the drive frames sent during ms t.
  virtual std::vector<StepLog> step(std::uint32_t t, const std::vector<Wire>& now, const std::vector<Wire>& next) = 0;
};

class HostController final : public ControllerUnderTest {
 public:
  HostController(const wncs_ctrl_config& cfg, std::uint32_t T_ms, double scale, LoopResult& res,
                 std::uint32_t clock_start_ms = 0, std::uint16_t seq_start = 0, double drive_scale = 1.0)
      : cfg_(cfg), T_ms_(T_ms), scale_(scale), drive_scale_(drive_scale), res_(res), clock0_(clock_start_ms) {
    wncs_ctrl_init(&ctl_, &cfg_, clock0_ * 1000u);
    ctl_.next_seq = seq_start == WNCS_SEQ_NONE ? 0u : seq_start;
    res_.start_us = clock0_ * 1000u;
    res_.start_seq = ctl_.next_seq;
    wncs_parser_init(&parser_);
    wncs_seq_filter_init(&filter_);
  }
  std::vector<StepLog> step(std::uint32_t t, const std::vector<Wire>& now, const std::vector<Wire>&) override {
    std::vector<StepLog> out;
    // The board's clock: ms in 32 bits (from clock0_), us stamps = ms x 1000 in 32 bits (both wrap).
    const std::uint32_t us = (clock0_ + t) * 1000u;
    if (t > 0 && t % T_ms_ == 0) {
      wncs_ctrl_on_tick(&ctl_, us);
      res_.events.push_back({0, us, 0, 0.0f, 0, 0.0f});
      res_.tm_us.push_back(ctl_.est.tm_us);
    }
    for (const auto& w : now) {
      wncs_frame f{};
      bool got = false;
      for (auto b : w.b) got = wncs_parser_feed(&parser_, b, &f) != 0;
      if (!got || f.type != WNCS_FRAME_SPEED || !wncs_seq_accept_once(&filter_, f.seq)) continue;
      std::uint16_t seq = 0;
      // As the firmware: value * WNCS_SPEED_INV_SCALE, the float nearest 1 / scale.
      float y = static_cast<float>(f.value) * static_cast<float>(1.0 / scale_);
      float drive = wncs_ctrl_on_feedback(&ctl_, f.ack, y, us, &seq);
      // As the firmware's to_counts: drive x WNCS_DRIVE_SCALE in float (not at all when the scale is 1), rounded.
      const float wire = drive_scale_ == 1.0 ? drive : drive * static_cast<float>(drive_scale_);
      auto counts = static_cast<std::int16_t>(wire >= 0.0f ? wire + 0.5f : wire - 0.5f);
      wncs_ctrl_on_sent(&ctl_, seq, us);
      res_.events.push_back({1, us, f.ack, y, seq, drive});
      out.push_back({t, f.ack, f.value, seq, counts});
    }
    return out;
  }

 private:
  wncs_ctrl_config cfg_;
  wncs_controller ctl_{};
  wncs_parser parser_{};
  wncs_seq_filter filter_{};
  std::uint32_t T_ms_;
  double scale_;
  double drive_scale_;
  LoopResult& res_;
  std::uint32_t clock0_;
};

#ifdef WNCS_HAVE_SIMAVR
constexpr std::uint64_t kCyclesPerMs = 16000;

class AvrController final : public ControllerUnderTest {
 public:
  AvrController(const std::string& elf, std::uint32_t baud, std::uint32_t T_ms, LoopResult& res,
                std::function<void(const std::uint8_t*, std::size_t)> on_uart = {})
      : sim_(elf), T_ms_(T_ms), res_(res), on_uart_(std::move(on_uart)) {
    // UART byte time with the firmware's UBRR (U2X): 10 bits at F_CPU / (8 (UBRR + 1)).
    std::uint64_t ubrr = (16000000ull + 4ull * baud) / (8ull * baud) - 1ull;
    byte_cycles_ = 10 * 8 * (ubrr + 1);
    sim_.on_marker = [this](const detail::Marker& m) { on_marker(m); };
    // Boot until the firmware starts its clock (the READY marker); that cycle is ms 0.
    while (!ready_) {
      if (!sim_.run_until(sim_.cycle() + 1000) || sim_.cycle() > 16000000ull)
        throw InputError(fmt::format("firmware {} did not start its clock within 1 s of simulated time", elf));
    }
    wncs_parser_init(&out_parser_);
  }

  std::vector<StepLog> step(std::uint32_t t, const std::vector<Wire>&, const std::vector<Wire>& next) override {
    std::uint64_t ms_start = c0_ + t * kCyclesPerMs;
    // Frames of ms t+1: their last byte must end 800 cycles (50 us) into ms t+1.
    std::uint64_t inject = ms_start + kCyclesPerMs + 800 - byte_cycles_ * WNCS_FRAME_LEN * next.size();
    std::vector<StepLog> out;
    if (!next.empty()) {
      if (!run(inject)) return out;
      for (const auto& w : next) sim_.send(std::vector<std::uint8_t>(w.b, w.b + WNCS_FRAME_LEN));
    }
    if (!run(ms_start + kCyclesPerMs)) return out;
    // Decode what the firmware transmitted; a frame belongs to the ms of its first byte.
    const std::size_t sent_before = res_.uart_out.size();
    while (!sim_.uart_out.empty()) {
      std::uint8_t b = sim_.uart_out.front();
      std::uint64_t cyc = sim_.uart_out_cycle[out_index_++];
      sim_.uart_out.pop_front();
      (void)cyc;
      res_.uart_out.push_back(b);
      wncs_frame f{};
      if (wncs_parser_feed(&out_parser_, b, &f) && f.type == WNCS_FRAME_DRIVE) {
        // The drive belongs to the ms its step began in (STEP_BEGIN markers, in step order).
        std::uint32_t ms = t;
        if (!step_ms_.empty()) {
          ms = step_ms_.front();
          step_ms_.erase(step_ms_.begin());
        }
        pending_.push_back({ms, 0, 0, f.seq, f.value});
      }
    }
    if (on_uart_) on_uart_(res_.uart_out.data() + sent_before, res_.uart_out.size() - sent_before);
    // Attach what the firmware saw (ack, speed) from the host-side bookkeeping is not possible; keep
    // the wire view (seq, drive, ms). Frames still in flight complete in the next call.
    for (auto it = pending_.begin(); it != pending_.end();) {
      if (it->t_ms <= t) {
        out.push_back(*it);
        it = pending_.erase(it);
      } else {
        ++it;
      }
    }
    return out;
  }

 private:
  bool run(std::uint64_t until) {
    if (!res_.firmware_error.empty()) return false;
    if (!sim_.run_until(until)) {
      res_.firmware_error = fmt::format("firmware stopped (simavr state {}) at cycle {}", sim_.state(), sim_.cycle());
      return false;
    }
    return true;
  }
  void on_marker(const detail::Marker& m) {
    switch (m.value) {
      case 0xA0:
        c0_ = m.cycle;
        ready_ = true;
        break;
      case 0x01: mark_ = m.cycle; break;
      case 0x02: add_period(m.cycle, m.cycle - mark_, res_.tick_cycles); break;
      case 0x03:
        mark_ = m.cycle;
        step_ms_.push_back(static_cast<std::uint32_t>((m.cycle - c0_) / kCyclesPerMs));
        break;
      case 0x04: add_period(m.cycle, m.cycle - mark_, res_.feedback_cycles); break;
      default: break;
    }
  }
  void add_period(std::uint64_t at, std::uint64_t cycles, std::vector<std::uint64_t>& part) {
    part.push_back(cycles);
    std::uint64_t period = (at - c0_) / (kCyclesPerMs * T_ms_);
    if (res_.period_cycles.size() <= period) res_.period_cycles.resize(period + 1, 0);
    res_.period_cycles[period] += cycles;
  }

  detail::AvrSim sim_;
  std::uint32_t T_ms_;
  LoopResult& res_;
  std::uint64_t byte_cycles_ = 1360;
  std::uint64_t c0_ = 0, mark_ = 0;
  bool ready_ = false;
  std::size_t out_index_ = 0;
  wncs_parser out_parser_{};
  std::vector<StepLog> pending_;
  std::vector<std::uint32_t> step_ms_;
  std::function<void(const std::uint8_t*, std::size_t)> on_uart_;
};
#endif

void validate(const LoopOptions& o) {
  if (!(o.duration > 0 && o.duration <= 600))
    throw InputError(fmt::format("hil duration must be in (0, 600] s, got {}", o.duration));
  for (double p : {o.drop, o.duplicate, o.corrupt})
    if (!(p >= 0 && p <= 1)) throw InputError(fmt::format("hil fault probabilities must be in [0, 1], got {}", p));
  if (!(o.drive_scale > 0 && std::isfinite(o.drive_scale)))
    throw InputError(fmt::format("hil drive_scale must be positive, got {}", o.drive_scale));
  sim::validate(o.network);
}

/// The world: plant node + motor + network + faults, driving `ctl` for opt.duration.
void run_world(ControllerUnderTest& ctl, LoopResult& res, const System& sys, const LoopOptions& opt) {
  validate(opt);
  const auto T_ms = static_cast<std::uint32_t>(std::lround(sys.T * 1000.0));
  const auto end_ms = static_cast<std::uint32_t>(std::lround(opt.duration * 1000.0));
  // Motor: the world model of lib/sim, stepped exactly between the plant node's ticks (its input
  // changes only there), fractional dead time included.
  discretize::PlantStepper motor(sys.plant, sys.T);
  sim::Network net(opt.network, opt.seed);
  std::mt19937_64 faults(opt.seed ^ 0x9e3779b97f4a7c15ull);
  std::uniform_real_distribution<double> unif(0.0, 1.0);

  std::map<std::uint32_t, Wire> to_ctl;  // arrival ms -> speed frame (one per ms)
  std::multimap<std::uint32_t, std::pair<std::uint16_t, std::int16_t>> to_plant;  // arrival ms -> (seq, drive)
  bool have_drive = false;
  std::uint16_t applied_seq = WNCS_SEQ_NO_ACK, plant_seq = opt.speed_seq_start;
  double u = 0.0;
  res.setpoint = sys.pi.setpoint;

  auto free_slot = [&](std::uint32_t a) {
    while (to_ctl.count(a)) ++a;
    return a;
  };
  auto take = [&](std::uint32_t ms) {
    std::vector<Wire> v;
    auto it = to_ctl.find(ms);
    if (it != to_ctl.end()) v.push_back(it->second);
    return v;
  };

  for (std::uint32_t t = 0; t <= end_ms; ++t) {
    if (opt.on_progress && t % 100 == 0) opt.on_progress(t * 1e-3);
    // Drive frames reaching the plant node: newest seq wins (serial-number order).
    for (auto it = to_plant.begin(); it != to_plant.end() && it->first <= t;) {
      auto [seq, drive] = it->second;
      if (!have_drive || static_cast<std::uint16_t>(seq - applied_seq) - 1u < 0x7FFFu) {
        applied_seq = seq;
        have_drive = true;
        // The plant node: the wire's drive / drive_scale within [drive_min, drive_max], onto the actuator's range.
        u = std::clamp(static_cast<double>(drive) / opt.drive_scale, sys.pi.drive_min, sys.pi.drive_max);
      }
      it = to_plant.erase(it);
    }
    if (t % T_ms == 0) {
      // Plant tick: y(kT) from the ZOH recursion, then hold u for the next period.
      double y = motor.output();
      res.y.push_back(y);
      double scaled = std::round(y * opt.speed_scale);
      wncs_frame f{WNCS_FRAME_SPEED, plant_seq++,
                   have_drive ? applied_seq : static_cast<std::uint16_t>(WNCS_SEQ_NO_ACK),
                   static_cast<std::int16_t>(std::clamp(scaled, -32768.0, 32767.0))};
      Wire w;
      wncs_frame_encode(&f, w.b);
      ++res.speed_frames;
      double d = net.backward();
      double fault = unif(faults);
      double which = unif(faults);
      auto pos = static_cast<std::size_t>(1 + unif(faults) * (WNCS_FRAME_LEN - 1)) % WNCS_FRAME_LEN;
      if (d < 0) {
        ++res.lost_in_network;
      } else if (fault < opt.drop) {
        ++res.dropped;
      } else {
        std::uint32_t a =
            free_slot(t + std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::lround(d * 1000.0))));
        if (fault < opt.drop + opt.corrupt) {
          w.b[pos == 0 ? 1 : pos] ^= static_cast<std::uint8_t>(1u << static_cast<unsigned>(which * 8) % 8);
          w.corrupt = true;
          ++res.corrupted;
        }
        to_ctl[a] = w;
        if (!w.corrupt && fault >= opt.drop + opt.corrupt && fault < opt.drop + opt.corrupt + opt.duplicate) {
          to_ctl[free_slot(a + 1)] = w;
          ++res.duplicated;
        }
      }
      // Advance the motor one period with the drive now applied.
      motor.step(u);
    }
    // The controller's ms t; the host ignores `next`, the firmware starts receiving it.
    auto now = take(t);
    to_ctl.erase(t);
    auto sent = ctl.step(t, now, take(t + 1));
    // A drive enters the network at the ms its step began (s.t_ms), not at the ms the harness
    // collects it: the firmware's frame may finish on the UART in the next ms (a tick and a step in
    // the same ms take ~14k of the 16k cycles), and scheduling it from t then delayed it by 1 ms at the
    // plant, so the two worlds drifted apart (this, not float rounding, made the UNO and host differ).
    for (const auto& s : sent) {
      res.steps.push_back(s);
      double d = net.forward();
      if (d < 0) continue;
      to_plant.emplace(s.t_ms + std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::lround(d * 1000.0))),
                       std::make_pair(s.seq, s.drive));
    }
    if (!res.firmware_error.empty()) break;
  }
}

}  // namespace

Stats stats(const std::vector<std::uint64_t>& v) {
  Stats s;
  if (v.empty()) return s;
  s.min = static_cast<double>(*std::min_element(v.begin(), v.end()));
  s.max = static_cast<double>(*std::max_element(v.begin(), v.end()));
  double sum = 0;
  for (auto x : v) sum += static_cast<double>(x);
  s.mean = sum / static_cast<double>(v.size());
  return s;
}

Stats stats(const std::vector<double>& v) {
  Stats s;
  if (v.empty()) return s;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  double sum = 0;
  for (auto x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  return s;
}

LoopResult run_host(const System& sys, const wncs_ctrl_config& cfg, const LoopOptions& opt) {
  LoopResult res;
  HostController c(cfg, static_cast<std::uint32_t>(std::lround(sys.T * 1000.0)), opt.speed_scale, res,
                   opt.clock_start_ms, opt.drive_seq_start, opt.drive_scale);
  run_world(c, res, sys, opt);
  return res;
}

bool have_simavr() {
#ifdef WNCS_HAVE_SIMAVR
  return true;
#else
  return false;
#endif
}

LoopResult run_avr(const std::string& elf, const System& sys, const LoopOptions& opt) {
#ifdef WNCS_HAVE_SIMAVR
  LoopResult res;
  AvrController c(elf, opt.baud, static_cast<std::uint32_t>(std::lround(sys.T * 1000.0)), res, opt.on_uart);
  run_world(c, res, sys, opt);
  return res;
#else
  (void)elf;
  (void)sys;
  (void)opt;
  throw InputError("this wncs was built without libsimavr (Debian libsimavr-dev): cannot run AVR firmware");
#endif
}

}  // namespace wncs::firmware::hil
