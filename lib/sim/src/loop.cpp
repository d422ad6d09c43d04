#include "wncs/sim/loop.hpp"
#include "wncs/core/sampling.hpp"
#include "wncs/core/text.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <queue>
#include <random>
#include <system_error>
#include <thread>

#include "wncs/approx/series.hpp"
#include "wncs/core/error.hpp"
#include "wncs/discretize/stepper.hpp"
#include "wncs/sim/options.hpp"

namespace wncs::sim {

std::vector<std::string> scenario_names() { return {"fig10", "fig11", "fig12"}; }

SimOptions scenario(std::string_view name, SimOptions o) {
  o.network.model = DelayModel::uniform;
  if (name == "fig10") {
    o.network.rtt_min = 0.03;
    o.network.rtt_max = 0.13;
    o.predictor = PredictorKind::asp;
  } else if (name == "fig11") {
    o.network.rtt_min = 0.293;
    o.network.rtt_max = 0.389;
    o.predictor = PredictorKind::csp;
    o.tm_fixed = 0.06;
  } else if (name == "fig12") {
    o.network.rtt_min = 0.370;
    o.network.rtt_max = 0.636;
    o.predictor = PredictorKind::asp;
    o.series = "dfr";
  } else {
    throw InputError(fmt::format("scenario must be one of fig10, fig11, fig12; got '{}'", echo(name)));
  }
  return o;
}

SimOptions sim_options_from_config(const Config& cfg, SimOptions o) {
  const auto table = sim_option_table();  // lib/sim options.hpp: the keys, their types and ranges
  cfg.require_known_keys("sim", option_keys(table, "sim"));
  read_options(cfg, table, o);
  if (o.tm_min > o.tm_max)
    cfg.fail("sim.tm_max", fmt::format("must be >= sim.tm_min ({}), got {}", o.tm_min, o.tm_max));
  return o;
}

SimOptions design_settings(const Config& cfg, const System& sys) {
  SimOptions o;
  o.setpoint = sys.pi.setpoint;
  return sim_options_from_config(cfg, o);
}

RunOptions run_options(const SimOptions& o) {
  return RunOptions{o.duration, o.seed,         o.record,          o.record_events, o.settling_band,
                    o.noise,    o.outage_start, o.outage_duration, o.link_timeout,  o.safe_drive};
}

design::Design make_design(const System& sys, const SimOptions& o, const DesignSource& src) {
  design::Design d;
  d.system = sys;
  d.predictor.kind = o.predictor;
  d.predictor.series_name = o.series;
  if (o.predictor != PredictorKind::none && o.predictor != PredictorKind::dsp)  // the DSP needs no series
    d.predictor.series = src.series ? src.series(o.series) : approx::series_by_name(o.series);
  d.predictor.fractional = o.fractional;
  d.predictor.tm_fixed = o.tm_fixed;
  d.predictor.tm_min = o.tm_min;
  d.predictor.tm_max = o.tm_max;
  d.predictor.tm_initial = o.tm_initial;
  // One set-point: --setpoint replaces the file's in the system too, so nothing downstream (step info, the
  // firmware's configuration) reads the file's 100 while the run tracks another.
  d.setpoint = o.setpoint;
  d.system.pi.setpoint = o.setpoint;
  d.network = o.network;
  d.timing = o.timing;
  d.origin = src.origin;
  return d;
}

DesignSource design_source(const Config& cfg) {
  DesignSource src;
  src.series = [cfg](std::string_view name) { return approx::series_by_name(name, &cfg); };
  src.origin.source = cfg.source();
  src.origin.where = [cfg](std::string_view key) { return cfg.where(key); };
  return src;
}

namespace {

void validate(const design::Design& d, const RunOptions& run) {
  auto bad = [](const std::string& m) { throw InputError(m); };
  const System& sys = d.system;
  const design::PredictorDesign& o = d.predictor;
  if (!(run.duration > 0 && run.duration <= kMaxDuration))
    bad(fmt::format("duration must be in (0, {}] s (a week), got {}", kMaxDuration, run.duration));
  if (!(run.noise >= 0 && std::isfinite(run.noise)))
    bad(fmt::format("measurement noise must be finite and >= 0, got {}", run.noise));
  if (!(run.settling_band > 0 && run.settling_band < 1))
    bad(fmt::format("settling band must be in (0, 1), got {}", run.settling_band));
  if (!std::isfinite(d.setpoint)) bad(fmt::format("setpoint must be finite, got {}", d.setpoint));
  if (!(o.tm_fixed >= 0 && o.tm_fixed <= 3600))
    bad(fmt::format("tm (CSP delay) must be in [0, 3600] s, got {}", o.tm_fixed));
  if (!(o.tm_min >= 0) || !(o.tm_max >= o.tm_min) || !(o.tm_max <= 3600))
    bad(fmt::format("t_m range must satisfy 0 <= tm_min <= tm_max <= 3600 s, got [{}, {}]", o.tm_min, o.tm_max));
  if (!(o.tm_initial >= 0 && o.tm_initial <= 3600))
    bad(fmt::format("tm_initial must be in [0, 3600] s, got {}", o.tm_initial));
  if (!sampling_period_range().contains(sys.T))
    bad(fmt::format("sampling.T {} s, got {} s", sampling_period_range().describe(), sys.T));
  if (!sys.plant.tf.strictly_proper()) bad("the simulated plant must be strictly proper");
  // The work bound (the memory is bounded apart from it: the trace is thinned to kTraceRows rows, the metrics
  // are running sums). A day at T = 20 ms is 4.32e6 periods.
  const double steps = run.duration / sys.T;
  if (steps > kMaxPeriods)
    bad(
        fmt::format("duration / sampling.T = {:.3g} periods; at most {:.3g} (a day at T = 20 ms is 4.32e6): use a "
                    "longer sampling.T or a shorter duration",
                    steps, kMaxPeriods));
  if (run.record_events && steps > kMaxEventPeriods)
    bad(
        fmt::format("the event log (--events) keeps every event of the run in memory: at most {:.3g} periods "
                    "({} s at T = 20 ms), got duration / sampling.T = {:.3g}",
                    kMaxEventPeriods, kMaxEventPeriods * 0.02, steps));
  validate(d.network);
  if (!(run.outage_start >= 0 && run.outage_start <= kMaxDuration && run.outage_duration >= 0 &&
        run.outage_duration <= kMaxDuration))
    bad(fmt::format("outage START:DURATION must lie in [0, {}] s each, got {}:{}", kMaxDuration, run.outage_start,
                    run.outage_duration));
  if (!(run.link_timeout >= 0 && run.link_timeout <= 60))
    bad(fmt::format("link_timeout must be in (0, 60] s, got {}", run.link_timeout));
  if (!std::isfinite(run.safe_drive) || run.safe_drive < sys.pi.drive_min || run.safe_drive > sys.pi.drive_max)
    bad(fmt::format("safe_drive must lie in the drive range [{}, {}], got {}", sys.pi.drive_min, sys.pi.drive_max,
                    run.safe_drive));
  // Plausibility: a round trip longer than the whole run means no feedback ever arrives;
  // the usual cause is milliseconds typed as seconds (uniform:30:130).
  if (d.network.model != DelayModel::trace && d.network.rtt_min >= run.duration)
    bad(
        fmt::format("the smallest round-trip delay ({} s) is not shorter than the simulated duration ({} s): no "
                    "feedback would arrive; delays are in seconds (write 30ms or 0.03 for 30 milliseconds)",
                    d.network.rtt_min, run.duration));
  // T far beyond the plant's slowest time constant: the sampled loop sees a settled plant every step
  // (the usual cause: milliseconds typed as seconds, T = 20).
  double slowest = 0;
  for (const auto& p : sys.plant.tf.den.roots())
    if (std::abs(p) > 0) slowest = std::max(slowest, 1.0 / std::abs(p));
  if (slowest > 0 && sys.T > 20 * slowest)
    bad(fmt::format(
        "sampling.T = {} s is more than 20 times the plant's slowest time constant ({:.3g} s): the "
        "sampled loop cannot follow the plant; durations are in seconds (write \"20ms\" for 20 milliseconds)",
        sys.T, slowest));
  design::validate_binary32(d);
}

/// wncs_ctrl_init's codes (controller.c) in words, naming the keys behind the field it refused.
std::string runtime_rejection(int code) {
  const char* what = code == -1   ? "the PI fields (controller.kp, ki, i_thres > 0, drive_min < drive_max, setpoint)"
                     : code == -2 ? "the predictor or its coefficient table (sim.predictor, sim.series)"
                     : code == -3 ? "the t_m settings (sim.tm_min <= sim.tm_max, sim.tm_fixed >= 0)"
                     : code == -4 ? "the estimator settings (sampling.T, sim.tm_initial, sim.tm_max in microseconds)"
                     : code == -5
                         ? "the digital Smith predictor's delay line (sim.tm_max / sampling.T beyond WNCS_RT_DSP_LINE)"
                         : "an unknown field";
  return fmt::format("the runtime rejected the controller configuration (code {}): {}", code, what);
}

using runtime::to_us;

/// Drive seqs run 0 .. 0xFFFE and wrap: a is newer than b when it is at most half the range ahead.
bool newer_seq(std::uint16_t a, std::uint16_t b) {
  const unsigned ahead = a >= b ? a - b : a + 0xFFFFu - b;
  return ahead != 0 && ahead < 0x8000u;
}

struct Msg {
  double t;
  std::uint64_t order;
  bool to_plant;
  std::uint16_t seq;     ///< drive: its seq; feedback: the drive the plant was applying (the echo)
  std::uint16_t sample;  ///< feedback: the plant's own sequence number of the sample
  float value;
  bool operator>(const Msg& o) const { return t != o.t ? t > o.t : order > o.order; }
};

double duty(double drive, const System& sys) {
  return (drive - sys.pi.drive_min) / (sys.pi.drive_max - sys.pi.drive_min) * 100.0;
}

/// The metrics of a run (Metrics) from its n plant samples and its drives, one at a time: n is known before the
/// run, so every window (the last quarter and the one before, the last fifth, the last half) is known in advance
/// and nothing is kept but sums and extremes. The same arithmetic, in the same order, as over a stored trace.
class MetricsAccumulator {
 public:
  MetricsAccumulator(std::size_t n, double r, double T, double duration, const System& sys)
      : n_(n), r_(r), T_(T), duration_(duration), sys_(sys), scale_(std::max(std::abs(r), 1e-9)) {}

