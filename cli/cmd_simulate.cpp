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
#include "options.hpp"
#include "plant_note.hpp"
#include "progress.hpp"
#include "render/fields.hpp"
#include "render/plot.hpp"
#include "render/table.hpp"
#include "sim_help.hpp"
#include "wncs/codegen/fail_safe.hpp"
#include "wncs/core/output.hpp"
#include "wncs/core/plant_output.hpp"
#include "wncs/core/system.hpp"
#include "wncs/freq/run_stepinfo.hpp"
#include "wncs/freq/stepinfo.hpp"
#include "wncs/sim/defaults.hpp"
#include "wncs/sim/finite.hpp"
#include "wncs/sim/loop.hpp"
#include "wncs/sim/options.hpp"

namespace wncs::cli {
namespace cmd_simulate_impl {  // this file's own names: the CLI's sources are compiled in batches (WNCS_UNITY)
namespace {

nlohmann::ordered_json dist_json(const sim::Distribution& d) {
  auto v = [](double x) { return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr); };
  return {{"median", v(d.median)}, {"p95", v(d.p95)}, {"min", v(d.min)}, {"max", v(d.max)}, {"runs", d.count}};
}

/// The run's time series; the output's column is named after the plant's output ([plant] output: speed, temperature).
std::string write_series_csv(const sim::Trace& tr, const PlantOutput& out) {
  std::ostringstream os;
  std::vector<std::vector<std::string>> rows;
  rows.reserve(tr.t.size());
  using render::num;
  for (std::size_t i = 0; i < tr.t.size(); ++i)
    rows.push_back({num(tr.t[i], 8), num(tr.setpoint[i], 8), num(tr.y[i], 8), num(tr.drive_percent[i], 8),
                    num(tr.rtt[i], 8), num(tr.tm[i], 8)});
  render::print_csv(os, {"t", "setpoint", out.name, "duty_percent", "rtt", "tm"}, rows);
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
              const std::string& path, const PlantOutput& out) {
  render::Panel speed{title, "t [s]", out.label(), {}, {}, {}, false, {}, {}, {}, {}};
  speed.series.push_back({"set-point r", r.trace.t, r.trace.setpoint, "lines", 1});
  speed.series.push_back({out.name + " y", r.trace.t, r.trace.y, "lines", 2});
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

/// The single run as a one-row CSV (every column typed, as pandas reads it): the JSON form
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
render::Fields run_fields(const sim::SimResult& one, bool duplicates, bool outage,
                          const std::optional<freq::StepInfo>& si, const freq::StepInfoOptions& si_opt) {
  using render::Field;
  using J = nlohmann::ordered_json;
  const auto& m = one.metrics;
  const auto& c = one.counters;
  auto of = [](std::uint64_t a, std::uint64_t b) { return fmt::format("{} of {}", a, b); };
  render::Fields f{render::verdict("stable", m.stable),
                   render::verdict("oscillating", m.oscillating),
                   render::number("iae", "", m.iae),
                   render::number("ise", "", m.ise),
                   render::number("overshoot_percent", "%", m.overshoot_percent),
                   {"settling_time", "s", m.settling_time,
                    render::num(m.settling_time) + (m.settled ? "" : " (not settled)"), Field::Show::json_only},
                   {"settling_time (5 % band)", "s", nullptr,
                    render::num(m.settling_time) + (m.settled ? "" : " (not settled)"), Field::Show::text_only},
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
  if (outage) {  // --outage: what the link loss cost and what the fail-safe did
    f.push_back({"link_outage", "",
                 J{{"lost", c.outage_lost}, {"failsafe_entries", c.failsafe_entries}, {"frozen_ticks", c.frozen_ticks}},
                 "", Field::Show::json_only});
    f.push_back({"outage_lost", "", nullptr, render::num(static_cast<double>(c.outage_lost)), Field::Show::text_only});
    f.push_back({"plant_failsafe_entries", "", nullptr, render::num(static_cast<double>(c.failsafe_entries)),
                 Field::Show::text_only});
    f.push_back({"controller_frozen_ticks", "", nullptr, render::num(static_cast<double>(c.frozen_ticks)),
                 Field::Show::text_only});
  }
  return f;
}

constexpr const char* kDescription =
    "Simulate the networked control loop of Fig. 6. The controller node runs the lib/runtime C controller\n"
    "(the code the boards run): one Algorithm 1 step per feedback arrival (e1 = r - y_d, e2 = e1 - y,\n"
    "position PI with I_sum clamped at I_thres, drive 0..255), the delay estimator's rules of section 3.1\n"
    "at its own ticks every T, and the Smith predictor of eq. (12) (none, CSP with fixed t_m, or ASP whose\n"
    "coefficients follow t_m; or dsp, the digital predictor G_zoh(z)(1 - z^-d): the plant's ZOH model and a\n"
    "line of its past outputs, d = round(t_m / T), no approximation of the delay). The plant node applies\n"
    "the last drive received every T, samples the plant's output ([plant] output, default speed)\n"
    "and sends it back; the plant G(s) is integrated exactly. Each message gets its own delay (each\n"
    "direction uniform on half the RTT range), may be lost, and may arrive twice (--duplicate: the copy\n"
    "is processed like any arrival; the estimator ignores its repeated answer); reordering follows from\n"
    "the delays. --outage START:DURATION takes the link down; the nodes then fail safe as the firmware does\n"
    "([codegen] link_timeout, safe_drive: the plant applies the safe drive, the controller's estimator is frozen).\n"
    "Metrics (on the plant samples): IAE, ISE, overshoot %, settling time (5 % band; = duration if never),\n"
    "steady-state error (mean of r - y over the last 20 %), min/max duty %, time in saturation %, and the\n"
    "verdicts: oscillating (>= 4 crossings of r +- 2 % in the second half), stable (peak-to-peak of y over\n"
    "the last quarter < 5 % of r, or < 0.8 x that of the quarter before). Step info as MATLAB's stepinfo\n"
    "defines it (JSON step_info; Monte Carlo: the step_* rows, over the runs where each is defined): rise\n"
    "time 10-90 %, settling time in --settling-band (default 2 % of the step), overshoot, undershoot, peak\n"
    "and peak time, steady-state error r - y_final.\n"
    "--format csv: the single run as one row (its JSON flattened: counters_drives_lost, step_info_rise_time,\n"
    "booleans true/false, empty for null); --runs: metric,median,p95,min,max,runs.\n"
    "Defaults: [sim] of the system file.";

constexpr const char* kExamples =
    "  wncs simulate --scenario fig12 --plot fig12.svg\n"
    "  wncs simulate --scenario fig11 --format json\n"
    "  wncs simulate --scenario fig10 --predictor csp --tm 0.06\n"
    "  wncs simulate --scenario fig12 --predictor dsp\n"
    "  wncs simulate --predictor none --delay constant:0.15 --duration 30\n"
    "  wncs simulate --scenario fig12 --loss 0.2 --runs 1000 --format json\n"
    "  wncs simulate --scenario fig10 --outage 5:2\n"
    "  wncs simulate --scenario fig12 --events log.csv && wncs estimate log.csv\n";

/// The flags: the rows of sim_option_table (lib/sim options.hpp) and the command's own.
void add_simulate_flags(po::options_description& desc) {
  const auto table = sim::sim_option_table();
  desc.add_options()("scenario", po::value<std::string>()->value_name("NAME"),
                     "fig10 (RTT 0.03-0.13 s, ASP), fig11 (0.293-0.389 s, CSP t_m = 0.06 s), fig12 (0.370-0.636 s, "
                     "ASP-DFR); options given explicitly override it");
  add_flags(desc, table, "predictor", "seed");
  desc.add_options()("allow-implausible", "proceed (with a warning) when the delays look like ms typed as seconds");
  add_flags(desc, table, "settling-band", "threads");
  desc.add_options()("quiet,q",
                     "no progress line on stderr (it is shown only on a terminal, for a Monte Carlo running over 1 s)")(
      "csv", po::value<std::string>()->value_name("FILE"),
      "write the run's time series t,setpoint,OUTPUT,duty_percent,rtt,tm (OUTPUT: [plant] output, default speed)")(
      "events", po::value<std::string>()->value_name("FILE"),
      "write the controller's event log t_ms,event,seq (t in ms; input of wncs estimate)")(
      "plot", po::value<std::string>()->value_name("FILE"),
      "plot the output, duty and RTT/t_m on one page (.svg, .png or .pdf), like Figs. 10-12");
  add_flags(desc, table, "noise", "outage");
}

/// What the command line asks for: the system, the settings, and what to write where.
struct Request {
  Config cfg;
  System sys;
  sim::SimOptions o;
  std::string scenario;  ///< empty: none
  Format format = Format::table;
  std::optional<std::string> csv, events, plot;
  bool quiet = false;
  PlantOutput output;  ///< [plant] output and unit: the CSV column, the plot's axis, the heading's set-point
  /// Where the duration and the network came from when neither the file nor a flag gave them (empty: given):
  /// stated in the output, so no default passes unseen.
  std::string duration_note, network_note;
};

std::optional<std::string> path_of(const po::variables_map& vm, const char* name) {
  return vm.count(name) ? std::optional<std::string>(vm[name].as<std::string>()) : std::nullopt;
}

/// Say on stderr what the plant is when the loop cannot be read as usual: an unstable plant (the run shows
/// whether the PI stabilises it), a negative DC gain (a PI with positive gains is positive feedback on a
/// stable one), or a set-point whose holding drive r / G(0) lies outside the drive range.
void note_plant(const System& sys, double r) {
  using render::num;
  const PlantCharacter c = plant_character(sys);
  std::string why;
  if (c.unstable) why = "; the run shows whether the PI stabilises it";
  if (c.dc_gain && *c.dc_gain < 0 && !c.unstable)
    why = "; a PI with Kp, Ki > 0 is positive feedback on it (negate plant.num and the set-point)";
  if (c.dc_gain && *c.dc_gain != 0) {
    const double uss = r / *c.dc_gain;
    if (std::isfinite(uss) && (uss < sys.pi.drive_min || uss > sys.pi.drive_max))
      why += fmt::format("; holding r = {} needs the drive r / G(0) = {:.6g}, outside [{}, {}]", num(r), uss,
                         num(sys.pi.drive_min), num(sys.pi.drive_max));
  }
  if (!why.empty()) std::cerr << fmt::format("wncs simulate: note: the plant is {}{}\n", c.describe(), why);
}

/// The settings the system file leaves open (sim/defaults.hpp), filled from the loop after the scenario and the
/// flags, and stated: the duration from the loop's time scale, the CSP's t_m from the network's mean round trip,
/// the default link said so. A --scenario gives the paper's network, t_m and 20 s runs; the built-in paper system
/// has the paper's values.
void defaults_of_the_file(Request& q, const Parsed& parsed) {
  using render::num;
  const auto& vm = parsed.vm;
  sim::OpenSettings open = sim::open_settings(q.cfg, parsed.config_path.has_value());
  if (!q.scenario.empty()) open = {};
  if (vm.count("duration")) open.duration = false;
  if (vm.count("tm")) open.tm_fixed = false;
  if (vm.count("delay")) open.delay = false;
  const sim::DurationBasis b = sim::fill_open_settings(q.o, q.sys, open);
  if (open.duration)
    q.duration_note = fmt::format(
        "duration {} s from the loop's time scale: 10 x {} s ({}) + 10 x {} s (largest round trip{}); "
        "--duration or [sim] duration sets it",
        num(b.seconds), num(b.tau_cl),
        b.closed_loop_stable ? "slowest closed-loop time constant"
                             : "the plant's time scale: the loop without delay is not stable",
        num(b.largest_delay), q.sys.plant.dead_time > 0 ? " + plant dead time" : "");
  if (open.delay)
    q.network_note = fmt::format(
        "delay {} s is the default link (the paper's Bluetooth range): {} has no [sim] delay; --delay or [sim] "
        "delay sets it",
        design::describe(q.o.network), q.cfg.source());
  if (open.tm_fixed && q.o.predictor == sim::PredictorKind::csp)
    q.network_note += std::string(q.network_note.empty() ? "" : "\n") +
                      fmt::format("csp t_m = {} s, the mean round trip of the delay; --tm or [sim] tm_fixed sets it",
                                  num(q.o.tm_fixed));
}

/// The settings: [sim] of the system file, then --scenario, then the flags (sim_option_table); the
/// plausibility of the delays and the output targets checked before any work. nullopt: --help was shown.
std::optional<Request> parse_request(const Args& args) {
  po::options_description desc("Options");
  add_simulate_flags(desc);
  auto parsed = parse(args, desc, "[OPTIONS]", kDescription, kExamples, true, nullptr,
                      [&](const Config& c) { return sim_help_defaults(c, desc); });
  if (!parsed) return std::nullopt;
  const auto& vm = parsed->vm;
  Request q{load_config(*parsed),
            System{},
            {},
            {},
            parsed->format,
            path_of(vm, "csv"),
            path_of(vm, "events"),
            path_of(vm, "plot"),
            vm.count("quiet") > 0};
  q.sys = system_from_config(q.cfg);
  q.output = plant_output_from_config(q.cfg);
  q.o = sim::design_settings(q.cfg, q.sys);
  if (vm.count("scenario")) {
    q.scenario = vm["scenario"].as<std::string>();
    q.o = usage_choice([&] { return sim::scenario(q.scenario, q.o); });
  }
  apply_flags(vm, sim::sim_option_table(), q.o);
  codegen::apply_fail_safe(q.cfg, q.sys, q.o);  // the nodes' fail-safe, as this file's firmware runs it
  defaults_of_the_file(q, *parsed);
  note_plant(q.sys, q.o.setpoint);
  // Plausibility: delays of 1000 samples and 100 plant time constants are ms typed as
  // seconds. Delays not shorter than the run are refused by sim::validate with its own message.
  implausible(design::implausible_run_delays(q.o.network, q.sys, q.o.duration), vm.count("allow-implausible") > 0);
  q.o.record_events = q.events.has_value();
  // Output targets are checked before the work (every output is staged and committed together at the end).
  if (q.csv) check_output_target(*q.csv, "--csv");
  if (q.events) check_output_target(*q.events, "--events");
  if (q.plot) render::check_plot_path(*q.plot);
  return q;
}

using sim::require_finite;  // lib/sim finite.hpp

/// "dfr", "t_m = 0.06 s", the DSP's line, or "" (none): what the predictor ran with, for headings.
std::string predictor_detail(const sim::SimOptions& o, const System& sys) {
  switch (o.predictor) {
    case sim::PredictorKind::asp: return o.series;
    case sim::PredictorKind::csp: return fmt::format("t_m = {} s", o.tm_fixed);
    case sim::PredictorKind::dsp: return dsp_label(o, sys);
    default: return "";
  }
}

/// --csv, --events and --plot of the single run, staged in `outputs`.
void stage_outputs(OutputSet& outputs, const Request& q, const sim::SimResult& one) {
  if (q.csv) outputs.add(*q.csv, write_series_csv(one.trace, q.output), "--csv");
  if (q.events) outputs.add(*q.events, write_events_csv(one.events), "--events");
  if (q.plot) {
    const std::string title = fmt::format(
        "{}{} {} | delay {} | loss {} | r = {}", q.scenario.empty() ? "" : q.scenario + ": ",
        sim::predictor_name(q.o.predictor), predictor_detail(q.o, q.sys), one.network, q.o.network.loss, q.o.setpoint);
    plot_run(outputs, one, q.o, title, *q.plot, q.output);
  }
}

/// ", periodic controller" when the controller steps once per period (the per-arrival default says nothing).
std::string timing_note(const sim::SimOptions& o) {
  return o.timing == design::Timing::per_arrival ? "" : ", " + design::timing_name(o.timing) + " controller";
}

/// The run's settings, the head of the JSON (and the tail of the CSV row).
nlohmann::ordered_json settings_json(const Request& q, const sim::SimResult& one) {
  using J = nlohmann::ordered_json;
  const sim::SimOptions& o = q.o;
  J head;
  head["scenario"] = q.scenario.empty() ? J(nullptr) : J(q.scenario);
  head["predictor"] = one.predictor;
  head["series"] =
      o.predictor == sim::PredictorKind::none || o.predictor == sim::PredictorKind::dsp ? J(nullptr) : J(o.series);
  if (o.predictor == sim::PredictorKind::dsp) {
    head["line_samples"] = static_cast<long>(std::ceil(o.tm_max / q.sys.T - 1e-9));
    head["fractional"] = o.fractional;
  }
  if (o.timing != design::Timing::per_arrival) head["timing"] = design::timing_name(o.timing);  // the default: no key
  head["tm"] = o.predictor == sim::PredictorKind::csp ? J(o.tm_fixed) : J(nullptr);
  head["delay"] = one.network;
  head["loss"] = o.network.loss;
  head["duplicate"] = o.network.duplicate;
  head["setpoint"] = o.setpoint;
  head["output"] = {{"name", q.output.name}, {"unit", q.output.unit}};
  head["duration"] = o.duration;
  head["seed"] = o.seed;
  head["defaults"] = {{"duration", q.duration_note.empty() ? J(nullptr) : J(q.duration_note)},
                      {"delay", q.network_note.empty() ? J(nullptr) : J(q.network_note)}};
  return head;
}

/// "30 degC (temperature)" when the file names its output, else the number (the paper's speed).
std::string setpoint_text(const Request& q) {
  const std::string r = fmt::format("{}", q.o.setpoint);
  return q.output.from_file ? fmt::format("{} {} ({})", r, q.output.unit, q.output.name) : r;
}

/// The defaults the file left open, one line each, before the table.
void print_notes(std::ostream& os, const Request& q) {
  if (!q.duration_note.empty()) os << q.duration_note << "\n";
  if (!q.network_note.empty()) os << q.network_note << "\n";
  if (!q.duration_note.empty() || !q.network_note.empty()) os << "\n";
}

/// The single run as a table, JSON or one CSV row.
void render_run(std::ostream& os, const Request& q, const sim::SimResult& one) {
  freq::StepInfoOptions si_opt;
  si_opt.settling_band = q.o.settling_band;
  si_opt.target = q.o.setpoint;  // the run's set-point (--setpoint, else the file's)
  const render::Fields fields =
      run_fields(one, q.o.network.duplicate > 0, q.o.outage_duration > 0, freq::run_step_info(one, si_opt), si_opt);
  if (q.format == Format::json) {
    os << render::to_json(fields, settings_json(q, one)).dump(2) << "\n";
  } else if (q.format == Format::csv) {
    nlohmann::ordered_json row = render::to_json(fields);
    row.update(settings_json(q, one));  // the run's settings after its results
    print_csv_row(os, row);
  } else {
    const std::string detail = predictor_detail(q.o, q.sys);
    os << fmt::format("{}predictor {}{}{}, delay {}, loss {}, r = {}, {} s, seed {}\n\n",
                      q.scenario.empty() ? "" : q.scenario + ": ", one.predictor,
                      detail.empty() ? "" : " (" + detail + ")", timing_note(q.o), one.network, q.o.network.loss,
                      setpoint_text(q), q.o.duration, q.o.seed);
    print_notes(os, q);
    render::print_table(os, fields);
  }
}

using NamedDistributions = std::vector<std::pair<std::string, const sim::Distribution*>>;

/// The Monte Carlo metrics (over the runs) and the step information (over the runs where each is defined).
NamedDistributions mc_metrics(const sim::MonteCarloResult& r) {
  return {{"iae", &r.iae},
          {"ise", &r.ise},
          {"overshoot_percent", &r.overshoot_percent},
          {"settling_time", &r.settling_time},
          {"steady_state_error", &r.steady_state_error},
          {"duty_min_percent", &r.duty_min_percent},
          {"duty_max_percent", &r.duty_max_percent},
          {"saturation_percent", &r.saturation_percent}};
}
NamedDistributions mc_step(const sim::MonteCarloResult& r) {
  return {{"rise_time", &r.step.rise_time},
          {"settling_time", &r.step.settling_time},
          {"overshoot_percent", &r.step.overshoot_percent},
          {"undershoot_percent", &r.step.undershoot_percent},
          {"peak", &r.step.peak},
          {"peak_time", &r.step.peak_time},
          {"steady_state_error", &r.step.steady_state_error}};
}

/// The Monte Carlo summary as JSON, CSV (metric,median,p95,min,max,runs) or a table.
void render_monte_carlo(std::ostream& os, const Request& q, const sim::SimResult& one, const sim::MonteCarloResult& r) {
  using render::num;
  if (q.format == Format::json) {
    nlohmann::ordered_json j = settings_json(q, one);
    j["runs"] = r.runs;
    j["stable_share"] = r.stable_share;
    j["oscillating_share"] = r.oscillating_share;
    for (auto& [name, d] : mc_metrics(r)) j[name] = dist_json(*d);
    nlohmann::ordered_json sj;
    sj["settling_band"] = r.step.settling_band;
    for (auto& [name, d] : mc_step(r)) sj[name] = dist_json(*d);
    j["step_info"] = sj;
    os << j.dump(2) << "\n";
    return;
  }
  const bool csv = q.format == Format::csv;
  std::vector<std::vector<std::string>> rows;
  // An undefined statistic (no run has the quantity) is an empty cell in the CSV, "-" in the table.
  auto cell = [&](double x) { return std::isfinite(x) ? num(x) : std::string(csv ? "" : "-"); };
  auto add_row = [&](const std::string& name, const sim::Distribution& d) {
    rows.push_back({name, cell(d.median), cell(d.p95), cell(d.min), cell(d.max), std::to_string(d.count)});
  };
  // The table names the fixed-band settling time's band (the CSV keeps the key, as the JSON).
  for (auto& [name, d] : mc_metrics(r))
    add_row(!csv && name == "settling_time" ? "settling_time (5 % band)" : name, *d);
  for (auto& [name, d] : mc_step(r)) add_row("step_" + name, *d);
  if (csv) {
    render::print_csv(os, {"metric", "median", "p95", "min", "max", "runs"}, rows);
    return;
  }
  os << fmt::format("{}predictor {}{}, delay {}, loss {}, r = {}, {} s, {} runs from seed {}\n",
                    q.scenario.empty() ? "" : q.scenario + ": ", one.predictor, timing_note(q.o), one.network,
                    q.o.network.loss, setpoint_text(q), q.o.duration, r.runs, q.o.seed);
  os << fmt::format("stable in {} % of runs, oscillating in {} %; step_*: stepinfo, settling band {} %\n\n",
                    num(100 * r.stable_share), num(100 * r.oscillating_share), num(100 * r.step.settling_band));
  print_notes(os, q);
  render::Table t({"metric", "median", "p95", "min", "max", "runs"});
  for (auto& row : rows) t.add(row);
  t.print(os);
}

}  // namespace
}  // namespace cmd_simulate_impl

int cmd_simulate(const Args& args) {
  using namespace cmd_simulate_impl;
  const std::optional<Request> q = parse_request(args);
  if (!q) return 0;
  const design::Design design = sim::make_design(q->sys, q->o, sim::design_source(q->cfg));
  const sim::RunOptions run = sim::run_options(q->o);
  // The single run (seed --seed) is always computed: it feeds --csv, --events and --plot. Every output is
  // staged, then all are committed together (lib/core output.hpp), so a failed run writes none of them.
  const sim::SimResult one = sim::simulate(design, run);
  require_finite(one);
  if (one.trace.every > 1 && (q->csv || q->plot))
    std::cerr << fmt::format(
        "wncs simulate: note: {} periods: --csv and --plot hold one period in {} ({} rows); the metrics and the step "
        "information are over every period\n",
        one.counters.ticks, one.trace.every, one.trace.t.size());
  OutputSet outputs;
  stage_outputs(outputs, *q, one);
  std::optional<sim::MonteCarloResult> mc;
  if (q->o.runs > 0) {
    Progress progress(q->quiet);
    mc = sim::monte_carlo(design, run, q->o.runs, q->o.threads, [&](int done, int total) {
      if (progress.enabled()) progress.update(fmt::format("simulate: {}/{} runs", done, total));
    });
  }
  outputs.commit(&std::cout);
  if (mc)
    render_monte_carlo(std::cout, *q, one, *mc);
  else
    render_run(std::cout, *q, one);
  return 0;
}

}  // namespace wncs::cli
