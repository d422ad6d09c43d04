// wncs simulate: the networked loop of Fig. 6 (estimator, Smith predictor, PI over a random-delay
// network), one run or a Monte Carlo over both cores. Parses its options and calls lib/sim.
#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "progress.hpp"
#include "render/fields.hpp"
#include "render/plot.hpp"
#include "render/table.hpp"
#include "wncs/core/output.hpp"
#include "wncs/core/system.hpp"
#include "wncs/freq/stepinfo.hpp"
#include "wncs/sim/loop.hpp"

namespace wncs::cli {
namespace {

nlohmann::ordered_json dist_json(const sim::Distribution& d) {
  auto v = [](double x) { return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr); };
  return {{"median", v(d.median)}, {"p95", v(d.p95)}, {"min", v(d.min)}, {"max", v(d.max)}, {"runs", d.count}};
}

std::string write_series_csv(const sim::Trace& tr) {
  std::ostringstream os;
  std::vector<std::vector<std::string>> rows;
  rows.reserve(tr.t.size());
  using render::num;
  for (std::size_t i = 0; i < tr.t.size(); ++i)
    rows.push_back({num(tr.t[i], 8), num(tr.setpoint[i], 8), num(tr.y[i], 8), num(tr.drive_percent[i], 8),
                    num(tr.rtt[i], 8), num(tr.tm[i], 8)});
  render::print_csv(os, {"t", "setpoint", "speed", "duty_percent", "rtt", "tm"}, rows);
  return os.str();
}

std::string write_events_csv(const std::vector<sim::LogEvent>& ev) {
  std::ostringstream os;
  os << "t_ms,event,seq\n";
  for (const auto& e : ev)
    os << render::num(e.t_ms, 12) << "," << e.event << "," << (e.seq < 0 ? std::string() : std::to_string(e.seq))
       << "\n";
  return os.str();
}

void plot_run(OutputSet& outputs, const sim::SimResult& r, const sim::SimOptions& o, const std::string& title,
              const std::string& path) {
  render::Panel speed{title, "t [s]", "speed", {}, {}, {}, false, {}, {}, {}, {}};
  speed.series.push_back({"set-point r", r.trace.t, r.trace.setpoint, "lines", 1});
  speed.series.push_back({"speed y", r.trace.t, r.trace.y, "lines", 2});
  render::Panel duty{
      "control input (drive applied by the plant node)", "t [s]", "duty [%]", {}, {}, {}, false, 0.0, 100.0, {}, {}};
  duty.series.push_back({"duty", r.trace.t, r.trace.drive_percent, "steps", 1});
  render::Panel delay{"measured RTT and estimated t_m", "t [s]", "delay [s]", {}, {}, {}, false, 0.0, {}, {}, {}};
  delay.series.push_back({"measured RTT", r.trace.t, r.trace.rtt, "steps", 1});
  delay.series.push_back(
      {o.predictor == sim::PredictorKind::csp ? "t_m (CSP: fixed)" : "estimated t_m", r.trace.t,
       o.predictor == sim::PredictorKind::csp ? std::vector<double>(r.trace.t.size(), o.tm_fixed) : r.trace.tm, "steps",
       2});
  render::plot(outputs, {speed, duty, delay}, path, 900, 300);
}

/// The single run as a one-row CSV (issue 15: every column typed, as pandas reads it): the JSON form
/// flattened, nested objects' keys joined by '_' (evidence_tail_crossings, counters_drives_lost,
/// step_info_rise_time), booleans true/false, null an empty cell.
void print_csv_row(std::ostream& os, const nlohmann::ordered_json& j) {
  std::vector<std::string> head, row;
  auto cell = [](const nlohmann::ordered_json& v) -> std::string {
    if (v.is_null()) return "";
    if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
    if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
    if (v.is_number()) return render::num(v.get<double>());
    return v.get<std::string>();
  };
  std::function<void(const std::string&, const nlohmann::ordered_json&)> add = [&](const std::string& prefix,
                                                                                   const nlohmann::ordered_json& v) {
    if (v.is_object()) {
      for (auto it = v.begin(); it != v.end(); ++it)
        add(prefix.empty() ? it.key() : prefix + "_" + it.key(), it.value());
      return;
    }
    head.push_back(prefix);
    row.push_back(cell(v));
  };
  add("", j);
  render::print_csv(os, head, {row});
}

/// "zoh model, line 50 samples[, fractional]" for the DSP's headings.
std::string dsp_label(const sim::SimOptions& o, const System& sys) {
  return fmt::format("zoh model, line {} samples{}", static_cast<long>(std::ceil(o.tm_max / sys.T - 1e-9)),
                     o.fractional ? ", fractional" : "");
}

/// The metrics and counters of one run, once: the table, the CSV and the JSON are rendered from it.
render::Fields run_fields(const sim::SimResult& one, bool duplicates, const std::optional<freq::StepInfo>& si,
                          const freq::StepInfoOptions& si_opt) {
  using render::Field;
  using J = nlohmann::ordered_json;
  const auto& m = one.metrics;
  const auto& c = one.counters;
  auto of = [](std::uint64_t a, std::uint64_t b) { return fmt::format("{} of {}", a, b); };
  render::Fields f{
      render::verdict("stable", m.stable),
      render::verdict("oscillating", m.oscillating),
      render::number("iae", "", m.iae),
      render::number("ise", "", m.ise),
      render::number("overshoot_percent", "%", m.overshoot_percent),
      {"settling_time", "s", m.settling_time, render::num(m.settling_time) + (m.settled ? "" : " (not settled)")},
      {"settled", "", m.settled, "", Field::Show::json_only},
      render::number("steady_state_error", "", m.steady_state_error),
      render::number("duty_min_percent", "%", m.duty_min_percent),
      render::number("duty_max_percent", "%", m.duty_max_percent),
      render::number("saturation_percent", "%", m.saturation_percent)};
  if (si) {
    auto opt_num = [](const std::optional<double>& v) { return v ? J(*v) : J(nullptr); };
    f.push_back({"step_info", "",
                 J{{"settling_band", si_opt.settling_band},
                   {"rise_time", opt_num(si->rise_time)},
                   {"settling_time", opt_num(si->settling_time)},
                   {"overshoot_percent", si->overshoot},
                   {"undershoot_percent", si->undershoot},
                   {"peak", si->peak},
                   {"peak_time", si->peak_time},
                   {"steady_state_value", si->steady_state_value},
                   {"steady_state_error", opt_num(si->steady_state_error)}},
                 "", Field::Show::json_only});
  }
  render::Fields rest{
      {"evidence", "",
       J{{"tail_peak_to_peak", m.tail_peak_to_peak},
         {"prev_peak_to_peak", m.prev_peak_to_peak},
         {"tail_crossings", m.tail_crossings}},
       "", Field::Show::json_only},
      {"tail_peak_to_peak", "", nullptr, render::num(m.tail_peak_to_peak), Field::Show::text_only},
  };
  if (si) {
    auto opt_s = [](const std::optional<double>& v) { return v ? render::num(*v) : std::string("-"); };
    rest.push_back({"rise_time (10-90 %)", "s", nullptr, opt_s(si->rise_time), Field::Show::text_only});
    rest.push_back({fmt::format("settling_time ({} % band, stepinfo)", render::num(100 * si_opt.settling_band)), "s",
                    nullptr, si->settling_time ? render::num(*si->settling_time) : std::string("- (not settled)"),
                    Field::Show::text_only});
    rest.push_back({"undershoot_percent", "%", nullptr, render::num(si->undershoot), Field::Show::text_only});
    rest.push_back({"peak", "", nullptr, render::num(si->peak), Field::Show::text_only});
    rest.push_back({"peak_time", "s", nullptr, render::num(si->peak_time), Field::Show::text_only});
  }
  render::Fields tail{{"counters", "",
                       J{{"ticks", c.ticks},
                         {"controller_steps", c.controller_steps},
                         {"drives_sent", c.drives_sent},
                         {"drives_lost", c.drives_lost},
                         {"feedback_sent", c.feedback_sent},
                         {"feedback_lost", c.feedback_lost},
                         {"drives_duplicated", c.drives_duplicated},
                         {"feedback_duplicated", c.feedback_duplicated}},
                       "", Field::Show::json_only},
                      {"drives_lost", "", nullptr, of(c.drives_lost, c.drives_sent), Field::Show::text_only},
                      {"feedback_lost", "", nullptr, of(c.feedback_lost, c.feedback_sent), Field::Show::text_only}};
  f.insert(f.end(), rest.begin(), rest.end());
  f.insert(f.end(), tail.begin(), tail.end());
  if (duplicates) {
    f.push_back({"drives_duplicated", "", nullptr, of(c.drives_duplicated, c.drives_sent), Field::Show::text_only});
    f.push_back(
        {"feedback_duplicated", "", nullptr, of(c.feedback_duplicated, c.feedback_sent), Field::Show::text_only});
  }
  return f;
}

}  // namespace