  void sample(double v) {
    const std::size_t i = k_++;
    const double e = r_ - v;
    m_.iae += std::abs(e) * T_;
    m_.ise += e * e * T_;
    ymax_ = std::max(ymax_, v);
    finite_ = finite_ && std::isfinite(v);
    if (std::abs(e) > 0.05 * scale_) last_out_ = i;
    const std::size_t q = n_ / 4;
    if (i >= n_ - q)
      extend(tail_, v);
    else if (i >= n_ - 2 * q)
      extend(prev_, v);
    if (i >= n_ - n_ / 5) sum_ += e;
    if (i >= n_ / 2) {
      const double d = v - r_, cband = 0.02 * scale_;
      const int s = d > cband ? 1 : (d < -cband ? -1 : 0);
      if (s != 0 && s != state_) {
        if (state_ != 0) ++m_.tail_crossings;
        state_ = s;
      }
    }
  }

  void drive(double d) {
    dmin_ = std::min(dmin_, d);
    dmax_ = std::max(dmax_, d);
    if (d <= sys_.pi.drive_min || d >= sys_.pi.drive_max) ++saturated_;
    ++drives_;
  }

  Metrics finish() const {
    Metrics m = m_;
    const std::size_t n = k_;
    if (n == 0) return Metrics{};
    const double r = r_, scale = scale_;
    m.overshoot_percent = r != 0 ? std::max(0.0, (r > 0 ? ymax_ - r : 0.0)) / scale * 100.0 : 0.0;
    if (last_out_ == kNone) {
      m.settled = true;
      m.settling_time = 0.0;
    } else if (last_out_ + 1 < n && n - last_out_ > n / 20) {
      m.settled = true;
      m.settling_time = static_cast<double>(last_out_ + 1) * T_;
    } else {
      m.settled = false;
      m.settling_time = duration_;
    }
    m.tail_peak_to_peak = tail_.range();
    m.prev_peak_to_peak = prev_.range();
    const std::size_t s0 = n - n / 5;
    m.steady_state_error = n > s0 ? sum_ / static_cast<double>(n - s0) : 0.0;
    m.oscillating = m.tail_crossings >= 4;
    m.stable = finite_ && (m.tail_peak_to_peak < 0.05 * scale || m.tail_peak_to_peak < 0.8 * m.prev_peak_to_peak);
    if (drives_ > 0) {
      m.duty_min_percent = duty(dmin_, sys_);
      m.duty_max_percent = duty(dmax_, sys_);
      m.saturation_percent = 100.0 * static_cast<double>(saturated_) / static_cast<double>(drives_);
    }
    return m;
  }

