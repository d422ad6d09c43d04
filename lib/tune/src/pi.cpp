#include "wncs/tune/pi.hpp"

#include <fmt/format.h>
#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "wncs/core/error.hpp"
#include "wncs/loop/constant.hpp"
#include "wncs/sim/loop.hpp"

namespace wncs::tune {

namespace {

constexpr double kInfeasible = 1e12;
constexpr int kPolishRestarts = 8;  // abscissa: SBPLX restarts from the best point  // objective of a candidate that
                                    // breaks a requirement (plus its violation)

System with_gains(const System& sys, double kp, double ki) {
  System s = sys;
  s.pi.kp = kp;
  s.pi.ki = ki;
  return s;
}

/// Nominal step cost: the delay-free loop (round trip 0, no predictor: an exact Smith predictor's output
/// vanishes without delay, while csp/asp's tau filters at t_m = 0 keep a marginal pole at z = -1), one
/// mode, E sum e^2 T of the step r.
double nominal_cost(const loop::LoopModel& with_predictor, double r) {
  const loop::LoopModel m(with_predictor.system(), loop::LoopOptions{});
  loop::RoundTripDistribution zero{{0}, {1.0}, "constant 0"};
  loop::JumpOptions jo;
  jo.setpoint = r;
  jo.tol = 1e-9;
  const auto j = loop::analyze_jump(m, zero, jo);
  return j.ms_stable ? j.cost_error : std::numeric_limits<double>::infinity();
}

/// Ki >= u_ss / i_thres, u_ss = r den(0) / num(0) (0 when the plant integrates or i_thres is not set).
double integral_clamp_bound(const System& sys, double r) {
  const auto& tf = sys.plant.tf;
  if (tf.num.c.empty() || tf.den.c.empty() || tf.num.c[0] == 0.0 || !(sys.pi.i_thres > 0)) return 0.0;
  const double uss = std::abs(r * tf.den.c[0] / tf.num.c[0]);
  return std::isfinite(uss) ? uss / sys.pi.i_thres : 0.0;
}

struct Context {
  const System* sys;
  const TuneOptions* opt;
  double ref_nominal = 0;
  int evals = 0;
  double best = std::numeric_limits<double>::infinity();
  double best_kp = 0, best_ki = 0;
  int budget = 0;  // evaluations planned (for progress)
};

/// The full nonlinear loop with gains (kp, ki): o.runs Monte Carlo runs, the same seeds for every candidate.
auto simulate_gains(const TuneOptions& o, double kp, double ki) {
  design::Design d = *o.sim;
  d.system.pi.kp = kp;
  d.system.pi.ki = ki;
  sim::RunOptions run;
  run.duration = o.duration;
  run.seed = o.seed;
  run.record = false;
  return sim::monte_carlo(d, run, o.runs);
}

double objective_value(Context& c, double kp, double ki) {
  const TuneOptions& o = *c.opt;
  const System s = with_gains(*c.sys, kp, ki);
  ++c.evals;
  try {
    if (o.objective == Objective::abscissa && o.max_overshoot <= 0) return loop_abscissa(s, o.tau).value;
    if (o.max_overshoot > 0) {
      // The overshoot requirement, by simulation of the full loop (the same seeds for every candidate).
      const double ov = simulate_gains(o, kp, ki).overshoot_percent.median;
      if (ov > o.max_overshoot) return kInfeasible * (1 + ov / o.max_overshoot);
    }
    const loop::LoopModel m(s, o.loop);
    switch (o.objective) {
      case Objective::delay_margin: {
        const auto fi = loop::first_instability(m, 0.0, o.search_max);
        if (fi.max_stable_delay_samples < 0) return kInfeasible * (1 + fi.spectral_radius.front());
        const double j0 = nominal_cost(m, o.setpoint);
        const double limit = c.ref_nominal * (1 + o.cost_slack);
        if (!(j0 <= limit)) return kInfeasible * (1 + (std::isfinite(j0) ? j0 / limit : 1e3));
        const double rho_next = fi.limited ? 1.0 : fi.spectral_radius.back();
        return -(fi.max_stable_delay_samples + 1.0 / std::max(rho_next, 1.0));
      }
      case Objective::cost: {
        loop::JumpOptions jo;
        jo.rho = o.rho;
        jo.tm_initial = o.tm_initial;
        jo.setpoint = o.setpoint;
        jo.tol = 1e-8;
        const auto r = loop::analyze_jump(m, *o.delay, jo);
        if (!r.ms_stable) return kInfeasible * (1 + r.ms_spectral_radius);
        return r.cost;
      }
      case Objective::iae: {
        const auto mc = simulate_gains(o, kp, ki);
        if (mc.stable_share < 1.0) return kInfeasible * (2 - mc.stable_share);
        return mc.iae.median;
      }
      case Objective::abscissa: return loop_abscissa(s, o.tau).value;  // DDE (15)-(16) at tau
    }
  } catch (const InputError&) {
    // a solver that did not converge at this candidate: treat it as infeasible
  }
  return kInfeasible * 3;
}

double nlopt_objective(unsigned n, const double* x, double* grad, void* data) {
  (void)n;
  (void)grad;
  auto& c = *static_cast<Context*>(data);
  const double kp = std::exp(x[0]), ki = std::exp(x[1]);
  const double f = objective_value(c, kp, ki);
  if (f < c.best) {
    c.best = f;
    c.best_kp = kp;
    c.best_ki = ki;
  }
  if (c.opt->progress) c.opt->progress(c.evals, c.budget, c.best);
  return f;
}

std::string result_name(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS: return "SUCCESS";
    case NLOPT_STOPVAL_REACHED: return "STOPVAL_REACHED";
    case NLOPT_FTOL_REACHED: return "FTOL_REACHED";
    case NLOPT_XTOL_REACHED: return "XTOL_REACHED";
    case NLOPT_MAXEVAL_REACHED: return "MAXEVAL_REACHED";
    case NLOPT_MAXTIME_REACHED: return "MAXTIME_REACHED";
    case NLOPT_ROUNDOFF_LIMITED: return "ROUNDOFF_LIMITED";
    case NLOPT_FORCED_STOP: return "FORCED_STOP";
    default: return fmt::format("FAILURE ({})", static_cast<int>(r));
  }
}

}  // namespace

