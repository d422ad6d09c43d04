// wncs analyze loop: the sampled loop of Fig. 6 with its Smith predictor (none, csp, asp, dsp) as a linear
// discrete-time system in the plant's clock (lib/loop): closed-loop poles and spectral radius per constant
// round trip, the first instability, and the map over (true delay, model delay).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "analyze_loop_switched.hpp"
#include "commands.hpp"
#include "flag_values.hpp"
#include "options.hpp"
#include "render/plot.hpp"
#include "render/table.hpp"
#include "sim_help.hpp"
#include "wncs/core/number.hpp"
#include "wncs/core/system.hpp"
#include "wncs/core/text.hpp"
#include "wncs/loop/constant.hpp"
#include "wncs/loop/jump.hpp"
#include "wncs/loop/margin.hpp"
#include "wncs/loop/request.hpp"
#include "wncs/sim/defaults.hpp"
#include "wncs/sim/loop.hpp"
#include "wncs/sim/network.hpp"

namespace wncs::cli {
namespace cmd_analyze_loop_impl {  // this file's own names: the CLI's sources are compiled in batches (WNCS_UNITY)
namespace {

using render::num;

std::string poles_text(const std::vector<std::complex<double>>& p, std::size_t n) {
  std::string out;
  for (std::size_t i = 0; i < p.size() && i < n; ++i) {
    if (i > 0 && std::abs(p[i] - std::conj(p[i - 1])) < 1e-12 && p[i].imag() != 0) continue;
    if (!out.empty()) out += ", ";
    out += p[i].imag() == 0.0 ? num(p[i].real(), 5)
                              : fmt::format("{}{}{}i", num(p[i].real(), 5), "±", num(std::abs(p[i].imag()), 5));
  }
  return out;
}

/// The jump-linear loop under the design's random round trip `net` (the file's [sim] delay and loss, then --delay
/// and --loss); `from` says where it came from in the heading.
int run_jump(const Parsed& parsed, const System& sys, const loop::LoopModel& model, const loop::LoopOptions& lo,
             const sim::NetworkOptions& net, const std::string& from) {
  const auto& vm = parsed.vm;
  implausible(design::implausible_delays(net, sys.T, slowest_time_constant(sys)), vm.count("allow-implausible") > 0);
  loop::JumpRequest jr;
  jr.noise = flag_number(vm, "noise");
  jr.cost_weights = flag_number(vm, "cost-weights");
  jr.setpoint = flag_number(vm, "setpoint");
  jr.tm_initial = flag_seconds(vm, "tm-initial");
  jr.no_startup = vm.count("no-startup") > 0;
  const loop::JumpOptions jo = usage_choice([&] { return loop::jump_options(sys, jr); });  // exit 2, as every flag
  const loop::RoundTripDistribution dist = loop::round_trip_distribution(net, sys.T);
  const loop::JumpResult r = loop::analyze_jump(model, dist, jo);
  const double mean_wait = loop::mean_start_wait(dist);
  const std::string pred = loop::predictor_name(lo.predictor);
  const bool has_series = lo.predictor == loop::Predictor::csp || lo.predictor == loop::Predictor::asp;
  auto jnum = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  if (parsed.format == Format::json) {
    nlohmann::ordered_json j;
    j["predictor"] = pred;
    j["series"] = has_series ? nlohmann::json(lo.series) : nlohmann::json(nullptr);
    j["delay"] = sim::describe(net);
    j["round_trip"] = {{"d", dist.d}, {"p", dist.p}, {"method", dist.method}};
    if (dist.markov()) {  // the bursty model's channel chain: states, P(s -> s') per step, stationary law
      std::vector<std::vector<double>> P;
      for (long r = 0; r < dist.channel.P.rows(); ++r) {
        P.emplace_back();
        for (long c = 0; c < dist.channel.P.cols(); ++c) P.back().push_back(dist.channel.P(r, c));
      }
      const Eigen::RowVectorXd pi = dist.channel.pi.transpose();
      j["round_trip"]["channel"] = {{"states", dist.channel.names},
                                    {"transition", P},
                                    {"stationary", std::vector<double>(pi.data(), pi.data() + pi.size())}};
    }
    j["ms_spectral_radius"] = r.ms_spectral_radius;
    j["ms_stable"] = r.ms_stable;
    j["decay_rate"] = jnum(r.decay_rate);
    j["cost"] = jnum(r.cost);
    j["cost_parts"] = {{"error", jnum(r.cost_error)}, {"drive", jnum(r.cost_drive)}};
    j["cost_weights"] = jo.rho;
    j["setpoint"] = *jo.setpoint;
    j["noise"] = jo.noise;
    j["startup"] = jo.startup ? nlohmann::json{{"tm_initial", jo.tm_initial}, {"mean_wait_samples", mean_wait}}
                              : nlohmann::json(nullptr);
    j["variance"] = {{"error", jnum(r.variance_error)}, {"drive", jnum(r.variance_drive)}};
    j["modes"] = r.modes.size();
    j["states"] = r.states;
    j["method"] = r.method;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  if (parsed.format == Format::csv) {
    std::vector<std::vector<std::string>> rows;
    for (std::size_t i = 0; i < dist.d.size(); ++i)
      rows.push_back({std::to_string(dist.d[i]), num(dist.d[i] * sys.T, 10), num(dist.p[i], 12)});
    render::print_csv(std::cout, {"d_samples", "tau_s", "probability"}, rows);
    return 0;
  }
  std::cout << fmt::format("Jump-linear loop of {} with predictor {}{} under delay {}{}\n", sys.source, pred,
                           has_series ? " (" + lo.series + ")" : "", sim::describe(net), from);
  std::cout << fmt::format("round trip: {} to {} samples ({} to {} s), {}\n", dist.d.front(), dist.d.back(),
                           num(dist.d.front() * sys.T), num(dist.d.back() * sys.T), dist.method);
  std::cout << fmt::format("model: {}\n", r.method);
  const bool with_tm = lo.predictor == loop::Predictor::asp || lo.predictor == loop::Predictor::dsp;
  if (jo.startup)
    std::cout << fmt::format(
        "start: the firmware's (the cost's step from rest): no drive for the first D0 ticks (mean {} samples), "
        "then {}\n\n",
        num(mean_wait, 4),
        with_tm ? fmt::format("t_m = {} s + the ticks since the first step until the first measured round trip",
                              num(jo.tm_initial))
                : std::string("the controller's steps from rest"));
  else
    std::cout << "start: stationary (--no-startup: t_m = the last round trip from the first step, no wait)\n\n";
  render::Table t({"quantity", "value"});
  t.add({"mean-square spectral radius", num(r.ms_spectral_radius, 8)});
  t.add({"verdict", r.ms_stable ? "mean-square stable" : "NOT mean-square stable"});
  if (r.ms_stable) {
    t.add({"decay rate of the RMS envelope [1/s]", num(r.decay_rate, 6)});
    t.add({fmt::format("expected step cost J (r = {}, rho = {})", num(*jo.setpoint), num(jo.rho)), num(r.cost, 8)});
    t.add({"  E sum e^2 T", num(r.cost_error, 8)});
    t.add({"  E sum (u - u_ss)^2 T", num(r.cost_drive, 8)});
    if (jo.noise > 0) {
      t.add({fmt::format("stationary variance of the error (noise {})", num(jo.noise)), num(r.variance_error, 8)});
      t.add({"stationary variance of the drive", num(r.variance_drive, 8)});
    }
  }
  t.print(std::cout);
  if (r.ms_stable && jo.noise > 0 && dist.d.size() > 1)
    std::cout << "note: the variances are the one-step-per-tick model's, exact under a constant delay; under a random "
                 "delay the event loop (simulate --noise) holds drives and integrates per arrival, and its variance "
                 "is higher (fig12 asp: 0.382 here, 0.584 +- 0.007 simulated; docs/analysis.md)\n";
  return 0;
}

}  // namespace
}  // namespace cmd_analyze_loop_impl

int cmd_analyze_loop(const Args& args) {
  using namespace cmd_analyze_loop_impl;
  po::options_description desc("Options");
  desc.add_options()("predictor", po::value<std::string>()->value_name("KIND"),
                     "none | csp (fixed --tm) | asp (t_m = the measured delay) | dsp (digital Smith predictor: "
                     "ZOH model and a delay line) (default: [sim] predictor of the file, else none)")(
      "series", po::value<std::string>()->value_name("NAME"),
      "csp/asp: delay approximant of G_sp (default: [sim] series, else dfr)")(
      "tm", po::value<std::string>()->value_name("SECONDS"),
      "csp: the fixed model delay t_m (default: [sim] tm_fixed, else 0.06)")(
      "tm-error", po::value<std::string>()->value_name("SECONDS"),
      "asp/dsp: the model delay is the true round trip plus this error (default: 0)")(
      "tm-max", po::value<std::string>()->value_name("SECONDS"),
      "asp/dsp: clamp of the estimate (runtime tm_max); dsp's delay line has ceil(tm_max / T) samples (default: [sim] "
      "tm_max of the file, else 1)")(
      "fractional",
      "dsp: linear interpolation between whole-sample taps of the delay line (default: [predictor] "
      "fractional of the file)")("model", po::value<std::string>()->value_name("METHOD"),
                                 "dsp: plant model discretisation, zoh or euler (default: zoh)")(
      "delays", po::value<std::string>()->default_value("0:30samples")->value_name("SPEC"),
      "constant round trips: D, A:B or A:B:STEP in seconds (0:0.64, 0:640ms), or in samples when the spec ends in "
      "samples (0:30samples)")(
      "search-max", po::value<int>()->value_name("N"),
      "search the first instability up to N samples (default: max(250, end of --delays)); bounded:MIN:auto: "
      "the largest MAX tried (default: MIN + 60 samples)")(
      "map", "spectral radius over (d, t_m) and the stable t_m interval for each d (csp/asp/dsp)")(
      "tm-range", po::value<std::string>()->value_name("A:B:STEP"),
      "--map: the model delays [s] (default: 0 to twice the largest delay, step T/2)")(
      "delay", po::value<std::string>()->value_name("SPEC"),
      "random round trip as simulate takes it (uniform:MIN:MAX, constant:RTT, bursty:MIN:MAX:BURST_MAX (its "
      "channels' Markov chain), trace:FILE): mean-square stability, expected step cost and variances of the "
      "jump-linear loop; or bounded:MIN:MAX [s]: the worst case over every round-trip sequence in the range "
      "(certified, not stable or undecided, with bounds on the joint spectral radius); bounded:MIN:auto: the "
      "largest certified MAX and the smallest with a counterexample")(
      "loss", po::value<std::string>()->value_name("P"),
      "loss probability per message and direction of the random round trip (default: [sim] loss of the file, else "
      "0); the jump-linear analysis needs 0")(
      "switching", po::value<std::string>()->value_name("MODEL"),
      "--delay bounded: newest-wins (the applied drive's age grows by at most one sample per step; default) or "
      "arbitrary (any round trip of the range at any step)")(
      "trace-out", po::value<std::string>()->value_name("FILE"),
      "--delay bounded: write the counterexample (the growing pattern) as a trace for simulate --delay trace:FILE")(
      "noise", po::value<std::string>()->value_name("SIGMA"),
      "--delay: standard deviation of a white measurement noise on y_d for the stationary variances (default: 0)")(
      "cost-weights", po::value<std::string>()->value_name("RHO"),
      "--delay: cost J = E sum (e^2 + RHO (u - u_ss)^2) T (default: 0)")(
      "setpoint", po::value<std::string>()->value_name("R"),
      "--delay: the step of the cost (default: [controller] setpoint)")(
      "tm-initial", po::value<std::string>()->value_name("SECONDS"),
      "--delay, asp/dsp: the estimator's t_m before the first measured round trip (default: 0, Table 1)")(
      "no-startup",
      "--delay: the cost's step without the firmware's start (no wait for the first drive, t_m = the last round "
      "trip from the first step)")(
      "allow-implausible",
      "proceed (with a warning) when the --delay delays look like ms typed as seconds, or T is more than 20 "
      "times the plant's slowest time constant")(
      "plot", po::value<std::string>()->value_name("FILE"),
      "plot (.png/.svg): the map as a heat map with the stability boundary, or the spectral radius over d");
  auto parsed = parse(
      args, desc,
      "[--predictor none|csp|asp|dsp] [--series NAME] [--tm T] [--tm-error E] [--delays SPEC] [--map] [--plot FILE]",
      "The loop of Fig. 6 as the boards run it, as a linear discrete-time system in the plant's clock: the\n"
      "ZOH plant G(z) at T, the PI of eq. (3) (integral of past errors), a constant round trip of d whole\n"
      "samples (a round trip in ((d-1)T, dT] acts as d), and the Smith predictor stepped exactly as\n"
      "lib/runtime steps it (e2 = r - y_d - y_sp; G_sp(z) from the tau table at t_m for csp/asp, eqs. (9)-(12);\n"
      "dsp: G_zoh(z)(1 - z^-round(t_m/T))). For asp and dsp t_m is the measured round trip d T (plus\n"
      "--tm-error), clamped to [0, --tm-max] as the runtime clamps it. The clamps of Algorithm 1 (drive\n"
      "0..255, integral) are not modelled: stable here means small deviations decay.\n"
      "For each d: the closed-loop poles, the spectral radius and the verdict; then the first instability\n"
      "(the largest d with every 0..d stable). With --map: the spectral radius over (d, t_m) and, for each\n"
      "d, the interval of t_m around the true delay that keeps the loop stable.\n"
      "JSON keys: predictor, series, delays [{d, tau, tm, spectral_radius, stable, poles, poles_at_rest}],\n"
      "max_stable_delay_samples, max_stable_delay, limited; with --map also map {d, tm, spectral_radius}\n"
      "and tm_interval [{d, tm_min, tm_max}] (null bounds: unstable at the true delay).\n"
      "--delay bounded:MIN:MAX: the same loop as a switched linear system over the round trips of the range\n"
      "(docs/analysis.md). JSON keys: verdict, jsr_lower, jsr_upper, worst_pattern (samples), worst_pattern_s,\n"
      "worst_pattern_radius, certificate {kind, gamma, min_relative_eigenvalue}, trace_file, method, states.",
      "  wncs analyze loop                                   # no predictor: agrees with analyze tcrit's sampled loop\n"
      "  wncs analyze loop --predictor csp --tm 0.06 --delays 0:20samples\n"
      "  wncs analyze loop --predictor asp --series pade --delays 0:0.64s\n"
      "  wncs analyze loop --predictor asp --tm-error 0.04 --delays 20:30samples\n"
      "  wncs analyze loop --predictor dsp --delays 0:60samples\n"
      "  wncs analyze loop --predictor asp --map --delays 0:40samples --plot asp-map.png\n"
      "  wncs analyze loop --delay bounded:0.03:0.13 --switching arbitrary\n"
      "  wncs analyze loop --predictor asp --delay bounded:0.03:auto\n",
      true, nullptr, [&](const Config& c) { return sim_help_defaults(c, desc, {"delay"}); });
  if (!parsed) return 0;
  const auto& vm = parsed->vm;
  const Config cfg = load_config(*parsed);
  const System sys = system_from_config(cfg);
  implausible(implausible_sampling(sys, sys.T, "sampling.T"), vm.count("allow-implausible") > 0);

  // The network as every command reads it: one design from [sim] of the system file, then the flags.
  const sim::SimOptions design = sim::design_settings(cfg, sys);
  sim::OpenSettings open = sim::open_settings(cfg, parsed->config_path.has_value());
  const bool bounded = vm.count("delay") && is_bounded_delay(vm["delay"].as<std::string>());
  sim::NetworkOptions net = design.network;  // the file's delay, loss and duplicates; then --delay and --loss
  auto at = [&](const char* key) {           // "heater.toml:25" of Config::where's " (in heater.toml:25)"
    std::string w = cfg.where(key);
    return w.size() > 6 && w.rfind(" (in ", 0) == 0 ? w.substr(5, w.size() - 6) : w;
  };
  std::string net_from = cfg.has("sim.delay") ? fmt::format(" ([sim] delay, {})", at("sim.delay")) : "";
  if (vm.count("delay") && !bounded) {
    // A bad --delay is a usage error (exit 2), as every other flag value; the file's loss and duplicates stay.
    net = usage_choice([&] { return sim::parse_delay_spec(vm["delay"].as<std::string>(), design.network); });
    net_from.clear();
    open.delay = false;
  }
  if (vm.count("loss")) {
    if (!vm.count("delay") || bounded) throw UsageError("--loss applies with --delay (a random round trip)");
    net.loss = parse_number(vm["loss"].as<std::string>(), "--loss");
    check_flag_value(OptionType::number, Range::closed(0, 1), net.loss, "--loss");
  } else if (net.loss > 0 && cfg.has("sim.loss")) {
    net_from += fmt::format(" (loss {}: [sim] loss, {})", num(net.loss), at("sim.loss"));
  }
  // The predictor and its settings as every command reads them: [sim] of the system file (the same keys as
  // simulate and design pi), then the flags (lib/loop request.hpp checks both, for wncs.loop too).
  loop::LoopRequest req;
  req.predictor = flag_text(vm, "predictor");
  req.series = flag_text(vm, "series");
  req.model = flag_text(vm, "model");
  req.tm = flag_seconds(vm, "tm");
  req.tm_error = flag_seconds(vm, "tm-error");
  req.tm_max = flag_seconds(vm, "tm-max");
  req.fractional = vm.count("fractional") > 0;
  loop::LoopOptions file = loop::file_loop_options(cfg, sys);  // a bad [sim] value: exit 1, naming file:line
  // csp's t_m: --tm, [sim] tm_fixed, else the mean round trip of the design's delay (the paper's system: 0.06 s).
  if (open.tm_fixed) file.tm_fixed = sim::mean_round_trip(net);
  const loop::LoopSettings settings = usage_choice([&] { return loop::loop_settings(file, req); });
  const loop::LoopOptions& lo = settings.options;
  const double tm_error = settings.tm_error;
  const bool has_series = lo.predictor == loop::Predictor::csp || lo.predictor == loop::Predictor::asp;
  const std::vector<int> delays =
      usage_choice([&] { return loop::parse_delays(vm["delays"].as<std::string>(), sys.T); });
  const int search_max = usage_choice([&] {
    return loop::search_max(delays,
                            vm.count("search-max") ? std::optional<int>(vm["search-max"].as<int>()) : std::nullopt);
  });
  const bool want_map = vm.count("map") > 0;
  if (want_map && lo.predictor == loop::Predictor::none) throw UsageError("--map needs --predictor csp, asp or dsp");
  if (vm.count("tm-range") && !want_map) throw UsageError("--tm-range applies to --map");

  const loop::LoopModel model(sys, lo);
  if (vm.count("delay")) {
    for (const char* o : {"map", "plot", "tm-range"})
      if (vm.count(o)) throw UsageError(fmt::format("--{} does not apply with --delay (constant delays only)", o));
    if (vm.count("tm-error"))
      throw UsageError("--tm-error does not apply with --delay (t_m is the measured round trip)");
    if (is_bounded_delay(vm["delay"].as<std::string>())) {
      for (const char* o : {"noise", "cost-weights", "setpoint", "tm-initial", "no-startup"})
        if (vm.count(o)) throw UsageError(fmt::format("--{} does not apply with --delay bounded", o));
      return run_switched(*parsed, sys, model, lo);
    }
    for (const char* o : {"switching", "trace-out"})
      if (vm.count(o)) throw UsageError(fmt::format("--{} applies with --delay bounded:MIN:MAX", o));
    if (net.loss > 0 && !vm.count("loss") && cfg.has("sim.loss"))
      throw InputError(fmt::format(
          "packet loss {} ([sim] loss, {}) is not modelled by the jump-linear analysis of a random delay: analyse the "
          "loop without loss (--loss 0) or simulate the lossy loop (simulate --runs N)",
          num(net.loss), at("sim.loss")));
    return run_jump(*parsed, sys, model, lo, net, net_from);
  }
  for (const char* o : {"noise", "cost-weights", "setpoint", "tm-initial", "no-startup", "switching", "trace-out"})
    if (vm.count(o)) throw UsageError(fmt::format("--{} applies with --delay", o));
  std::vector<loop::DelayPoint> points;
  for (int d : delays) points.push_back(loop::analyze_delay(model, d, loop::model_delay(model, d, tm_error)));
  const loop::FirstInstability first = loop::first_instability(model, tm_error, search_max);
  std::optional<loop::StabilityMap> map;
  if (want_map) {
    std::optional<std::vector<double>> given;
    if (vm.count("tm-range")) given = parse_duration_range(vm["tm-range"].as<std::string>(), "--tm-range");
    const std::vector<double> tm = loop::map_grid(delays, sys.T, given);
    map = loop::stability_map(model, delays, tm);
  }
  const std::string pred = loop::predictor_name(lo.predictor);
  const nlohmann::json series_json = has_series ? nlohmann::json(lo.series) : nlohmann::json(nullptr);

  if (vm.count("plot")) {
    render::Panel p;
    render::Heatmap h;
    if (map) {
      for (int d : map->d) h.x.push_back(d * sys.T);
      h.y = map->tm;
      h.z = map->spectral_radius;
      for (auto& row : h.z)
        for (auto& v : row) v = std::clamp(v, 0.8, 1.2);
      h.cblabel = "spectral radius (clipped to [0.8, 1.2]; > 1 unstable)";
      h.cbmin = 0.8;
      h.cbmax = 1.2;
      h.palette = "defined (0.8 '#2166ac', 1.0 '#f7f7f7', 1.2 '#b2182b')";
      render::Series lo_s{"stable t_m interval: lower edge", {}, {}, "linespoints", 2};
      render::Series hi_s{"stable t_m interval: upper edge", {}, {}, "linespoints", 2};
      render::Series truth{"t_m = true delay", {}, {}, "lines", 1};
      for (const auto& iv : map->intervals) {
        if (iv.tm_min && !iv.at_grid_min) {
          lo_s.x.push_back(iv.d * sys.T);
          lo_s.y.push_back(*iv.tm_min);
        }
        if (iv.tm_max && !iv.at_grid_max) {
          hi_s.x.push_back(iv.d * sys.T);
          hi_s.y.push_back(*iv.tm_max);
        }
        truth.x.push_back(iv.d * sys.T);
        truth.y.push_back(iv.d * sys.T);
      }
      p.series = {lo_s, hi_s, truth};
      p.title = fmt::format("analyze loop --predictor {}{}: spectral radius over (true delay, model delay)", pred,
                            has_series ? " (" + lo.series + ")" : "");
      p.xlabel = "true round trip d T [s]";
      p.ylabel = "model delay t_m [s]";
      p.xmin = map->d.front() * sys.T;
      p.xmax = map->d.back() * sys.T;
      p.ymin = map->tm.front();
      p.ymax = map->tm.back();
      render::plot_heatmap(p, h, vm["plot"].as<std::string>(), 900, 600);
    } else {
      render::Series s{"spectral radius", {}, {}, "linespoints", 2};
      for (const auto& pt : points) {
        s.x.push_back(pt.tau);
        s.y.push_back(pt.spectral_radius);
      }
      p.series = {s};
      p.hlines = {{1.0, "stability boundary"}};
      p.title = fmt::format("analyze loop --predictor {}: spectral radius over the constant round trip", pred);
      p.xlabel = "round trip d T [s]";
      p.ylabel = "spectral radius";
      render::plot({p}, vm["plot"].as<std::string>());
    }
  }

  if (parsed->format == Format::json) {
    nlohmann::ordered_json j;
    j["predictor"] = pred;
    j["series"] = series_json;
    j["T"] = sys.T;
    if (lo.predictor == loop::Predictor::csp) j["tm"] = lo.tm_fixed;
    if (lo.predictor == loop::Predictor::asp || lo.predictor == loop::Predictor::dsp) j["tm_error"] = tm_error;
    j["delays"] = nlohmann::json::array();
    for (const auto& p : points) {
      nlohmann::ordered_json e{
          {"d", p.d}, {"tau", p.tau}, {"tm", p.tm}, {"spectral_radius", p.spectral_radius}, {"stable", p.stable}};
      // poles: the loop's (their largest modulus is spectral_radius); poles_at_rest: the realisation's states
      // that start at rest and have no input (the DFR filter at t_m = 0), not in the radius.
      e["poles"] = nlohmann::json::array();
      e["poles_at_rest"] = nlohmann::json::array();
      for (std::size_t i = 0; i < p.poles.size(); ++i)
        e[i + static_cast<std::size_t>(p.at_rest) < p.poles.size() ? "poles" : "poles_at_rest"].push_back(
            {p.poles[i].real(), p.poles[i].imag()});
      j["delays"].push_back(e);
    }
    j["max_stable_delay_samples"] = first.max_stable_delay_samples;
    j["max_stable_delay"] = first.max_stable_delay;
    j["limited"] = first.limited;
    j["search_max"] = search_max;
    if (map) {
      j["map"] = {{"d", map->d}, {"tm", map->tm}, {"spectral_radius", map->spectral_radius}};
      j["tm_interval"] = nlohmann::json::array();
      for (const auto& iv : map->intervals)
        j["tm_interval"].push_back({{"d", iv.d},
                                    {"tm_min", iv.tm_min ? nlohmann::json(*iv.tm_min) : nlohmann::json(nullptr)},
                                    {"tm_max", iv.tm_max ? nlohmann::json(*iv.tm_max) : nlohmann::json(nullptr)},
                                    {"tm_min_at_grid_end", iv.at_grid_min},
                                    {"tm_max_at_grid_end", iv.at_grid_max}});
    }
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  if (parsed->format == Format::csv) {
    std::vector<std::vector<std::string>> rows;
    if (map) {
      for (std::size_t i = 0; i < map->d.size(); ++i)
        for (std::size_t k = 0; k < map->tm.size(); ++k)
          rows.push_back({std::to_string(map->d[i]), num(map->d[i] * sys.T, 10), num(map->tm[k], 10),
                          num(map->spectral_radius[i][k], 12)});
      render::print_csv(std::cout, {"d_samples", "tau_s", "tm_s", "spectral_radius"}, rows);
    } else {
      for (const auto& p : points)
        rows.push_back({std::to_string(p.d), num(p.tau, 10), num(p.tm, 10), num(p.spectral_radius, 12),
                        p.stable ? "true" : "false"});
      render::print_csv(std::cout, {"d_samples", "tau_s", "tm_s", "spectral_radius", "stable"}, rows);
    }
    return 0;
  }
  std::string what = pred;
  if (lo.predictor == loop::Predictor::csp) what += fmt::format(" ({}, t_m = {} s)", lo.series, num(lo.tm_fixed));
  if (lo.predictor == loop::Predictor::asp)
    what += fmt::format(" ({}, t_m = true delay{})", lo.series, tm_error != 0 ? fmt::format(" {:+} s", tm_error) : "");
  if (lo.predictor == loop::Predictor::dsp)
    what += fmt::format(" ({} model, line of {} samples{}, t_m = true delay{})", discretize::method_name(lo.dsp_model),
                        model.line_length(), lo.fractional ? ", fractional" : "",
                        tm_error != 0 ? fmt::format(" {:+} s", tm_error) : "");
  std::cout << fmt::format("Sampled loop of {} with predictor {}: T = {} s, Kp = {}, Ki = {} per sample\n", sys.source,
                           what, num(sys.T), num(sys.pi.kp), num(sys.pi.ki));
  render::Table t({"d", "tau [s]", "t_m [s]", "spectral radius", "verdict", "dominant poles"});
  for (const auto& p : points)
    t.add({std::to_string(p.d), num(p.tau, 6), lo.predictor == loop::Predictor::none ? "-" : num(p.tm, 6),
           num(p.spectral_radius, 8), p.stable ? "stable" : "UNSTABLE", poles_text(p.poles, 4)});
  t.print(std::cout);
  for (const auto& p : points)
    if (p.at_rest > 0)
      std::cout << fmt::format(
          "d = {}: at t_m = {} s the tau filter's numerator vanishes (G_sp = 0); its recursion's poles {}\n"
          "  start at rest and have no input, so they stay at zero: not modes of the loop, not in its spectral "
          "radius\n",
          p.d, num(p.tm, 6),
          poles_text(std::vector<std::complex<double>>(p.poles.end() - p.at_rest, p.poles.end()), 8));
  if (first.max_stable_delay_samples < 0)
    std::cout << "\nfirst instability: unstable even without delay\n";
  else if (first.limited)
    std::cout << fmt::format("\nfirst instability: none up to {} samples ({} s; --search-max)\n", search_max,
                             num(search_max * sys.T, 6));
  else
    std::cout << fmt::format(
        "\nlargest stable constant delay: {} samples = {} s (every round trip up to it is stable; {} samples "
        "unstable,\n"
        "  spectral radius {}); a constant round trip in [{} s, {} s] is stable\n",
        first.max_stable_delay_samples, num(first.max_stable_delay, 6), first.max_stable_delay_samples + 1,
        num(first.spectral_radius.back(), 8), num(0.0), num(first.max_stable_delay, 6));
  if (cfg.has("sim.delay") && net.model != sim::DelayModel::trace && first.max_stable_delay_samples >= 0) {
    // The design's network beside the constant delays: its round trips in samples against the first instability.
    const int d_hi = static_cast<int>(std::ceil(sim::largest_round_trip(net) / sys.T - 1e-9));
    std::cout << fmt::format(
        "the file's delay {}{}: constant round trips up to {} samples ({} s) are {}; analyze loop --delay SPEC "
        "analyses the random delay\n",
        sim::describe(net), net_from, d_hi, num(d_hi * sys.T, 6),
        !first.limited && d_hi > first.max_stable_delay_samples ? "NOT all stable"
                                                                : "stable (every one of them, as a constant)");
  }
  if (map) {
    std::cout << fmt::format(
        "\nstable t_m interval around the true delay (t_m grid {}..{} s, {} points; edges by bisection):\n",
        num(map->tm.front()), num(map->tm.back()), map->tm.size());
    render::Table m({"d", "tau [s]", "t_m min [s]", "t_m max [s]"});
    for (const auto& iv : map->intervals)
      m.add({std::to_string(iv.d), num(iv.d * sys.T, 6),
             iv.tm_min ? (iv.at_grid_min && *iv.tm_min > 0 ? "<= " : "") + num(*iv.tm_min, 6) : "unstable",
             iv.tm_max ? (iv.at_grid_max ? ">= " : "") + num(*iv.tm_max, 6) : "unstable"});
    m.print(std::cout);
  }
  return 0;
}

}  // namespace wncs::cli
