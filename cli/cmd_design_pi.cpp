// wncs design pi: tune Kp and Ki of eq. (3) for the loop with its predictor and the delay it will meet
// (lib/tune): the largest stable constant delay, the expected step cost of the jump-linear loop
// under a random delay, or the median IAE of Monte Carlo runs; the paper's (the system file's) gains and
// the designed ones side by side, checked by `simulate --runs N` with the same seeds.
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "options.hpp"
#include "plant_note.hpp"
#include "progress.hpp"
#include "render/table.hpp"
#include "sim_help.hpp"
#include "wncs/core/config.hpp"
#include "wncs/core/system.hpp"
#include "wncs/loop/jump.hpp"
#include "wncs/sim/defaults.hpp"
#include "wncs/sim/loop.hpp"
#include "wncs/tune/pi.hpp"

namespace wncs::cli {
namespace {

using render::num;

std::pair<double, double> parse_bounds(const std::string& s, std::string_view what) {
  const auto c = s.find(':');
  if (c == std::string::npos) throw UsageError(fmt::format("{} must be MIN:MAX, got '{}'", what, s));
  const double a = parse_number(s.substr(0, c), what), b = parse_number(s.substr(c + 1), what);
  if (!(a > 0 && a <= b)) throw UsageError(fmt::format("{} must satisfy 0 < MIN <= MAX, got '{}'", what, s));
  return {a, b};
}

int positive_int(const po::variables_map& vm, const char* key, int def, int hi) {
  if (!vm.count(key)) return def;
  const int v = vm[key].as<int>();
  if (v < 1 || v > hi) throw UsageError(fmt::format("--{} must be in [1, {}], got {}", key, hi, v));
  return v;
}

struct Check {
  sim::MonteCarloResult mc;
};

sim::MonteCarloResult check_runs(design::Design d, double kp, double ki, const sim::RunOptions& run, int runs) {
  d.system.pi.kp = kp;
  d.system.pi.ki = ki;
  return sim::monte_carlo(d, run, runs);
}

/// Say what the plant is and refuse what a PI with Kp, Ki > 0 cannot do on it: a stable plant with a negative
/// DC gain (positive feedback), or a set-point whose holding drive u_ss = r / G(0) lies outside the drive range.
/// An unstable plant whose set-point is reachable is designed (the searches keep only stabilising gains) and
/// said so on stderr.
PlantCharacter refuse_unreachable(const System& sys, double r) {
  const PlantCharacter c = plant_character(sys);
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
          c.describe(), num(r), uss, num(sys.pi.drive_min), num(sys.pi.drive_max)));
  }
  if (c.unstable) std::cerr << fmt::format("wncs design pi: note: the plant is {}\n", c.describe());
  return c;
}

}  // namespace