Objective objective_from_name(const std::string& name, const std::string& what) {
  if (name == "delay-margin") return Objective::delay_margin;
  if (name == "cost") return Objective::cost;
  if (name == "iae") return Objective::iae;
  if (name == "abscissa") return Objective::abscissa;
  throw InputError(fmt::format("{} must be delay-margin, cost, iae or abscissa, got '{}'", what, name));
}

std::string objective_name(Objective o) {
  switch (o) {
    case Objective::delay_margin: return "delay-margin";
    case Objective::cost: return "cost";
    case Objective::iae: return "iae";
    case Objective::abscissa: return "abscissa";
  }
  return "?";
}

Figures evaluate(const System& sys, const TuneOptions& opt, double kp, double ki) {
  Figures f;
  f.kp = kp;
  f.ki = ki;
  const System s = with_gains(sys, kp, ki);
  const loop::LoopModel m(s, opt.loop);
  const auto fi = loop::first_instability(m, 0.0, opt.search_max);
  f.margin_samples = fi.max_stable_delay_samples;
  f.margin = fi.max_stable_delay;
  f.margin_limited = fi.limited;
  f.nominal_cost = nominal_cost(m, opt.setpoint);
  if (opt.delay) {
    loop::JumpOptions jo;
    jo.rho = opt.rho;
    jo.tm_initial = opt.tm_initial;
    jo.setpoint = opt.setpoint;
    const auto r = loop::analyze_jump(m, *opt.delay, jo);
    f.has_delay = true;
    f.ms_spectral_radius = r.ms_spectral_radius;
    f.ms_stable = r.ms_stable;
    f.cost = r.cost;
  }
  try {
    f.abscissa = loop_abscissa(s, opt.tau);
    f.has_abscissa = true;
  } catch (const InputError&) {
    // no loop DDE (a neutral plant) or no verified root: the figure is left out
  }
  return f;
}

