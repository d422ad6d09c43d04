// wncs sysid fit: identify K/(s + a) (and K e^{-theta s}/(s + a)) from a logged CSV (paper section 2,
// eq. (1) and its discrete form eq. (2)). Parses its options and calls wncs::sysid::fit.
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "options.hpp"
#include "progress.hpp"
#include "render/fields.hpp"
#include "render/plot.hpp"
#include "render/table.hpp"
#include "wncs/core/output.hpp"
#include "wncs/core/sampling.hpp"
#include "wncs/core/system.hpp"
#include "wncs/core/text.hpp"
#include "wncs/sysid/fit.hpp"
#include "wncs/sysid/options.hpp"

namespace wncs::cli {
namespace {

sysid::Window parse_window(const std::string& s, std::string_view what) {
  return usage_choice([&] { return sysid::parse_window(s, what); });  // a bad window is a usage error (exit 2)
}

using render::Field;
using render::Fields;

/// The result's field list: names are the JSON keys; the text (10 significant digits, 8 for the fit
/// figures) is the CSV's value column. JSON-only fields are the details (the search, the discrete model
/// as an object); text-only fields are the CSV's flat rows of the same values.
Fields result_fields(const sysid::FitResult& r, const sysid::FitOptions& opt, const sysid::Discrete& z) {
  const auto& P = r.params;
  Fields f{render::json_only("model", sysid::model_name(r.model)),
           render::number("K", "", P.K, 10),
           render::number("dc_gain", "", P.K / P.a, 10),
           render::number("a", "1/s", P.a, 10),
           render::number("time_constant", "s", 1.0 / P.a, 10),
           render::number("theta", "s", P.theta, 10),
           render::number("offset", "", P.offset, 10),
           render::number("fit_percent", "%", r.estimation.fit_percent, 8),
           render::number("r2", "", r.estimation.r2, 8),
           render::json_only("rmse", r.estimation.rmse),
           render::json_only("n_estimation", r.estimation.n)};
  if (opt.has_validate) {
    f.push_back(render::json_only("validation", {{"fit_percent", r.validation.fit_percent},
                                                 {"r2", r.validation.r2},
                                                 {"rmse", r.validation.rmse},
                                                 {"n", r.validation.n}}));
    f.push_back(render::text_only("validation_fit_percent", render::num(r.validation.fit_percent, 8)));
    f.push_back(render::text_only("validation_r2", render::num(r.validation.r2, 8)));
  }
  const Fields se{render::number("K", "", r.std_errors.K, 4), render::number("a", "", r.std_errors.a, 4),
                  render::number("theta", "", r.std_errors.theta, 4),
                  render::number("offset", "", r.std_errors.offset, 4)};
  f.push_back(render::json_only("std_errors", render::to_json(se)));
  f.push_back(render::json_only("termination", termination_name(r.termination)));
  f.push_back(render::json_only("algorithm", sysid::algorithm_name(opt.algorithm)));
  f.push_back(render::json_only("evaluations", r.evaluations));
  f.push_back(render::json_only("local_searches", r.local_searches));
  f.push_back(render::json_only("initial", sysid::initial_name(opt.initial)));
  const auto& g = r.initial_guess;
  f.push_back(render::json_only("initial_guess", {{"K", g.K}, {"a", g.a}, {"theta", g.theta}, {"offset", g.offset}}));
  f.push_back(render::json_only("discrete",
                                {{"T", z.T},
                                 {"zoh", {{"b1", z.b1_zoh}, {"b2", z.b2_zoh}, {"p", z.p_zoh}, {"d", z.d}, {"l", z.l}}},
                                 {"paper_form", {{"b", z.b_euler}, {"p", z.p_euler}}}}));
  f.push_back(render::text_only("zoh_b1", render::num(z.b1_zoh, 10)));
  f.push_back(render::text_only("zoh_b2", render::num(z.b2_zoh, 10)));
  f.push_back(render::text_only("zoh_p", render::num(z.p_zoh, 10)));
  f.push_back(render::text_only("zoh_d", std::to_string(z.d)));
  f.push_back(render::text_only("paper_form_b", render::num(z.b_euler, 10)));
  f.push_back(render::text_only("paper_form_p", render::num(z.p_euler, 10)));
  return f;
}

/// The standard error of each estimated quantity (text, 4 digits; empty when not estimated).
std::string std_error_text(const sysid::FitResult& r, const std::string& name) {
  const auto& e = r.std_errors;
  const double a = r.params.a;
  if (name == "K") return render::number("", "", e.K, 4).text;
  if (name == "a") return render::number("", "", e.a, 4).text;
  if (name == "time_constant") return render::number("", "", e.a / (a * a), 4).text;
  if (name == "theta") return render::number("", "", e.theta, 4).text;
  if (name == "offset") return render::number("", "", e.offset, 4).text;
  return "";
}

/// CSV: one record per text field, {quantity, value, std_error}.
void print_fit_csv(const Fields& f, const sysid::FitResult& r) {
  std::vector<Fields> records;
  for (const auto& x : f)
    if (x.show != Field::Show::json_only)
      records.push_back({render::text("quantity", x.name), render::text("value", x.text),
                         render::text("std_error", std_error_text(r, x.name))});
  render::print_csv(std::cout, records);
}

/// The human view: the parameter table with the initial guess, the fit figures, the discrete model.
void print_fit_table(const sysid::FitResult& r, const sysid::FitOptions& opt, const sysid::Discrete& z,
                     const sysid::IoData& data, const std::string& path, double T) {
  using render::num;
  const bool delay = opt.model == sysid::Model::first_order_delay;
  std::cout << fmt::format("{}: {} samples, t = {} .. {} s; model {}{}, NLopt {} ({} evaluations in {} searches)\n\n",
                           path, data.size(), num(data.t.front()), num(data.t.back()), sysid::model_name(r.model),
                           opt.offset ? " + offset" : "", sysid::algorithm_name(opt.algorithm), r.evaluations,
                           r.local_searches);
  render::Table t({"parameter", "value", "std error", "initial guess"});
  auto se = [](double v) { return std::isfinite(v) ? num(v, 3) : std::string("-"); };
  t.add({"K (numerator)", num(r.params.K), se(r.std_errors.K), num(r.initial_guess.K)});
  // The DC gain G(0) = K/a; its standard error needs the K-a covariance, which the fit does not report: "-".
  t.add({"DC gain K/a", num(r.params.K / r.params.a), "-", num(r.initial_guess.K / r.initial_guess.a)});
  t.add({"a [1/s]", num(r.params.a), se(r.std_errors.a), num(r.initial_guess.a)});
  t.add({"1/a [s]", num(1 / r.params.a), se(r.std_errors.a / (r.params.a * r.params.a)), num(1 / r.initial_guess.a)});
  if (delay) t.add({"theta [s]", num(r.params.theta), se(r.std_errors.theta), num(r.initial_guess.theta)});
  if (opt.offset) t.add({"offset c", num(r.params.offset), se(r.std_errors.offset), num(r.initial_guess.offset)});
  t.print(std::cout);
  std::cout << fmt::format(
      "\nG(s) = {}{}/(s + {})\n", num(r.params.K),
      delay && r.params.theta != 0.0 ? fmt::format(" e^(-{} s)", num(r.params.theta)) : std::string(), num(r.params.a));
  auto window = [&](const char* what, const sysid::IndexRange& w, const sysid::Quality& q) {
    std::cout << fmt::format("{}  t in [{}, {}]: {} samples, fit {}%, R^2 {}, RMSE {}\n", what, num(data.t[w.first]),
                             num(data.t[w.last - 1]), q.n, num(q.fit_percent, 5), num(q.r2, 6), num(q.rmse, 4));
  };
  window("estimation", r.estimate_range, r.estimation);
  if (opt.has_validate) window("validation", r.validate_range, r.validation);
  std::cout << fmt::format("termination {}\n\n", termination_name(r.termination));
  std::cout << fmt::format("Discrete model at T = {} s (paper eq. (2)):\n", num(T));
  if (z.d == 0 && z.l == 0)
    std::cout << fmt::format("  ZOH (exact)               G(z) = {}/(z - {})\n", num(z.b1_zoh), num(z.p_zoh));
  else
    std::cout << fmt::format("  ZOH (exact)               G(z) = ({} z + {})/(z^{} (z - {}))   [theta = {} T + {} T]\n",
                             num(z.b1_zoh), num(z.b2_zoh), z.d + 1, num(z.p_zoh), z.d, num(z.l, 4));
  std::cout << fmt::format("  paper's form (fwd Euler)  G(z) = {}/(z - {})   [b = K T, p = 1 - a T{}]\n",
                           num(z.b_euler), num(z.p_euler),
                           delay && r.params.theta > 0 ? "; without the dead time" : "");
}

/// The fit options: the [sysid] table of the system file, then the flags of the option table (a bad
/// flag value is a usage error; the range is the table's), then the windows.
sysid::FitOptions fit_options(const po::variables_map& vm, const Config& cfg) {
  sysid::FitOptions opt = sysid::fit_options_from_config(cfg);
  apply_flags(vm, sysid::fit_option_table(), opt);
  if (vm.count("estimate")) opt.estimate = parse_window(vm["estimate"].as<std::string>(), "--estimate");
  if (vm.count("validate")) {
    opt.validate = parse_window(vm["validate"].as<std::string>(), "--validate");
    opt.has_validate = true;
  }
  return opt;
}

/// --write-config and --plot, committed together (a failed plot writes neither).
void write_outputs(const po::variables_map& vm, const Parsed& parsed, const sysid::FitResult& r,
                   const sysid::IoData& data, const std::string& path) {
  OutputSet outputs;
  std::string wrote;
  if (vm.count("write-config")) {
    const std::string out = vm["write-config"].as<std::string>();
    const std::string base = parsed.config_path ? [&] {
      std::ifstream in(*parsed.config_path);
      return std::string(std::istreambuf_iterator<char>(in), {});
    }()
                                                : std::string(Config::builtin_default_text());
    const std::string text = sysid::replace_plant_section(
        base, r.params,
        fmt::format("Identified by wncs sysid fit from {} ({} model, fit {:.2f}%).\nG(s) = K e^(-theta s)/(s + a); "
                    "the output offset c = {} is not part of the plant.",
                    path, sysid::model_name(r.model), r.estimation.fit_percent, render::num(r.params.offset)));
    outputs.add(out, text, "--write-config");
    wrote += fmt::format("wrote {} (the system file {} with the identified [plant])\n", out,
                         parsed.config_path ? *parsed.config_path : "of the paper");
  }
  if (vm.count("plot")) {
    render::Panel p{"Measured and model output", "t [s]", "y", {}, {}, {}, false, {}, {}, {}, {}};
    p.series.push_back({"measured", data.t, data.y, "points", 1});
    p.series.push_back({fmt::format("model ({:.2f}% fit)", r.estimation.fit_percent), data.t, r.yhat, "lines", 2});
    if (r.estimate_range.first > 0) p.vlines.push_back({data.t[r.estimate_range.first], "estimate"});
    if (r.estimate_range.last < data.size()) p.vlines.push_back({data.t[r.estimate_range.last - 1], "estimate end"});
    render::Panel pu{"Input (held between samples)", "t [s]", "u", {}, {}, {}, false, {}, {}, {}, {}};
    pu.series.push_back({"u", data.t, data.u, "steps", 2});
    render::plot(outputs, {p, pu}, vm["plot"].as<std::string>());
    wrote += fmt::format("wrote {}\n", vm["plot"].as<std::string>());
  }
  outputs.commit(&std::cout);
  std::cerr << wrote;
}

constexpr const char* kDescription =
    "Identify the plant from logged input/output data: G(s) = K/(s + a), or K e^{-theta s}/(s + a)\n"
    "with a continuous dead time theta, plus an output offset c (paper section 2, eq. (1)).\n"
    "The model is simulated exactly on the data's input held between samples (irregular sampling\n"
    "is fine) and the output error is minimised with NLopt from an ARX least-squares guess, with\n"
    "restarts. Prints K, a, the time constant 1/a, theta, c with standard errors\n"
    "sqrt(diag((J^T J)^-1 s^2)), fit % = (1 - NRMSE) x 100 and R^2 on the estimation (and validation)\n"
    "window, NLopt's termination reason, and the discrete model at T: ZOH b/(z - p) and the\n"
    "paper's form of eq. (2) (which is forward Euler: b = K T, p = 1 - a T).\n"
    "CSV: a header line naming the columns, '#' comments and blank lines allowed.\n"
    "Defaults of --model, --no-offset, --initial, --algorithm, --restarts: the [sysid] table of the\n"
    "system file (docs/sysid.md). A fit whose pole runs away (an integrator, a static gain) is an error.";

constexpr const char* kExamples =
    "  wncs sysid fit examples/motor-step.csv\n"
    "  wncs sysid fit examples/motor-step.csv --model first-order-delay --estimate 0:6 --validate 6:10\n"
    "  wncs sysid fit log.csv --time-col time --input-col pwm --output-col rps --write-config motor.toml\n"
    "  wncs analyze tcrit --config motor.toml      # the identified plant, passed along\n";

/// What the command line asks for: the data file and its columns, the fit's settings ([sysid], then the flags
/// of sysid::fit_option_table, then the windows), T of the discrete model, the outputs.
struct Request {
  Parsed parsed;
  std::string path;
  sysid::FitOptions opt;
  double T = 0;
};

std::optional<Request> parse_request(const Args& args) {
  po::options_description desc("Options");
  const auto table = sysid::fit_option_table();  // the [sysid] settings' rows (lib/sysid/options.hpp)
  desc.add_options()("data", po::value<std::string>()->value_name("DATA.csv"), "the logged data (CSV with a header)");
  add_flags(desc, table, "model", "model");
  desc.add_options()("time-col", po::value<std::string>()->default_value("t")->value_name("NAME"),
                     "time column [s] (see --time-unit)")("time-unit", po::value<std::string>()->value_name("s|ms"),
                                                          "unit of the time column (default: s)")(
      "allow-implausible", "proceed (with a warning) when the samples are 100 or more times T apart")(
      "input-col", po::value<std::string>()->default_value("u")->value_name("NAME"),
      "input column (held between samples)")(
      "output-col", po::value<std::string>()->default_value("y")->value_name("NAME"), "measured output column")(
      "estimate", po::value<std::string>()->value_name("START:STOP"), "time window fitted [s] (default: all samples)")(
      "validate", po::value<std::string>()->value_name("START:STOP"), "time window for the validation fit % [s]")(
      "T", po::value<std::string>()->value_name("SECONDS"),
      "sampling period of the discrete model (default: [sampling] T)");
  add_flags(desc, table, "no-offset", "restarts");
  desc.add_options()("write-config", po::value<std::string>()->value_name("FILE"),
                     "write the --config system file (or the paper's) with the identified [plant] to FILE (atomic)")(
      "plot", po::value<std::string>()->value_name("FILE"), "plot measured vs model output (.svg, .png or .pdf)")(
      "quiet,q", "no progress line on stderr (shown only on a terminal, for a fit running over 1 s)");
  po::positional_options_description pos;
  pos.add("data", 1);
  auto parsed = parse(args, desc, "DATA.csv [OPTIONS]", kDescription, kExamples, true, &pos);
  if (!parsed) return std::nullopt;
  const auto& vm = parsed->vm;
  if (!vm.count("data")) throw UsageError("missing DATA.csv (see --help)");
  const Config cfg = load_config(*parsed);
  sysid::FitOptions fit = fit_options(vm, cfg);  // before the aggregate: see load_config in common.cpp
  Request q{*parsed, vm["data"].as<std::string>(), std::move(fit), 0};
  const System sys = system_from_config(cfg);
  q.T = vm.count("T") ? parse_duration(vm["T"].as<std::string>(), "--T") : sys.T;
  if (!sampling_period_range().contains(q.T))
    throw UsageError(fmt::format("--T {} s, got {}", sampling_period_range().describe(), q.T));
  return q;
}

/// The data: the named columns, the time in seconds, its sampling checked against T.
sysid::IoData read_data(const Request& q) {
  const auto& vm = q.parsed.vm;
  sysid::IoData data = sysid::read_csv_file(
      q.path,
      {vm["time-col"].as<std::string>(), vm["input-col"].as<std::string>(), vm["output-col"].as<std::string>()});
  if (vm.count("time-unit")) {
    const std::string u = vm["time-unit"].as<std::string>();
    if (u == "ms")
      for (double& t : data.t) t /= 1000.0;
    else if (u != "s")
      throw UsageError(fmt::format("--time-unit must be s or ms, got '{}'", echo(u)));
  }
  if (auto odd = sysid::check_sampling_interval(data, q.T)) {
    if (!vm.count("allow-implausible"))
      throw InputError(fmt::format("{}: {}; --allow-implausible proceeds anyway", echo(q.path), *odd));
    std::cerr << "warning: " << echo(q.path) << ": " << *odd << "\n";
  }
  return data;
}

/// sysid::fit with a progress line; a fit that did not converge, or an empty validation window, is an error.
sysid::FitResult run_fit(const Request& q, const sysid::IoData& data) {
  sysid::FitOptions opt = q.opt;
  Progress progress(q.parsed.vm.count("quiet") > 0);
  if (progress.enabled())
    opt.progress = [&](int evals) {
      progress.update(fmt::format("sysid fit: {} samples, {} model evaluations", data.size(), evals));
    };
  sysid::FitResult r = sysid::fit(data, opt);
  progress.done();
  if (opt.has_validate && r.validation.n == 0)
    throw InputError(fmt::format("--validate {}: no samples of {} in that window (t = {} .. {})",
                                 q.parsed.vm["validate"].as<std::string>(), q.path, data.t.front(), data.t.back()));
  if (!r.converged()) throw InputError(fmt::format("{}: {}", q.path, sysid::describe(r)));
  return r;
}

}  // namespace

int cmd_sysid_fit(const Args& args) {
  const std::optional<Request> q = parse_request(args);
  if (!q) return 0;
  const sysid::IoData data = read_data(*q);
  const sysid::FitResult r = run_fit(*q, data);
  const sysid::Discrete z = sysid::discretize(r.params, q->T);
  if (q->parsed.format == Format::json)
    std::cout << render::to_json(result_fields(r, q->opt, z)).dump(2) << "\n";
  else if (q->parsed.format == Format::csv)
    print_fit_csv(result_fields(r, q->opt, z), r);
  else
    print_fit_table(r, q->opt, z, data, q->path, q->T);
  write_outputs(q->parsed.vm, q->parsed, r, data, q->path);
  return 0;
}

}  // namespace wncs::cli