int cmd_simulate(const Args& args) {
  po::options_description desc("Options");
  desc.add_options()(
      "scenario", po::value<std::string>()->value_name("NAME"),
      "fig10 (RTT 0.03-0.13 s, ASP), fig11 (0.293-0.389 s, CSP t_m = 0.06 s), fig12 (0.370-0.636 s, ASP-DFR); "
      "options given explicitly override it")(
      "predictor", po::value<std::string>()->value_name("KIND"),
      "none | csp (classical, fixed --tm) | asp (adaptive, t_m from the estimator) | dsp (digital: ZOH plant model and "
      "a delay line of its outputs, d = round(t_m / T))  (default: asp)")(
      "series", po::value<std::string>()->value_name("NAME"),
      "delay approximant of the predictor: dfr, pade, product, laguerre, paynter, marshall, pade(m,n) or a user series "
      "(default: dfr)")("tm", po::value<std::string>()->value_name("SECONDS"), "CSP fixed delay t_m (default: 0.06)")(
      "tm-initial", po::value<std::string>()->value_name("SECONDS"),
      "ASP: t_m before the first measurement (default: 0, as Table 1; section 7 suggests starting with a delay)")(
      "tm-max", po::value<std::string>()->value_name("SECONDS"),
      "ASP/DSP: the estimate is clamped to at most this; DSP: the delay line holds ceil(tm_max / T) samples "
      "(default: [sim] tm_max, 1)")(
      "fractional",
      "DSP: interpolate the line linearly at t_m / T instead of rounding to whole samples "
      "(default: [predictor] fractional, false)")(
      "delay", po::value<std::string>()->value_name("SPEC"),
      "network round-trip delay: uniform:MIN:MAX, constant:RTT, bursty:MIN:MAX:BURST_MAX (s; each direction gets half) "
      "or trace:FILE (CSV forward,backward in s)  (default: uniform:0.03:0.13)")(
      "loss", po::value<std::string>()->value_name("P"),
      "packet loss probability per message and direction, [0, 1] (default: 0)")(
      "duplicate", po::value<std::string>()->value_name("P"),
      "probability per message and direction that the network delivers a second copy too, [0, 1] (default: 0)")(
      "setpoint", po::value<std::string>()->value_name("R"), "speed set-point r (default: [controller] setpoint, 100)")(
      "duration", po::value<std::string>()->value_name("S"), "simulated time [s], (0, 3600] (default: 20)")(
      "seed", po::value<unsigned long long>()->value_name("N"), "random seed (default: 1)")(
      "allow-implausible", "proceed (with a warning) when the delays look like ms typed as seconds")(
      "settling-band", po::value<double>()->default_value(0.02)->value_name("B"),
      "step info (MATLAB stepinfo) of the run and of each Monte Carlo run: settling band, a fraction of the step, in "
      "(0, 1)")("runs", po::value<int>()->value_name("N"),
                "Monte Carlo: N runs seeded from --seed; prints median/p95 (default: one run)")(
      "threads", po::value<int>()->value_name("N"),
      "Monte Carlo threads (default: all cores); the result does not depend on it")(
      "quiet,q", "no progress line on stderr (it is shown only on a terminal, for a Monte Carlo running over 1 s)")(
      "csv", po::value<std::string>()->value_name("FILE"),
      "write the run's time series t,setpoint,speed,duty_percent,rtt,tm")(
      "events", po::value<std::string>()->value_name("FILE"),
      "write the controller's event log t_ms,event,seq (t in ms; input of wncs estimate)")(
      "plot", po::value<std::string>()->value_name("FILE"),
      "plot speed, duty and RTT/t_m on one page (.svg, .png or .pdf), like Figs. 10-12")(
      "noise", po::value<std::string>()->value_name("SIGMA"),
      "white Gaussian measurement noise of standard deviation SIGMA on the speed the controller sees (the "
      "metrics use the true speed; its own random stream of --seed) (default: 0)");
  auto parsed =
      parse(args, desc, "[OPTIONS]",
            "Simulate the networked control loop of Fig. 6. The controller node runs the lib/runtime C controller\n"
            "(the code the boards run): one Algorithm 1 step per feedback arrival (e1 = r - y_d, e2 = e1 - y,\n"
            "position PI with I_sum clamped at I_thres, drive 0..255), the delay estimator's rules of section 3.1\n"
            "at its own ticks every T, and the Smith predictor of eq. (12) (none, CSP with fixed t_m, or ASP whose\n"
            "coefficients follow t_m; or dsp, the digital predictor G_zoh(z)(1 - z^-d): the plant's ZOH model and a\n"
            "line of its past outputs, d = round(t_m / T), no approximation of the delay). The plant node applies\n"
            "the last drive received every T, samples the speed\n"
            "and sends it back; the plant G(s) is integrated exactly. Each message gets its own delay (each\n"
            "direction uniform on half the RTT range), may be lost, and may arrive twice (--duplicate: the copy\n"
            "is processed like any arrival; the estimator ignores its repeated answer); reordering follows from\n"
            "the delays.\n"
            "Metrics (on the plant samples): IAE, ISE, overshoot %, settling time (5 % band; = duration if never),\n"
            "steady-state error (mean of r - y over the last 20 %), min/max duty %, time in saturation %, and the\n"
            "verdicts: oscillating (>= 4 crossings of r +- 2 % in the second half), stable (peak-to-peak of y over\n"
            "the last quarter < 5 % of r, or < 0.8 x that of the quarter before). Step info as MATLAB's stepinfo\n"
            "defines it (JSON step_info; Monte Carlo: the step_* rows, over the runs where each is defined): rise\n"
            "time 10-90 %, settling time in --settling-band (default 2 % of the step), overshoot, undershoot, peak\n"
            "and peak time, steady-state error r - y_final.\n"
            "--format csv: the single run as one row (its JSON flattened: counters_drives_lost, step_info_rise_time,\n"
            "booleans true/false, empty for null); --runs: metric,median,p95,min,max,runs.\n"
            "Defaults: [sim] of the system file.",
            "  wncs simulate --scenario fig12 --plot fig12.svg\n"
            "  wncs simulate --scenario fig11 --format json\n"
            "  wncs simulate --scenario fig10 --predictor csp --tm 0.06\n"
            "  wncs simulate --scenario fig12 --predictor dsp\n"
            "  wncs simulate --predictor none --delay constant:0.15 --duration 30\n"
            "  wncs simulate --scenario fig12 --loss 0.2 --runs 1000 --format json\n"
            "  wncs simulate --scenario fig12 --events log.csv && wncs estimate log.csv\n");
  if (!parsed) return 0;
  const auto& vm = parsed->vm;
  const Config cfg = load_config(*parsed);
  const System sys = system_from_config(cfg);
  sim::SimOptions o = sim::design_settings(cfg, sys);
  std::string scen;
  if (vm.count("scenario")) {
    scen = vm["scenario"].as<std::string>();
    o = usage_choice([&] { return sim::scenario(scen, o); });
  }
  if (vm.count("predictor"))
    o.predictor = usage_choice([&] { return sim::predictor_from_name(vm["predictor"].as<std::string>()); });
  if (vm.count("series")) o.series = vm["series"].as<std::string>();
  if (vm.count("tm")) {
    o.tm_fixed = parse_duration(vm["tm"].as<std::string>(), "--tm");
    if (o.tm_fixed < 0) throw InputError(fmt::format("--tm must be >= 0, got {}", o.tm_fixed));
  }
  if (vm.count("tm-initial")) {
    o.tm_initial = parse_duration(vm["tm-initial"].as<std::string>(), "--tm-initial");
    if (!(o.tm_initial >= 0 && o.tm_initial <= 3600))
      throw InputError(fmt::format("--tm-initial must be in [0, 3600] s, got {}", o.tm_initial));
  }
  if (vm.count("tm-max")) {
    o.tm_max = parse_duration(vm["tm-max"].as<std::string>(), "--tm-max");
    if (!(o.tm_max >= o.tm_min && o.tm_max <= 3600))
      throw InputError(fmt::format("--tm-max must be in [tm_min = {}, 3600] s, got {}", o.tm_min, o.tm_max));
  }
  if (vm.count("fractional")) o.fractional = true;
  if (vm.count("delay")) o.network = sim::parse_delay_spec(vm["delay"].as<std::string>(), o.network);
  if (vm.count("loss")) {
    o.network.loss = parse_number(vm["loss"].as<std::string>(), "--loss");
    if (!(o.network.loss >= 0 && o.network.loss <= 1))
      throw InputError(fmt::format("--loss must be in [0, 1], got {}", o.network.loss));
  }
  if (vm.count("duplicate")) {
    o.network.duplicate = parse_number(vm["duplicate"].as<std::string>(), "--duplicate");
    if (!(o.network.duplicate >= 0 && o.network.duplicate <= 1))
      throw InputError(fmt::format("--duplicate must be in [0, 1], got {}", o.network.duplicate));
  }
  if (vm.count("setpoint")) o.setpoint = parse_number(vm["setpoint"].as<std::string>(), "--setpoint");
  if (vm.count("duration")) {
    o.duration = parse_duration(vm["duration"].as<std::string>(), "--duration");
    if (!(o.duration > 0 && o.duration <= 3600))
      throw InputError(fmt::format("--duration must be in (0, 3600] s, got {}", o.duration));
  }
  // Plausibility (issue 12): delays of 1000 samples and 100 plant time constants are ms typed as
  // seconds. Delays not shorter than the run are refused by sim::validate with its own message.
  if (o.network.model == sim::DelayModel::trace || o.network.rtt_min < o.duration)
    implausible(design::implausible_delays(o.network, sys.T, slowest_time_constant(sys)),
                vm.count("allow-implausible") > 0);
  if (vm.count("seed")) o.seed = vm["seed"].as<unsigned long long>();
  o.settling_band = vm["settling-band"].as<double>();
  if (!(o.settling_band > 0 && o.settling_band < 1))
    throw InputError(fmt::format("--settling-band must be in (0, 1), got {}", o.settling_band));
  o.record_events = vm.count("events") > 0;
  if (vm.count("noise")) {
    o.noise = parse_number(vm["noise"].as<std::string>(), "--noise");
    if (!(o.noise >= 0)) throw InputError(fmt::format("--noise must be >= 0, got {}", o.noise));
  }
  const bool mc = vm.count("runs") > 0;
  int runs = 1;
  if (mc) {
    runs = vm["runs"].as<int>();
    if (runs < 1 || runs > 1000000) throw InputError(fmt::format("--runs must be in [1, 1000000], got {}", runs));
  }
  const int threads_opt = vm.count("threads") ? vm["threads"].as<int>() : 0;
  if (threads_opt < 0 || threads_opt > 1024)
    throw UsageError(fmt::format("--threads must be in [0, 1024] (0: all cores), got {}", threads_opt));
  const unsigned threads = static_cast<unsigned>(threads_opt);

  // The single run (seed --seed) is always computed: it feeds --csv, --events and --plot, and validates options.
  // Output targets are checked before the work; every output is staged, then all are committed
  // together at the end (lib/core output.hpp), so a failed run writes none of them.
  if (vm.count("csv")) check_output_target(vm["csv"].as<std::string>(), "--csv");
  if (vm.count("events")) check_output_target(vm["events"].as<std::string>(), "--events");
  if (vm.count("plot")) render::check_plot_path(vm["plot"].as<std::string>());
  const design::Design design = sim::make_design(sys, o, sim::design_source(cfg));
  const sim::RunOptions run = sim::run_options(o);
  const sim::SimResult one = sim::simulate(design, run);
  {
    // Backstop (issue 12): a NaN or inf never reaches an output with exit 0.
    const auto& m = one.metrics;
    bool finite = true;
    for (double v : {m.iae, m.ise, m.overshoot_percent, m.settling_time, m.steady_state_error, m.duty_min_percent,
                     m.duty_max_percent, m.saturation_percent, m.tail_peak_to_peak, m.prev_peak_to_peak})
      finite = finite && std::isfinite(v);
    for (double v : one.trace.y) finite = finite && std::isfinite(v);
    if (!finite)
      throw InputError(
          "simulate: the closed loop produced non-finite values (NaN or inf): the plant, controller or "
          "sampling period is ill-conditioned or the loop diverges beyond double range");
  }
  // Step information of the single run as MATLAB's stepinfo defines it (lib/freq/stepinfo.hpp): the set-point
  // step from y = 0 at t = 0, final value the last sample, SteadyStateError = r - y_final.
  freq::StepInfoOptions si_opt;
  si_opt.settling_band = o.settling_band;
  si_opt.target = sys.pi.setpoint;
  std::optional<freq::StepInfo> si;  // none for a run without a step (y ends at 0) or a diverged one
  try {
    si = freq::step_info(one.trace.t, one.trace.y, si_opt);
  } catch (const InputError&) {
  }
  OutputSet outputs;
  if (vm.count("csv")) outputs.add(vm["csv"].as<std::string>(), write_series_csv(one.trace), "--csv");
  if (vm.count("events")) outputs.add(vm["events"].as<std::string>(), write_events_csv(one.events), "--events");
  if (vm.count("plot")) {
    std::string title = fmt::format("{}{} {} | delay {} | loss {} | r = {}", scen.empty() ? "" : scen + ": ",
                                    sim::predictor_name(o.predictor),
                                    o.predictor == sim::PredictorKind::asp   ? o.series
                                    : o.predictor == sim::PredictorKind::csp ? fmt::format("t_m = {} s", o.tm_fixed)
                                    : o.predictor == sim::PredictorKind::dsp ? dsp_label(o, sys)
                                                                             : "",
                                    one.network, o.network.loss, o.setpoint);
    plot_run(outputs, one, o, title, vm["plot"].as<std::string>());
  }

  std::optional<sim::MonteCarloResult> mc_result;
  if (mc) {
    Progress progress(vm.count("quiet") > 0);
    mc_result = sim::monte_carlo(design, run, runs, threads, [&](int done, int total) {
      if (progress.enabled()) progress.update(fmt::format("simulate: {}/{} runs", done, total));
    });
  }
  outputs.commit(&std::cout);

  nlohmann::ordered_json head;
  head["scenario"] = scen.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(scen);
  head["predictor"] = one.predictor;
  head["series"] = o.predictor == sim::PredictorKind::none || o.predictor == sim::PredictorKind::dsp
                       ? nlohmann::ordered_json(nullptr)
                       : nlohmann::ordered_json(o.series);
  if (o.predictor == sim::PredictorKind::dsp) {
    head["line_samples"] = static_cast<long>(std::ceil(o.tm_max / sys.T - 1e-9));
    head["fractional"] = o.fractional;
  }
  head["tm"] =
      o.predictor == sim::PredictorKind::csp ? nlohmann::ordered_json(o.tm_fixed) : nlohmann::ordered_json(nullptr);
  head["delay"] = one.network;
  head["loss"] = o.network.loss;
  head["duplicate"] = o.network.duplicate;
  head["setpoint"] = o.setpoint;
  head["duration"] = o.duration;
  head["seed"] = o.seed;

  using render::num;
  if (!mc) {
    const render::Fields fields = run_fields(one, o.network.duplicate > 0, si, si_opt);
    if (parsed->format == Format::json) {
      std::cout << render::to_json(fields, head).dump(2) << "\n";
      return 0;
    }
    if (parsed->format == Format::csv) {
      nlohmann::ordered_json row = render::to_json(fields);
      row.update(head);  // the run's settings after its results
      print_csv_row(std::cout, row);
      return 0;
    }
    std::cout << fmt::format("{}predictor {}{}, delay {}, loss {}, r = {}, {} s, seed {}\n\n",
                             scen.empty() ? "" : scen + ": ", one.predictor,
                             o.predictor == sim::PredictorKind::asp   ? " (" + o.series + ")"
                             : o.predictor == sim::PredictorKind::csp ? fmt::format(" (t_m = {} s)", o.tm_fixed)
                             : o.predictor == sim::PredictorKind::dsp ? " (" + dsp_label(o, sys) + ")"
                                                                      : "",
                             one.network, o.network.loss, o.setpoint, o.duration, o.seed);
    render::print_table(std::cout, fields);
    return 0;
  }

  const sim::MonteCarloResult& r = *mc_result;
  std::vector<std::pair<std::string, const sim::Distribution*>> metrics{{"iae", &r.iae},
                                                                        {"ise", &r.ise},
                                                                        {"overshoot_percent", &r.overshoot_percent},
                                                                        {"settling_time", &r.settling_time},
                                                                        {"steady_state_error", &r.steady_state_error},
                                                                        {"duty_min_percent", &r.duty_min_percent},
                                                                        {"duty_max_percent", &r.duty_max_percent},
                                                                        {"saturation_percent", &r.saturation_percent}};
  // Step information (lib/sim step.hpp) over the runs where each quantity is defined.
  const std::vector<std::pair<std::string, const sim::Distribution*>> step{
      {"rise_time", &r.step.rise_time},
      {"settling_time", &r.step.settling_time},
      {"overshoot_percent", &r.step.overshoot_percent},
      {"undershoot_percent", &r.step.undershoot_percent},
      {"peak", &r.step.peak},
      {"peak_time", &r.step.peak_time},
      {"steady_state_error", &r.step.steady_state_error}};
  if (parsed->format == Format::json) {
    nlohmann::ordered_json j = head;
    j["runs"] = r.runs;
    j["stable_share"] = r.stable_share;
    j["oscillating_share"] = r.oscillating_share;
    for (auto& [name, d] : metrics) j[name] = dist_json(*d);
    nlohmann::ordered_json sj;
    sj["settling_band"] = r.step.settling_band;
    for (auto& [name, d] : step) sj[name] = dist_json(*d);
    j["step_info"] = sj;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::vector<std::vector<std::string>> rows;
  // An undefined statistic (no run has the quantity) is an empty cell in the CSV, "-" in the table.
  auto cell = [&](double x) {
    return std::isfinite(x) ? num(x) : std::string(parsed->format == Format::csv ? "" : "-");
  };
  auto add_row = [&](const std::string& name, const sim::Distribution& d) {
    rows.push_back({name, cell(d.median), cell(d.p95), cell(d.min), cell(d.max), std::to_string(d.count)});
  };
  for (auto& [name, d] : metrics) add_row(name, *d);
  for (auto& [name, d] : step) add_row("step_" + name, *d);
  if (parsed->format == Format::csv) {
    render::print_csv(std::cout, {"metric", "median", "p95", "min", "max", "runs"}, rows);
    return 0;
  }
  std::cout << fmt::format("{}predictor {}, delay {}, loss {}, r = {}, {} s, {} runs from seed {}\n",
                           scen.empty() ? "" : scen + ": ", one.predictor, one.network, o.network.loss, o.setpoint,
                           o.duration, r.runs, o.seed);
  std::cout << fmt::format("stable in {} % of runs, oscillating in {} %; step_*: stepinfo, settling band {} %\n\n",
                           num(100 * r.stable_share), num(100 * r.oscillating_share), num(100 * r.step.settling_band));
  render::Table t({"metric", "median", "p95", "min", "max", "runs"});
  for (auto& row : rows) t.add(row);
  t.print(std::cout);
  return 0;
}

}  // namespace wncs::cli