TuneResult tune_pi(const System& sys, const TuneOptions& opt) {
  if (!(opt.kp_min > 0 && opt.kp_min <= opt.kp_max && opt.ki_min > 0 && opt.ki_min <= opt.ki_max) ||
      !std::isfinite(opt.kp_max) || !std::isfinite(opt.ki_max))
    throw InputError(fmt::format("gain bounds must satisfy 0 < min <= max (finite): Kp in [{}, {}], Ki in [{}, {}]",
                                 opt.kp_min, opt.kp_max, opt.ki_min, opt.ki_max));
  if (opt.objective == Objective::cost && !opt.delay) throw InputError("--objective cost needs --delay DIST");
  if ((opt.objective == Objective::iae || opt.max_overshoot > 0) && !opt.sim)
    throw InputError("--objective iae and --max-overshoot need the simulated design");
  if (!(opt.tau >= 0) || !std::isfinite(opt.tau))
    throw InputError(fmt::format("the abscissa's delay tau must be finite and >= 0, got {}", opt.tau));
  if (opt.objective == Objective::abscissa && opt.loop.predictor != loop::Predictor::none)
    throw InputError("--objective abscissa designs the loop without predictor (DDE (15)-(16)): use --predictor none");
  if (opt.starts < 1 || opt.max_evals < 4) throw InputError("tuning needs >= 1 start and >= 4 evaluations per start");
  if (!(opt.setpoint != 0) || !std::isfinite(opt.setpoint)) throw InputError("the step r must be finite and nonzero");
  TuneResult res;
  res.kp_max_drive = sys.pi.drive_max / std::abs(opt.setpoint);
  const double kp_hi = opt.drive_bound ? std::min(opt.kp_max, res.kp_max_drive) : opt.kp_max;
  res.kp_hi = kp_hi;
  if (kp_hi < opt.kp_min)
    throw InputError(
        fmt::format("the drive range allows Kp <= drive_max / |r| = {:.6g}, below the bound Kp >= {} "
                    "(--no-drive-bound allows a saturated start)",
                    kp_hi, opt.kp_min));
  TuneOptions o = opt;
  if (o.search_max <= 0) {
    const auto fi = loop::first_instability(loop::LoopModel(sys, o.loop), 0.0, 2000);
    o.search_max = 3 * std::max(fi.max_stable_delay_samples, 0) + 10;
  }
  Context c{&sys, &o};
  c.budget = opt.max_evals * (opt.starts + (opt.objective == Objective::abscissa ? kPolishRestarts : 0));
  if (opt.objective == Objective::delay_margin) {
    c.ref_nominal = nominal_cost(loop::LoopModel(sys, o.loop), o.setpoint);
    if (!std::isfinite(c.ref_nominal))
      throw InputError(
          "the reference gains are unstable at a round trip of 0: no nominal cost to keep (give other [controller] "
          "gains)");
  }
  // The integral clamp of Algorithm 1 (|I| <= i_thres) caps the integral's drive at Ki i_thres: below
  // Ki = u_ss / i_thres (u_ss = r / G(0), the drive that holds the set-point) the loop cannot reach the
  // set-point at all (a steady error; the fig12 iae design sits on this bound). A lower bound on Ki.
  res.ki_min_integral = integral_clamp_bound(sys, opt.setpoint);
  const double ki_lo = std::max(opt.ki_min, res.ki_min_integral);
  res.ki_lo = ki_lo;
  if (ki_lo > opt.ki_max)
    throw InputError(fmt::format("the integral clamp needs Ki >= u_ss / i_thres = {:.6g}, above the bound Ki <= {}",
                                 ki_lo, opt.ki_max));
  const double lo[2] = {std::log(opt.kp_min), std::log(ki_lo)};
  const double hi[2] = {std::log(kp_hi), std::log(opt.ki_max)};
  std::mt19937_64 rng(opt.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  nlopt_result last = NLOPT_FAILURE;
  auto search = [&](double* x, double step, nlopt_algorithm alg = NLOPT_LN_SBPLX) {
    nlopt_opt o = nlopt_create(alg, 2);
    nlopt_set_lower_bounds(o, lo);
    nlopt_set_upper_bounds(o, hi);
    nlopt_set_min_objective(o, nlopt_objective, &c);
    nlopt_set_xtol_abs1(o, 1e-4);
    nlopt_set_maxeval(o, opt.max_evals);
    const double steps[2] = {step, step};
    nlopt_set_initial_step(o, steps);
    double f = 0;
    last = nlopt_optimize(o, x, &f);
    nlopt_destroy(o);
  };
  for (int s = 0; s < opt.starts; ++s) {
    double x[2];
    if (s == 0) {
      x[0] = std::clamp(std::log(std::max(sys.pi.kp, 1e-300)), lo[0], hi[0]);
      x[1] = std::clamp(std::log(std::max(sys.pi.ki, 1e-300)), lo[1], hi[1]);
    } else {
      for (int k = 0; k < 2; ++k) x[k] = lo[k] + u01(rng) * (hi[k] - lo[k]);
    }
    search(x, 0.3);
  }
  // The abscissa is nonsmooth (the largest of the roots' real parts; at its minimum roots coalesce): SBPLX
  // stalls on the kink short of the minimum (-4.53 instead of -4.61 on tune_test's closed-form case).
  // Nelder-Mead restarted from the best point with fresh, halving simplices walks down it (-4.6095).
  int polished = 0;
  if (opt.objective == Objective::abscissa && c.best < kInfeasible) {
    double step = 0.1;
    for (int k = 0; k < kPolishRestarts; ++k, step *= 0.5) {
      const double before = c.best;
      double x[2] = {std::log(c.best_kp), std::log(c.best_ki)};
      search(x, step, NLOPT_LN_NELDERMEAD);
      ++polished;
      if (!(c.best < before - 1e-9 * (1 + std::abs(before))) && step < 0.02) break;
    }
  }
  res.algorithm = fmt::format(
      "NLopt SBPLX in (ln Kp, ln Ki), {} start(s) (the reference gains, then seeded random points){}, "
      "<= {} evaluations each",
      opt.starts,
      polished > 0 ? fmt::format(", then {} Nelder-Mead restart(s) from the best point", polished) : std::string(),
      opt.max_evals);
  res.termination = result_name(last);
  res.evaluations = c.evals;
  res.feasible = c.best < kInfeasible && (opt.objective != Objective::abscissa || c.best < 0);
  res.reference = evaluate(sys, o, sys.pi.kp, sys.pi.ki);
  res.reference.objective = objective_value(c, sys.pi.kp, sys.pi.ki);
  res.designed = evaluate(sys, o, c.best_kp, c.best_ki);
  res.designed.objective = c.best;
  res.evaluations = c.evals - 1;
  if (opt.objective == Objective::delay_margin) {
    res.reference.objective = -res.reference.objective;
    res.designed.objective = -res.designed.objective;
  }
  return res;
}

std::string replace_gains(const std::string& text, double kp, double ki, const std::string& comment) {
  std::istringstream in(text);
  std::string line, out, section;
  bool did_kp = false, did_ki = false;
  auto key_of = [](const std::string& l) {
    const auto b = l.find_first_not_of(" \t");
    if (b == std::string::npos) return std::string();
    const auto e = l.find_first_of(" \t=", b);
    return l.substr(b, e == std::string::npos ? std::string::npos : e - b);
  };
  while (std::getline(in, line)) {
    const auto b = line.find_first_not_of(" \t");
    if (b != std::string::npos && line[b] == '[') section = line.substr(b, line.find(']', b) + 1 - b);
    if (section == "[controller]" && line.find('=') != std::string::npos) {
      const std::string k = key_of(line);
      if (k == "kp") {
        out += fmt::format("kp = {}    # {}\n", kp, comment);
        did_kp = true;
        continue;
      }
      if (k == "ki") {
        out += fmt::format("ki = {}    # {}\n", ki, comment);
        did_ki = true;
        continue;
      }
    }
    out += line + "\n";
  }
  if (!did_kp || !did_ki)
    throw InputError("--write-config: the system file has no [controller] kp and ki lines to replace");
  return out;
}

}  // namespace wncs::tune
