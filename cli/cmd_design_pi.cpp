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
#include "flag_values.hpp"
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
#include "wncs/tune/request.hpp"

namespace wncs::cli {
namespace cmd_design_pi_impl {  // this file's own names: the CLI's sources are compiled in batches (WNCS_UNITY)
namespace {

using render::num;

std::pair<double, double> parse_bounds(const std::string& s, std::string_view what) {
  const auto c = s.find(':');
  if (c == std::string::npos) throw UsageError(fmt::format("{} must be MIN:MAX, got '{}'", what, s));
  return {parse_number(s.substr(0, c), what), parse_number(s.substr(c + 1), what)};
}

}  // namespace
}  // namespace cmd_design_pi_impl

int cmd_design_pi(const Args& args) {
  using namespace cmd_design_pi_impl;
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
  // The settings as every command reads them: the file's [sim], the scenario, the flags, checked by lib/tune
  // (request.hpp, for wncs.design.tune_pi too). A flag out of range is a usage error (exit 2); the plant
  // refused (no PI holds its set-point) an input error (exit 1).
  tune::PiRequest req;
  auto flag_range = [&](const char* flag) {
    return vm.count(flag) ? std::optional(parse_bounds(vm[flag].as<std::string>(), fmt::format("--{}", flag)))
                          : std::nullopt;
  };
  req.objective = flag_text(vm, "objective");
  req.scenario = flag_text(vm, "scenario");
  req.predictor = flag_text(vm, "predictor");
  req.series = flag_text(vm, "series");
  req.delay = flag_text(vm, "delay");
  req.tm = flag_seconds(vm, "tm");
  req.tm_max = flag_seconds(vm, "tm-max");
  req.tau = flag_seconds(vm, "tau");
  req.setpoint = flag_number(vm, "setpoint");
  req.cost_weights = flag_number(vm, "cost-weights");
  req.cost_slack = flag_number(vm, "cost-slack");
  req.max_overshoot = flag_number(vm, "max-overshoot");
  req.kp_range = flag_range("kp-range");
  req.ki_range = flag_range("ki-range");
  req.starts = flag_int(vm, "starts");
  req.max_evals = flag_int(vm, "max-evals");
  req.iae_runs = flag_int(vm, "iae-runs");
  req.runs = flag_int(vm, "runs");
  if (vm.count("seed")) req.seed = vm["seed"].as<unsigned long long>();
  req.loss = flag_number(vm, "loss");
  req.no_drive_bound = vm.count("no-drive-bound") > 0;
  req.user_file = parsed->config_path.has_value();
  const sim::SimOptions file = sim::design_settings(cfg, sys);  // a bad [sim] value: exit 1, naming file:line
  tune::PiSettings settings = usage_choice([&] { return tune::pi_settings(cfg, file, req); });
  tune::complete(settings, cfg, sys);
  if (settings.plant.unstable)
    std::cerr << fmt::format("wncs design pi: note: the plant is {}\n", settings.plant.describe());
  const sim::SimOptions& o = settings.sim;
  const bool have_delay = settings.have_delay;
  const PlantCharacter& plant = settings.plant;
  tune::TuneOptions& t = settings.tune;
  const int runs = settings.runs;
  const design::Design d = *t.sim;
  const sim::DurationBasis& duration = settings.duration;
  const std::string& tau_from = settings.tau_from;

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
    std::cerr << "wncs design pi: " << tune::infeasible_message(t, r) << "\n";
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
  const sim::RunOptions run = tune::check_run_options(settings);
  const sim::MonteCarloResult cref = tune::check_gains(d, r.reference.kp, r.reference.ki, run, runs);
  const sim::MonteCarloResult cdes = tune::check_gains(d, r.designed.kp, r.designed.ki, run, runs);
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