int cmd_design_pi(const Args& args) {
  po::options_description desc("Options");
  desc.add_options()(
      "objective", po::value<std::string>()->default_value("delay-margin")->value_name("NAME"),
      "delay-margin (largest stable constant round trip, nominal step cost kept), cost (expected step "
      "cost J under --delay, mean-square stable), iae (median IAE of --iae-runs simulations), abscissa (spectral "
      "abscissa of DDE (15)-(16) at --tau, no predictor)")("scenario", po::value<std::string>()->value_name("NAME"),
                                                           "fig10, fig11 or fig12: predictor and delay as simulate's")(
      "predictor", po::value<std::string>()->value_name("KIND"),
      "none | csp | asp | dsp (default: the system file's [sim], asp)")(
      "series", po::value<std::string>()->value_name("NAME"), "csp/asp: the delay approximant (default: dfr)")(
      "tm", po::value<std::string>()->value_name("SECONDS"), "csp: the fixed model delay (default: 0.06)")(
      "tm-max", po::value<std::string>()->value_name("SECONDS"),
      "asp/dsp: clamp of the estimate; dsp's line length (default: [sim] tm_max of the file, else 1)")(
      "delay", po::value<std::string>()->value_name("SPEC"),
      "the random round trip as simulate takes it (uniform:MIN:MAX, constant:RTT, bursty:..., trace:FILE; default: "
      "[sim] delay of the file, else none); required for cost, and adds the mean-square figures to the report")(
      "loss", po::value<std::string>()->value_name("P"),
      "loss probability per message and direction (default: [sim] loss of the file, else 0); the mean-square "
      "figures need 0: the jump-linear analysis does not model loss")(
      "no-drive-bound",
      "lift the hard constraint Kp |r| <= drive_max (the step's first drive within the drive range): a saturated "
      "start; the simulations that judge the design keep the drive clamp")(
      "kp-range", po::value<std::string>()->value_name("MIN:MAX"), "bounds on Kp (default: 0.01:10)")(
      "ki-range", po::value<std::string>()->value_name("MIN:MAX"), "bounds on Ki per sample (default: 0.0001:2)")(
      "cost-weights", po::value<std::string>()->value_name("RHO"),
      "cost: J = E sum (e^2 + RHO (u - u_ss)^2) T (default: 0)")(
      "cost-slack", po::value<std::string>()->value_name("S"),
      "delay-margin: the nominal step cost (round trip 0) may exceed the reference gains' by this fraction (default: "
      "0.25)")("setpoint", po::value<std::string>()->value_name("R"), "the step r (default: [controller] setpoint)")(
      "starts", po::value<int>()->value_name("N"),
      "NLopt starts: the reference gains, then seeded random points (default: 3)")(
      "max-evals", po::value<int>()->value_name("N"), "evaluations per start (default: 40)")(
      "seed", po::value<unsigned long long>()->value_name("N"),
      "seed of the random starts and of every simulation (default: 1)")(
      "runs", po::value<int>()->value_name("N"),
      "runs of the simulate check of both gain pairs, same seeds (default: 200)")(
      "iae-runs", po::value<int>()->value_name("N"),
      "iae and --max-overshoot: runs per evaluation, common random numbers (default: 40)")(
      "max-overshoot", po::value<std::string>()->value_name("PERCENT"),
      "requirement for any objective: the median overshoot of --iae-runs simulations <= PERCENT")(
      "write-config", po::value<std::string>()->value_name("FILE"),
      "write the system file (--config, or the paper's) with the designed [controller] kp and ki")(
      "tau", po::value<std::string>()->value_name("SECONDS"),
      "the network delay of DDE (15)-(16) for the abscissa (objective and figure), plus the plant's dead time "
      "(default: the largest round trip of the delay; the built-in paper system: 0.2, as analyze roots)")(
      "quiet,q",
      "no progress line on stderr (shown only on a terminal, for a design running "
      "over 1 s)");
  auto parsed = parse(
      args, desc,
      "[--objective delay-margin|cost|iae|abscissa] [--scenario NAME] [--predictor KIND] [--delay SPEC] "
      "[--write-config FILE]",
      "Tunes Kp and Ki of the PI of eq. (3) (u = Kp e + Ki sum e, per sample) for the sampled loop of Fig. 6\n"
      "with its Smith predictor (the loop `wncs analyze loop` analyses), with NLopt (derivative-free SBPLX in\n"
      "ln Kp, ln Ki; the system file's gains and seeded random points as starts). Objectives:\n"
      "  delay-margin  maximise the largest stable constant round trip D (samples; D + 1/rho(D+1) between whole\n"
      "                samples), keeping the nominal step cost (round trip 0) within 25 % of the reference\n"
      "                gains' (--cost-slack): small gains alone would give any margin and a sluggish loop;\n"
      "  cost          minimise the expected step cost J of the jump-linear loop under --delay (analyze loop\n"
      "                --delay), subject to mean-square stability; J = E sum (e^2 + rho (u - u_ss)^2) T,\n"
      "                rho = --cost-weights (default 0), from the firmware's start (analyze loop --delay);\n"
      "  iae           minimise the median IAE of --iae-runs simulations of the full loop (clamps, estimator),\n"
      "                the same seeds for every candidate;\n"
      "  abscissa      minimise the spectral abscissa (real part of the rightmost root, lib/tds's roots as\n"
      "                `analyze roots`) of DDE (15)-(16), the loop without predictor, at the delay --tau\n"
      "                (default 0.2 s), with the PI's integral per second Ki / T: nonsmooth, so SBPLX starts,\n"
      "                then Nelder-Mead restarts from the best point; --predictor must be none (the\n"
      "                default for this objective).\n"
      "Constraints: the gain bounds, the drive range (the step's first drive Kp r <= drive_max; --no-drive-bound\n"
      "lifts it), the integral\n"
      "clamp (Ki i_thres >= u_ss = r / G(0), else the set-point is out of the integral's reach) and, with\n"
      "--max-overshoot, the median overshoot of --iae-runs simulations.\n"
      "The report puts the reference (system file's, by default the paper's) gains and the designed ones side\n"
      "by side: largest stable constant delay, nominal cost, mean-square spectral radius and J under --delay,\n"
      "the spectral abscissa of DDE (15)-(16) at --tau with its rightmost root and residual,\n"
      "and a check by `simulate --runs N` with the same seeds (IAE, overshoot and settling medians).\n"
      "Exit 3 when no gain pair in the bounds meets the requirements. Deterministic for a given --seed.\n"
      "JSON keys: objective, predictor, delay, reference {kp, ki, margin_samples, margin, nominal_cost,\n"
      "ms_spectral_radius, ms_stable, cost, abscissa {tau, value, root {re, im}, residual, multiplicity}, objective,\n"
      "check {iae_median, overshoot_median, settling_median, stable_share}}, designed {...}, tau, kp_max_drive, "
      "ki_min_integral, evaluations, algorithm, termination,\n"
      "runs, seed.",
      "  wncs design pi --predictor none --objective delay-margin\n"
      "  wncs design pi --scenario fig12 --objective cost\n"
      "  wncs design pi --scenario fig12 --objective iae --iae-runs 40\n"
      "  wncs design pi --objective abscissa --tau 0.2\n"
      "  wncs design pi --scenario fig12 --objective cost --write-config tuned.toml && wncs simulate --config "
      "tuned.toml --scenario fig12\n",
      true, nullptr, [&](const Config& c) { return sim_help_defaults(c, desc); });
  if (!parsed) return 0;
  const auto& vm = parsed->vm;
  if (parsed->format == Format::csv) throw UsageError("design pi writes --format table or json");
  const Config cfg = load_config(*parsed);
  const System sys = system_from_config(cfg);
  sim::SimOptions o = sim::design_settings(cfg, sys);
  bool have_delay = cfg.has("sim.delay");  // the file's network, as every command reads it; then the flags
  if (vm.count("scenario")) {
    o = usage_choice([&] { return sim::scenario(vm["scenario"].as<std::string>(), o); });
    have_delay = true;
  }
  if (vm.count("predictor"))
    o.predictor = usage_choice([&] { return sim::predictor_from_name(vm["predictor"].as<std::string>()); });
  if (vm.count("series")) {
    if (o.predictor != sim::PredictorKind::csp && o.predictor != sim::PredictorKind::asp)
      throw UsageError("--series applies to --predictor csp or asp");
    o.series = vm["series"].as<std::string>();
  }
  if (vm.count("tm")) {
    o.tm_fixed = parse_duration(vm["tm"].as<std::string>(), "--tm");
    if (o.tm_fixed < 0) throw UsageError(fmt::format("--tm must be >= 0, got {}", o.tm_fixed));
  }
  if (vm.count("tm-max")) {
    o.tm_max = parse_duration(vm["tm-max"].as<std::string>(), "--tm-max");
    if (!(o.tm_max >= o.tm_min && o.tm_max <= 3600))
      throw UsageError(fmt::format("--tm-max must be in [tm_min = {}, 3600] s, got {}", o.tm_min, o.tm_max));
  }
  if (vm.count("delay")) {
    o.network = usage_choice([&] { return sim::parse_delay_spec(vm["delay"].as<std::string>(), o.network); });
    have_delay = true;
  }
  if (vm.count("loss")) {
    o.network.loss = parse_number(vm["loss"].as<std::string>(), "--loss");
    check_flag_value(OptionType::number, Range::closed(0, 1), o.network.loss, "--loss");
  }
  if (vm.count("setpoint")) o.setpoint = parse_number(vm["setpoint"].as<std::string>(), "--setpoint");
  if (vm.count("seed")) o.seed = vm["seed"].as<unsigned long long>();
  // What the file leaves open, from the user's loop (sim/defaults.hpp): the simulations' duration from the loop's
  // time scale, csp's t_m from the delay's mean round trip; a scenario and the flags give theirs.
  sim::OpenSettings open = sim::open_settings(cfg, parsed->config_path.has_value());
  if (vm.count("scenario")) open = {};
  if (vm.count("tm")) open.tm_fixed = false;
  if (vm.count("delay")) open.delay = false;
  const sim::DurationBasis duration = sim::fill_open_settings(o, sys, open);
  const PlantCharacter plant = refuse_unreachable(sys, o.setpoint);
  if (have_delay && o.network.loss > 0)
    throw InputError(fmt::format(
        "packet loss {}{} is not modelled by the jump-linear analysis of design pi's figures: design for the loop "
        "without loss (--loss 0) and check the lossy loop with simulate --runs N",
        num(o.network.loss), vm.count("loss") ? " (--loss)" : cfg.where("sim.loss")));

  tune::TuneOptions t;
  t.objective = usage_choice([&] { return tune::objective_from_name(vm["objective"].as<std::string>()); });
  if (t.objective == tune::Objective::abscissa) {
    // DDE (15)-(16) is the loop without predictor (eq. 14): the check runs simulate that loop too.
    if (vm.count("predictor") && o.predictor != sim::PredictorKind::none)
      throw UsageError("--objective abscissa designs the loop without predictor (DDE (15)-(16)): --predictor none");
    o.predictor = sim::PredictorKind::none;
  }
  // The abscissa's network delay: --tau, else the largest round trip of the design's delay (the default link when
  // the file has none, said so); the built-in paper system keeps analyze roots' 0.2 s.
  std::string tau_from = "--tau";
  if (vm.count("tau")) {
    t.tau = parse_duration(vm["tau"].as<std::string>(), "--tau");
    if (!(t.tau >= 0 && t.tau <= 3600)) throw UsageError(fmt::format("--tau must be in [0, 3600] s, got {}", t.tau));
  } else if (parsed->config_path) {
    t.tau = sim::largest_round_trip(o.network);
    tau_from = fmt::format("the largest round trip of delay {}{}", sim::describe(o.network),
                           open.delay ? ", the default link: no [sim] delay in the file" : "");
  } else {
    tau_from = "the paper's 0.2 s, as analyze roots";
  }
  t.drive_bound = vm.count("no-drive-bound") == 0;
  if (t.objective == tune::Objective::cost && !have_delay)
    throw UsageError("--objective cost needs --delay SPEC or --scenario NAME (the random round trip of the cost)");
  t.loop.predictor = o.predictor;
  t.loop.series = o.series;
  t.loop.tm_fixed = o.tm_fixed;
  t.loop.tm_min = o.tm_min;
  t.loop.tm_max = o.tm_max;
  t.loop.fractional = o.fractional;
  t.loop.config = &cfg;
  t.setpoint = o.setpoint;
  t.tm_initial = o.tm_initial;
  t.seed = o.seed;
  t.duration = o.duration;
  if (have_delay) t.delay = loop::round_trip_distribution(o.network, sys.T);
  if (vm.count("kp-range")) std::tie(t.kp_min, t.kp_max) = parse_bounds(vm["kp-range"].as<std::string>(), "--kp-range");
  if (vm.count("ki-range")) std::tie(t.ki_min, t.ki_max) = parse_bounds(vm["ki-range"].as<std::string>(), "--ki-range");
  if (vm.count("cost-weights")) {
    t.rho = parse_number(vm["cost-weights"].as<std::string>(), "--cost-weights");
    if (t.rho < 0) throw UsageError(fmt::format("--cost-weights must be >= 0, got {}", t.rho));
  }
  if (vm.count("cost-slack")) {
    t.cost_slack = parse_number(vm["cost-slack"].as<std::string>(), "--cost-slack");
    if (!(t.cost_slack >= 0 && t.cost_slack <= 100))
      throw UsageError(fmt::format("--cost-slack must be in [0, 100], got {}", t.cost_slack));
  }
  t.starts = positive_int(vm, "starts", t.starts, 100);
  t.max_evals = positive_int(vm, "max-evals", t.max_evals, 10000);
  if (t.max_evals < 4) throw UsageError("--max-evals must be >= 4");
  t.runs = positive_int(vm, "iae-runs", t.runs, 100000);
  if (vm.count("max-overshoot")) {
    t.max_overshoot = parse_number(vm["max-overshoot"].as<std::string>(), "--max-overshoot");
    if (!(t.max_overshoot > 0 && t.max_overshoot <= 1e6))
      throw UsageError(fmt::format("--max-overshoot must be a percentage > 0, got {}", t.max_overshoot));
  }
  const int runs = positive_int(vm, "runs", 200, 1000000);
  const design::Design d = sim::make_design(sys, o, sim::design_source(cfg));
  t.sim = d;

  Progress progress(vm.count("quiet") > 0);
  if (progress.enabled())
    t.progress = [&](int evals, int budget, double best) {
      progress.update(fmt::format("design pi --objective {}: {} of <= {} evaluations, best objective {}",
                                  tune::objective_name(t.objective), evals, budget,
                                  best < 1e11 ? num(best, 6) : std::string("(none feasible yet)")));
    };
  const tune::TuneResult r = tune::tune_pi(sys, t);
  if (!r.feasible) {
    progress.done();
    const std::string requirement = t.max_overshoot > 0                    ? "with the overshoot requirement"
                                    : t.objective == tune::Objective::cost ? "mean-square stable under the delay"
                                    : t.objective == tune::Objective::iae  ? "stable in every run"
                                    : t.objective == tune::Objective::abscissa
                                        ? fmt::format("a stable DDE (15)-(16) at tau = {} s", num(t.tau))
                                        : "stable at round trip 0, nominal cost kept";
    std::cerr << fmt::format(
        "wncs design pi: no gains in Kp [{}, {}], Ki [{}, {}] meet the {} requirements ({}; {} evaluations)\n",
        num(t.kp_min), num(t.drive_bound ? std::min(t.kp_max, r.kp_max_drive) : t.kp_max), num(t.ki_min), num(t.ki_max),
        tune::objective_name(t.objective), requirement, r.evaluations);
    return static_cast<int>(ExitCode::requirement_not_met);
  }
  // The bounds the designed gains sit on (within 1e-6 relative), said in the output.
  std::vector<std::string> active;
  auto at = [](double x, double b) { return std::abs(x - b) <= 1e-6 * std::abs(b); };
  if (t.drive_bound && r.kp_max_drive <= t.kp_max && at(r.designed.kp, r.kp_max_drive))
    active.push_back(
        fmt::format("Kp = drive_max / |r| = {} (the drive range: the step's first drive at drive_max; "
                    "--no-drive-bound lifts it)",
                    num(r.kp_max_drive, 6)));
  else if (at(r.designed.kp, r.kp_hi))
    active.push_back(fmt::format("Kp = {} (--kp-range's upper end)", num(r.kp_hi, 6)));
  if (at(r.designed.kp, t.kp_min)) active.push_back(fmt::format("Kp = {} (--kp-range's lower end)", num(t.kp_min)));
  if (r.ki_min_integral > t.ki_min && at(r.designed.ki, r.ki_lo))
    active.push_back(fmt::format("Ki = u_ss / i_thres = {} (the integral clamp's reach)", num(r.ki_min_integral, 6)));
  else if (at(r.designed.ki, r.ki_lo))
    active.push_back(fmt::format("Ki = {} (--ki-range's lower end)", num(r.ki_lo, 6)));
  if (at(r.designed.ki, t.ki_max)) active.push_back(fmt::format("Ki = {} (--ki-range's upper end)", num(t.ki_max)));
  if (progress.enabled()) progress.update(fmt::format("design pi: the simulate check, 2 x {} runs", runs));
  sim::RunOptions run;
  run.duration = o.duration;
  run.seed = o.seed;
  run.record = false;
  const sim::MonteCarloResult cref = check_runs(d, r.reference.kp, r.reference.ki, run, runs);
  const sim::MonteCarloResult cdes = check_runs(d, r.designed.kp, r.designed.ki, run, runs);
  progress.done();

  const std::string pred = sim::predictor_name(o.predictor);
  const bool has_series = o.predictor == sim::PredictorKind::csp || o.predictor == sim::PredictorKind::asp;
  std::string wrote;
  if (vm.count("write-config")) {
    const std::string out = vm["write-config"].as<std::string>();
    const std::string base = parsed->config_path ? [&] {
      std::ifstream in(*parsed->config_path);
      return std::string(std::istreambuf_iterator<char>(in), {});
    }()
                                                 : std::string(Config::builtin_default_text());
    const std::string text = tune::replace_gains(
        base, r.designed.kp, r.designed.ki,
        fmt::format("wncs design pi --objective {} (predictor {}{})", tune::objective_name(t.objective), pred,
                    have_delay ? ", delay " + sim::describe(o.network) : std::string()));
    write_file_atomic(out, text);
    wrote = fmt::format("wrote {} (the system file with the designed [controller] kp and ki)\n", out);
  }
  auto jnum = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  auto fig_json = [&](const tune::Figures& f, const sim::MonteCarloResult& mc) {
    nlohmann::ordered_json j;
    j["kp"] = f.kp;
    j["ki"] = f.ki;
    j["margin_samples"] = f.margin_samples;
    j["margin"] = f.margin;
    j["margin_limited"] = f.margin_limited;
    j["nominal_cost"] = jnum(f.nominal_cost);
    j["ms_spectral_radius"] = f.has_delay ? jnum(f.ms_spectral_radius) : nlohmann::json(nullptr);
    j["ms_stable"] = f.has_delay ? nlohmann::json(f.ms_stable) : nlohmann::json(nullptr);
    j["cost"] = f.has_delay ? jnum(f.cost) : nlohmann::json(nullptr);
    if (f.has_abscissa)
      j["abscissa"] = {{"tau", t.tau},
                       {"value", f.abscissa.value},
                       {"root", {{"re", f.abscissa.root.real()}, {"im", f.abscissa.root.imag()}}},
                       {"residual", f.abscissa.residual},
                       {"multiplicity", f.abscissa.multiplicity}};
    else
      j["abscissa"] = nullptr;
    j["objective"] = jnum(f.objective);
    j["check"] = {{"iae_median", mc.iae.median},
                  {"overshoot_median", mc.overshoot_percent.median},
                  {"settling_median", mc.settling_time.median},
                  {"stable_share", mc.stable_share}};
    return j;
  };
  if (parsed->format == Format::json) {
    nlohmann::ordered_json j;
    j["objective"] = tune::objective_name(t.objective);
    j["predictor"] = pred;
    j["series"] = has_series ? nlohmann::json(o.series) : nlohmann::json(nullptr);
    j["delay"] = have_delay ? nlohmann::json(sim::describe(o.network)) : nlohmann::json(nullptr);
    j["setpoint"] = t.setpoint;
    j["tau"] = t.tau;
    j["tau_from"] = tau_from;
    j["duration"] = o.duration;
    j["duration_from"] = duration.seconds > 0      ? "the loop's time scale"
                         : cfg.has("sim.duration") ? "[sim] duration"
                                                   : "the paper's 20 s runs";
    j["drive_bound"] = t.drive_bound;
    j["bounds_active"] = active;
    j["kp_max_drive"] = r.kp_max_drive;
    j["ki_min_integral"] = r.ki_min_integral;
    j["reference"] = fig_json(r.reference, cref);
    j["designed"] = fig_json(r.designed, cdes);
    j["evaluations"] = r.evaluations;
    j["algorithm"] = r.algorithm;
    j["termination"] = r.termination;
    j["runs"] = runs;
    j["seed"] = o.seed;
    std::cout << j.dump(2) << "\n";
    std::cerr << wrote;
    return 0;
  }
  std::cout << fmt::format("PI design for {} with predictor {}{}{}: objective {}\n", sys.source, pred,
                           has_series ? " (" + o.series + ")" : "",
                           have_delay ? ", delay " + sim::describe(o.network) : "", tune::objective_name(t.objective));
  std::cout << fmt::format("{}; {} evaluations, last start {}\n", r.algorithm, r.evaluations, r.termination);
  const double uss = plant.dc_gain ? t.setpoint / *plant.dc_gain : 0.0;  // signed: the drive that holds r
  std::cout << fmt::format(
      "constraints: Kp in [{}, {}] ({}), Ki in [{}, {}]{}{}{}\n", num(t.kp_min), num(r.kp_hi),
      t.drive_bound ? fmt::format("drive range: Kp r <= drive_max = {}", num(sys.pi.drive_max))
                    : std::string("--no-drive-bound: a saturated start allowed, the simulations clamp the drive"),
      num(r.ki_lo), num(t.ki_max),
      r.ki_min_integral > t.ki_min ? fmt::format(" (integral clamp: Ki i_thres >= {} = r / G(0) = {})",
                                                 uss < 0 ? "|u_ss|, u_ss" : "u_ss", num(uss))
                                   : "",
      t.objective == tune::Objective::delay_margin
          ? fmt::format(", nominal cost <= reference x {}", num(1 + t.cost_slack))
          : "",
      t.max_overshoot > 0 ? fmt::format(", simulated overshoot median <= {} %", num(t.max_overshoot)) : "");
  for (const auto& a : active) std::cout << "bound active: " << a << "\n";
  if (r.reference.has_abscissa && parsed->config_path)
    std::cout << fmt::format("abscissa at tau = {} s: {}\n", num(t.tau), tau_from);
  if (duration.seconds > 0)
    std::cout << fmt::format("simulations of {} s: the loop's time scale (10 x {} s + 10 x {} s, as simulate)\n",
                             num(o.duration), num(duration.tau_cl), num(duration.largest_delay));
  std::cout << "\n";
  render::Table tb({"figure", "reference gains", "designed gains"});
  auto row = [&](const std::string& name, const std::string& a, const std::string& b) { tb.add({name, a, b}); };
  row("Kp", num(r.reference.kp, 6), num(r.designed.kp, 6));
  row("Ki (per sample)", num(r.reference.ki, 6), num(r.designed.ki, 6));
  auto margin = [&](const tune::Figures& f) {
    if (f.margin_samples < 0) return std::string("unstable at 0");
    return fmt::format("{}{} samples = {} s", f.margin_limited ? ">= " : "", f.margin_samples, num(f.margin, 6));
  };
  row("largest stable constant delay", margin(r.reference), margin(r.designed));
  row(fmt::format("nominal step cost (no delay, r = {})", num(t.setpoint)), num(r.reference.nominal_cost, 6),
      num(r.designed.nominal_cost, 6));
  if (have_delay) {
    row("mean-square spectral radius", num(r.reference.ms_spectral_radius, 6), num(r.designed.ms_spectral_radius, 6));
    auto c = [&](const tune::Figures& f) { return f.ms_stable ? num(f.cost, 6) : std::string("- (not ms stable)"); };
    row(fmt::format("expected step cost J (rho = {})", num(t.rho)), c(r.reference), c(r.designed));
  }
  if (r.reference.has_abscissa && r.designed.has_abscissa) {
    row(fmt::format("spectral abscissa at tau = {} s [1/s] ({}, Ki / T)", num(t.tau),
                    parsed->config_path ? "loop without predictor" : "DDE (15)"),
        num(r.reference.abscissa.value, 6), num(r.designed.abscissa.value, 6));
    auto root = [](const tune::Figures& f) {
      const auto& a = f.abscissa;
      return fmt::format(
          "{}{} (res {:.1e})",
          a.root.imag() != 0 ? num(a.root.real(), 4) + " +- " + num(a.root.imag(), 4) + "j" : num(a.root.real(), 4),
          a.multiplicity > 1 ? fmt::format(" x{}", a.multiplicity) : "", a.residual);
    };
    row("  rightmost root", root(r.reference), root(r.designed));
  }
  row(fmt::format("simulate --runs {}: IAE median", runs), num(cref.iae.median, 6), num(cdes.iae.median, 6));
  row("  overshoot median [%]", num(cref.overshoot_percent.median, 4), num(cdes.overshoot_percent.median, 4));
  row("  settling time median [s]", num(cref.settling_time.median, 4), num(cdes.settling_time.median, 4));
  row("  stable runs [%]", num(100 * cref.stable_share, 4), num(100 * cdes.stable_share, 4));
  tb.print(std::cout);
  std::cout << fmt::format("(simulate: {} runs of {} s under delay {}, seed {}, the same seeds for both gain pairs)\n",
                           runs, num(o.duration), sim::describe(o.network), o.seed);
  std::cout << wrote;
  return 0;
}

}  // namespace wncs::cli
