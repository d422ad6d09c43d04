#include "wncs/tune/request.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "wncs/core/error.hpp"

namespace wncs::tune {

design::PlantCharacter refuse_unreachable(const System& sys, double r) {
  const design::PlantCharacter c = design::plant_character(sys);
  if (c.dc_gain && *c.dc_gain < 0 && !c.unstable)
    throw InputError(
        fmt::format("the plant is {}: a PI with Kp, Ki > 0 (what design pi searches) is positive "
                    "feedback on it; write the plant with its output's sign flipped (negate plant.num "
                    "and the set-point){}",
                    c.describe(), sys.source.empty() ? "" : " (in " + sys.source + ")"));
  if (c.dc_gain && *c.dc_gain != 0) {
    const double uss = r / *c.dc_gain;
    if (std::isfinite(uss) && (uss < sys.pi.drive_min || uss > sys.pi.drive_max))
      throw InputError(fmt::format(
          "the plant is {}: holding the set-point r = {} needs the drive u_ss = r / G(0) = {:.6g}, outside the "
          "drive range [{}, {}] (controller.drive_min, drive_max); no controller holds it",
          c.describe(), fmt::format("{:g}", r), uss, fmt::format("{:g}", sys.pi.drive_min),
          fmt::format("{:g}", sys.pi.drive_max)));
  }
  return c;
}

namespace {

int in_range(std::optional<int> v, int def, int hi, std::string_view what) {
  if (!v) return def;
  if (*v < 1 || *v > hi) throw InputError(fmt::format("{} must be in [1, {}], got {}", what, hi, *v));
  return *v;
}

std::pair<double, double> bounds(const std::pair<double, double>& b, std::string_view what) {
  if (!(b.first > 0 && b.first <= b.second && std::isfinite(b.second)))
    throw InputError(fmt::format("{} must satisfy 0 < MIN <= MAX, got {:g}:{:g}", what, b.first, b.second));
  return b;
}

}  // namespace

PiSettings pi_settings(const Config& cfg, sim::SimOptions file, const PiRequest& req, const loop::ArgName& name) {
  PiSettings s;
  sim::SimOptions& o = s.sim;
  o = std::move(file);
  s.have_delay = cfg.has("sim.delay");  // the file's network, as every command reads it; then the request
  if (req.scenario) {
    o = sim::scenario(*req.scenario, o);
    s.have_delay = true;
  }
  if (req.predictor) o.predictor = sim::predictor_from_name(*req.predictor, name("predictor"));
  if (req.series) {
    if (o.predictor != sim::PredictorKind::csp && o.predictor != sim::PredictorKind::asp)
      throw InputError(fmt::format("{} applies to {} csp or asp", name("series"), name("predictor")));
    o.series = *req.series;
  }
  if (req.tm) {
    if (!(*req.tm >= 0 && std::isfinite(*req.tm)))
      throw InputError(fmt::format("{} must be >= 0, got {}", name("tm"), *req.tm));
    o.tm_fixed = *req.tm;
  }
  if (req.tm_max) {
    if (!(*req.tm_max >= o.tm_min && *req.tm_max <= 3600))
      throw InputError(
          fmt::format("{} must be in [tm_min = {}, 3600] s, got {}", name("tm-max"), o.tm_min, *req.tm_max));
    o.tm_max = *req.tm_max;
  }
  if (req.delay) {
    o.network = sim::parse_delay_spec(*req.delay, o.network, name("delay"));
    s.have_delay = true;
  }
  if (req.loss) {
    if (!(*req.loss >= 0 && *req.loss <= 1))
      throw InputError(fmt::format("{} must be in [0, 1], got {}", name("loss"), *req.loss));
    o.network.loss = *req.loss;
    s.loss_given = true;
  }
  // What the file leaves open comes from the user's loop (complete() fills it): a scenario and the flags give theirs.
  s.open = sim::open_settings(cfg, req.user_file);
  if (req.scenario) s.open = {};
  if (req.tm) s.open.tm_fixed = false;
  if (req.delay) s.open.delay = false;
  if (req.setpoint) {
    if (!std::isfinite(*req.setpoint))
      throw InputError(fmt::format("{} must be a finite number, got {}", name("setpoint"), *req.setpoint));
    o.setpoint = *req.setpoint;
  }
  if (req.seed) o.seed = *req.seed;

  TuneOptions& t = s.tune;
  t.objective = objective_from_name(req.objective.value_or("delay-margin"), name("objective"));
  if (t.objective == Objective::abscissa) {
    // DDE (15)-(16) is the loop without predictor (eq. 14): the check runs simulate that loop too.
    if (req.predictor && o.predictor != sim::PredictorKind::none)
      throw InputError(fmt::format("{} abscissa designs the loop without predictor (DDE (15)-(16)): {} none",
                                   name("objective"), name("predictor")));
    o.predictor = sim::PredictorKind::none;
  }
  if (req.tau) {
    if (!(*req.tau >= 0 && *req.tau <= 3600))
      throw InputError(fmt::format("{} must be in [0, 3600] s, got {}", name("tau"), *req.tau));
    t.tau = *req.tau;
    s.tau_given = true;
    s.tau_from = name("tau");
  } else if (!req.user_file) {
    s.tau_from = "the paper's 0.2 s, as analyze roots";
  }
  t.drive_bound = !req.no_drive_bound;
  if (t.objective == Objective::cost && !s.have_delay)
    throw InputError(fmt::format("{} cost needs {} SPEC or {} NAME (the random round trip of the cost)",
                                 name("objective"), name("delay"), name("scenario")));
  t.loop = loop::loop_options(o, &cfg);
  t.setpoint = o.setpoint;
  t.tm_initial = o.tm_initial;
  t.seed = o.seed;
  t.duration = o.duration;
  if (req.kp_range) std::tie(t.kp_min, t.kp_max) = bounds(*req.kp_range, name("kp-range"));
  if (req.ki_range) std::tie(t.ki_min, t.ki_max) = bounds(*req.ki_range, name("ki-range"));
  if (req.cost_weights) {
    if (!(*req.cost_weights >= 0 && std::isfinite(*req.cost_weights)))
      throw InputError(fmt::format("{} must be >= 0, got {}", name("cost-weights"), *req.cost_weights));
    t.rho = *req.cost_weights;
  }
  if (req.cost_slack) {
    if (!(*req.cost_slack >= 0 && *req.cost_slack <= 100))
      throw InputError(fmt::format("{} must be in [0, 100], got {}", name("cost-slack"), *req.cost_slack));
    t.cost_slack = *req.cost_slack;
  }
  t.starts = in_range(req.starts, t.starts, 100, name("starts"));
  t.max_evals = in_range(req.max_evals, t.max_evals, 10000, name("max-evals"));
  if (t.max_evals < 4) throw InputError(fmt::format("{} must be >= 4", name("max-evals")));
  t.runs = in_range(req.iae_runs, t.runs, 100000, name("iae-runs"));
  if (req.max_overshoot) {
    if (!(*req.max_overshoot > 0 && *req.max_overshoot <= 1e6))
      throw InputError(fmt::format("{} must be a percentage > 0, got {}", name("max-overshoot"), *req.max_overshoot));
    t.max_overshoot = *req.max_overshoot;
  }
  s.runs = in_range(req.runs, 200, 1000000, name("runs"));
  return s;
}

void complete(PiSettings& s, const Config& cfg, const System& sys) {
  s.duration = sim::fill_open_settings(s.sim, sys, s.open);
  s.tune.duration = s.sim.duration;
  s.tune.loop.tm_fixed = s.sim.tm_fixed;
  if (!s.tau_given && s.tau_from.empty()) {  // a user's file: the abscissa at the delay's largest round trip
    s.tune.tau = sim::largest_round_trip(s.sim.network);
    s.tau_from = fmt::format("the largest round trip of delay {}{}", sim::describe(s.sim.network),
                             s.open.delay ? ", the default link: no [sim] delay in the file" : "");
  }
  s.plant = refuse_unreachable(sys, s.sim.setpoint);
  if (s.have_delay && s.sim.network.loss > 0)
    throw InputError(fmt::format(
        "packet loss {:g}{} is not modelled by the jump-linear analysis of design pi's figures: design for the loop "
        "without loss (--loss 0) and check the lossy loop with simulate --runs N",
        s.sim.network.loss, s.loss_given ? " (--loss)" : cfg.where("sim.loss")));
  if (s.have_delay) s.tune.delay = loop::round_trip_distribution(s.sim.network, sys.T);
  s.tune.sim = sim::make_design(sys, s.sim, sim::design_source(cfg));
}

std::string infeasible_message(const TuneOptions& t, const TuneResult& r) {
  const std::string requirement = t.max_overshoot > 0              ? "with the overshoot requirement"
                                  : t.objective == Objective::cost ? "mean-square stable under the delay"
                                  : t.objective == Objective::iae  ? "stable in every run"
                                  : t.objective == Objective::abscissa
                                      ? fmt::format("a stable DDE (15)-(16) at tau = {:g} s", t.tau)
                                      : "stable at round trip 0, nominal cost kept";
  return fmt::format("no gains in Kp [{:g}, {:g}], Ki [{:g}, {:g}] meet the {} requirements ({}; {} evaluations)",
                     t.kp_min, t.drive_bound ? std::min(t.kp_max, r.kp_max_drive) : t.kp_max, t.ki_min, t.ki_max,
                     objective_name(t.objective), requirement, r.evaluations);
}

sim::MonteCarloResult check_gains(design::Design d, double kp, double ki, const sim::RunOptions& run, int runs) {
  d.system.pi.kp = kp;
  d.system.pi.ki = ki;
  return sim::monte_carlo(d, run, runs);
}

sim::RunOptions check_run_options(const PiSettings& s) {
  sim::RunOptions run;
  run.duration = s.sim.duration;
  run.seed = s.sim.seed;
  run.record = false;
  return run;
}

}  // namespace wncs::tune