 private:
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  struct Extent {
    double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
    bool any = false;
    double range() const { return any ? hi - lo : 0.0; }
  };
  static void extend(Extent& x, double v) {
    x.lo = std::min(x.lo, v);
    x.hi = std::max(x.hi, v);
    x.any = true;
  }
  std::size_t n_, k_ = 0;
  double r_, T_, duration_;
  const System& sys_;
  double scale_;
  Metrics m_;
  double ymax_ = -std::numeric_limits<double>::infinity();
  bool finite_ = true;
  std::size_t last_out_ = kNone;
  Extent tail_, prev_;
  double sum_ = 0;
  int state_ = 0;
  double dmin_ = std::numeric_limits<double>::infinity(), dmax_ = -std::numeric_limits<double>::infinity();
  std::size_t saturated_ = 0, drives_ = 0;
};

/// Everything that does not change between Monte Carlo runs.
struct Prepared {
  design::Design design;
  RunOptions opt;
  wncs_ctrl_config cfg;
  discretize::PlantStepper plant;  // at rest; each run steps its own copy
};

Prepared prepare(const design::Design& d, const RunOptions& run) {
  validate(d, run);
  return Prepared{d, run, runtime::make_controller_config(d).config,
                  discretize::PlantStepper(d.system.plant, d.system.T)};
}

/// The link outage and the nodes' fail-safe (RunOptions): the one place both nodes' timers live.
struct LinkLoss {
  double start = 0, end = 0;  // the outage [start, end)
  double timeout = 0;         // s without a frame before a node's fail-safe
  double plant_heard = 0;     // the last drive the plant received
  double ctrl_heard = 0;      // the last feedback the controller received
  bool plant_safe = true;     // from boot until the first drive, as the firmware
  LinkLoss(const RunOptions& o, const design::Design& d)
      : start(o.outage_start),
        end(o.outage_duration > 0 ? o.outage_start + o.outage_duration : o.outage_start),
        timeout(o.link_timeout > 0 ? o.link_timeout : d.predictor.tm_max + 3.0 * d.system.T) {}
  bool down(double t) const { return t >= start && t < end; }
  /// The plant's sampling instant at t: is it (still, or now) in its fail-safe? `entered` says it just entered.
  bool plant_lost(double t, bool& entered) {
    entered = false;
    if (!plant_safe && t - plant_heard >= timeout - 1e-9) plant_safe = entered = true;
    return plant_safe;
  }
  bool ctrl_lost(double t) const { return t - ctrl_heard >= timeout - 1e-9; }
};

SimResult run(const Prepared& pr, std::uint64_t seed, bool record, bool record_events) {
  const System& sys = pr.design.system;
  const RunOptions& opt = pr.opt;
  const double T = sys.T;
  const double setpoint = pr.design.setpoint;
  SimResult res;
  res.predictor = predictor_name(pr.design.predictor.kind);
  res.series = pr.design.predictor.kind == PredictorKind::none || pr.design.predictor.kind == PredictorKind::dsp
                   ? ""
                   : pr.design.predictor.series_name;
  res.network = describe(pr.design.network);
  Network net(pr.design.network, seed);
  // The measurement noise: its own stream (the delays do not change with it), Gaussian by Box-Muller from
  // 53-bit uniforms (the same numbers on every standard library).
  std::mt19937_64 noise_rng(mix_seed(seed, 0x5E));
  auto unit = [&] { return (static_cast<double>(noise_rng() >> 11) + 0.5) * 0x1.0p-53; };
  auto noise = [&] {
    if (!(opt.noise > 0)) return 0.0;
    const double u1 = unit(), u2 = unit();
    return opt.noise * std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  };
  wncs_controller ctl;
  res.runtime_status = wncs_ctrl_init(&ctl, &pr.cfg, 0);

  discretize::PlantStepper plant = pr.plant;

  std::priority_queue<Msg, std::vector<Msg>, std::greater<>> q;
  std::uint64_t order = 0;
  LinkLoss link(opt, pr.design);
  double last_drive = opt.safe_drive;  // the plant boots into its fail-safe
  std::uint16_t last_seq = WNCS_SEQ_NONE;
  const long ticks = static_cast<long>(std::floor(opt.duration / T + 1e-9)) + 1;
  long plant_k = 0, ctrl_k = 0;
  // The metrics and the step information as the samples come (nothing per period is kept but the trace).
  MetricsAccumulator metrics(static_cast<std::size_t>(ticks), setpoint, T, opt.duration, sys);
  StepAccumulator step(T, setpoint, opt.settling_band);
  res.trace.every = trace_stride(ticks);
  if (record) {
    for (auto* v :
         {&res.trace.t, &res.trace.y, &res.trace.setpoint, &res.trace.drive_percent, &res.trace.rtt, &res.trace.tm})
      v->reserve(static_cast<std::size_t>((ticks - 1) / res.trace.every + 1));
  }
  auto log = [&](double t, const char* ev, long seq) {
    if (record_events) res.events.push_back({t * 1e3, ev, seq});
  };

  const bool periodic = pr.design.timing == design::Timing::periodic;
  // The controller sends the drive `d` with seq `s` at time t: log, count, and the network's copies.
  auto send = [&](double t, std::uint16_t s, float d) {
    wncs_ctrl_on_sent(&ctl, s, to_us(t));
    log(t, "send", s);
    metrics.drive(d);
    ++res.counters.controller_steps;
    ++res.counters.drives_sent;
    double dl = net.forward();
    if (dl >= 0 && link.down(t)) {
      dl = -1;
      ++res.counters.outage_lost;
    }
    if (dl < 0)
      ++res.counters.drives_lost;
    else
      q.push({t + dl, order++, true, s, 0, d});
    if (double dc = net.forward_copy(dl); dc >= 0) {
      q.push({t + dc, order++, true, s, 0, d});
      ++res.counters.drives_duplicated;
    }
  };

  while (plant_k < ticks || ctrl_k < ticks) {
    const double tp = plant_k < ticks ? plant_k * T : std::numeric_limits<double>::infinity();
    const double tc = ctrl_k < ticks ? ctrl_k * T : std::numeric_limits<double>::infinity();
    const double tq = q.empty() ? std::numeric_limits<double>::infinity() : q.top().t;
    if (tq <= tc && tq <= tp) {
      Msg m = q.top();
      q.pop();
      if (m.to_plant) {
        // Per arrival: the last drive that arrived; periodic: the newest (an older or repeated one is dropped,
        // as the generated plant node does). After a fail-safe (last_seq none) any drive is taken, as the board's.
        if (!periodic || last_seq == WNCS_SEQ_NONE || newer_seq(m.seq, last_seq)) {
          last_drive = m.value;
          last_seq = m.seq;
        }
        link.plant_heard = m.t;
        link.plant_safe = false;
      } else {
        link.ctrl_heard = m.t;
        std::uint32_t tus = to_us(m.t);
        log(m.t, "recv", m.seq == WNCS_SEQ_NONE ? -1 : m.seq);
        if (periodic) {
          wncs_ctrl_on_sample(&ctl, m.sample, m.seq, m.value, tus);
        } else {
          std::uint16_t s = 0;
          float d = wncs_ctrl_on_feedback(&ctl, m.seq, m.value, tus, &s);
          send(m.t, s, d);
        }
      }
    } else if (tc <= tp) {
      if (link.ctrl_lost(tc)) {
        ++res.counters.frozen_ticks;  // the estimator (and the periodic step) frozen while nothing is heard
      } else {
        wncs_ctrl_on_tick(&ctl, to_us(tc));
        log(tc, "tick", -1);
        if (periodic) {
          std::uint16_t s = WNCS_SEQ_NONE;
          float d = wncs_ctrl_step(&ctl, to_us(tc), &s);
          if (s != WNCS_SEQ_NONE) send(tc, s, d);
        }
      }
      ++ctrl_k;
    } else {
      // Plant node: sample, apply the last drive received, send the sample back, advance to the next tick.
      bool entered = false;
      if (link.plant_lost(tp, entered)) {
        last_drive = opt.safe_drive;
        last_seq = WNCS_SEQ_NONE;
        res.counters.failsafe_entries += entered ? 1 : 0;
      }
      const auto sample_seq = static_cast<std::uint16_t>(plant_k & 0xFFFF);
      double y = plant.output();
      metrics.sample(y);
      step.add(y);
      const float measured = static_cast<float>(y + noise());
      if (record && static_cast<std::size_t>(plant_k) % res.trace.every == 0) {
        res.trace.t.push_back(tp);
        res.trace.y.push_back(y);
        res.trace.setpoint.push_back(setpoint);
        res.trace.drive_percent.push_back(duty(last_drive, sys));
        res.trace.rtt.push_back(ctl.est.rtt_us * 1e-6);
        res.trace.tm.push_back(wncs_ctrl_tm_s(&ctl));
      }
      ++res.counters.feedback_sent;
      double dl = net.backward();
      if (dl >= 0 && link.down(tp)) {
        dl = -1;
        ++res.counters.outage_lost;
      }
      if (dl < 0)
        ++res.counters.feedback_lost;
      else
        q.push({tp + dl, order++, false, last_seq, sample_seq, measured});
      if (double dc = net.backward_copy(dl); dc >= 0) {
        q.push({tp + dc, order++, false, last_seq, sample_seq, measured});
        ++res.counters.feedback_duplicated;
      }
      plant.step(last_drive);  // the drive applied from this tick on
      ++plant_k;
      ++res.counters.ticks;
    }
  }
  res.metrics = metrics.finish();
  res.metrics.step = step.finish();
  return res;
}

}  // namespace

std::size_t trace_stride(long periods) {
  const auto n = static_cast<std::size_t>(std::max(periods, 1L));
  return (n + kTraceRows - 1) / kTraceRows;
}

SimResult simulate(const design::Design& d, const RunOptions& run_opt) {
  Prepared pr = prepare(d, run_opt);
  SimResult r = run(pr, run_opt.seed, run_opt.record, run_opt.record_events);
  if (r.runtime_status != 0) throw InputError(runtime_rejection(r.runtime_status));
  return r;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  double rank = std::ceil(p / 100.0 * static_cast<double>(v.size()));
  std::size_t i = rank < 1 ? 0 : static_cast<std::size_t>(rank) - 1;
  return v[std::min(i, v.size() - 1)];
}

MonteCarloResult monte_carlo(const design::Design& d, const RunOptions& opt, int runs, unsigned threads,
                             const ProgressFn& progress) {
  if (runs < 1 || runs > 1000000) throw InputError(fmt::format("runs must be in [1, 1000000], got {}", runs));
  Prepared pr = prepare(d, opt);
  {
    wncs_controller probe;
    int st = wncs_ctrl_init(&probe, &pr.cfg, 0);
    if (st != 0) throw InputError(runtime_rejection(st));
  }
  if (threads > 1024) throw InputError(fmt::format("threads must be in [0, 1024] (0: all cores), got {}", threads));
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::min<unsigned>(threads, static_cast<unsigned>(runs));
  MonteCarloResult mc;
  mc.runs = runs;
  mc.threads = threads;
  mc.per_run.resize(static_cast<std::size_t>(runs));
  std::atomic<int> next{0}, completed{0};
  std::mutex error_mu;
  std::exception_ptr error;
  const auto caller = std::this_thread::get_id();
  auto worker = [&] {
    try {
      for (int i = next++; i < runs; i = next++) {
        mc.per_run[static_cast<std::size_t>(i)] =
            run(pr, mix_seed(opt.seed, static_cast<std::uint64_t>(i)), false, false).metrics;
        const int done = ++completed;
        if (progress && std::this_thread::get_id() == caller) progress(done, runs);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mu);
      if (!error) error = std::current_exception();
      next = runs;  // the others stop too
    }
  };
  std::vector<std::thread> pool;
  try {
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  } catch (const std::system_error&) {
    // A thread that cannot start (resource limits): the threads already running and this one do the
    // work; the result does not depend on the number of threads.
  }
  mc.threads = static_cast<unsigned>(pool.size()) + 1;
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  auto dist_of = [](std::vector<double> v) {
    v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
    Distribution d;
    d.count = static_cast<int>(v.size());
    if (v.empty()) {
      d.median = d.p95 = d.min = d.max = std::numeric_limits<double>::quiet_NaN();
      return d;
    }
    d.median = percentile(v, 50);
    d.p95 = percentile(v, 95);
    d.min = *std::min_element(v.begin(), v.end());
    d.max = *std::max_element(v.begin(), v.end());
    return d;
  };
  auto dist = [&](double Metrics::*f) {
    std::vector<double> v;
    v.reserve(mc.per_run.size());
    for (const auto& m : mc.per_run) v.push_back(m.*f);
    return dist_of(std::move(v));
  };
  auto step_dist = [&](double StepMetrics::*f) {
    std::vector<double> v;
    v.reserve(mc.per_run.size());
    for (const auto& m : mc.per_run) v.push_back(m.step.*f);  // NaN where undefined: left out
    return dist_of(std::move(v));
  };
  mc.step.settling_band = opt.settling_band;
  mc.step.rise_time = step_dist(&StepMetrics::rise_time);
  mc.step.settling_time = step_dist(&StepMetrics::settling_time);
  mc.step.overshoot_percent = step_dist(&StepMetrics::overshoot_percent);
  mc.step.undershoot_percent = step_dist(&StepMetrics::undershoot_percent);
  mc.step.peak = step_dist(&StepMetrics::peak);
  mc.step.peak_time = step_dist(&StepMetrics::peak_time);
  mc.step.steady_state_error = step_dist(&StepMetrics::steady_state_error);
  mc.iae = dist(&Metrics::iae);
  mc.ise = dist(&Metrics::ise);
  mc.overshoot_percent = dist(&Metrics::overshoot_percent);
  mc.settling_time = dist(&Metrics::settling_time);
  mc.steady_state_error = dist(&Metrics::steady_state_error);
  mc.duty_min_percent = dist(&Metrics::duty_min_percent);
  mc.duty_max_percent = dist(&Metrics::duty_max_percent);
  mc.saturation_percent = dist(&Metrics::saturation_percent);
  int stable = 0, osc = 0;
  for (const auto& m : mc.per_run) {
    stable += m.stable;
    osc += m.oscillating;
  }
  mc.stable_share = static_cast<double>(stable) / runs;
  mc.oscillating_share = static_cast<double>(osc) / runs;
  return mc;
}

}  // namespace wncs::sim
