// wncs sysid fit: identify K/(s + a) (and K e^{-theta s}/(s + a)) from a logged CSV (paper section 2,
// eq. (1) and its discrete form eq. (2)). Parses its options and calls wncs::sysid::fit.
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "progress.hpp"
#include "wncs/core/output.hpp"
#include "render/plot.hpp"
#include "render/table.hpp"
#include "wncs/core/system.hpp"
#include "wncs/sysid/fit.hpp"

namespace wncs::cli {
namespace {

sysid::Window parse_window(const std::string& s, std::string_view what) {
  auto c = s.find(':');
  if (c == std::string::npos || s.find(':', c + 1) != std::string::npos)
    throw UsageError(fmt::format("{} must be START:STOP (seconds), got '{}'", what, s));
  sysid::Window w;
  w.start = parse_number(s.substr(0, c), what);
  w.stop = parse_number(s.substr(c + 1), what);
  if (!(w.stop > w.start)) throw UsageError(fmt::format("{}: STOP must be > START, got '{}'", what, s));
  return w;
}

/// A named choice from an option value; a bad name is a usage error.
template <class F>
auto choice(const po::variables_map& vm, const char* opt, F parse) {
  try {
    return parse(vm[opt].as<std::string>());
  } catch (const InputError& e) {
    throw UsageError(fmt::format("--{}: {}", opt, e.what()));
  }
}

nlohmann::json num_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

int cmd_sysid_fit(const Args& args) {
  po::options_description desc("Options");
  desc.add_options()("data", po::value<std::string>()->value_name("DATA.csv"), "the logged data (CSV with a header)")(
      "model,m", po::value<std::string>()->value_name("MODEL"),
      "first-order: K/(s+a);  first-order-delay: K e^{-theta s}/(s+a)  (default: [sysid] model, else first-order)")(
      "time-col", po::value<std::string>()->default_value("t")->value_name("NAME"), "time column [s]")(
      "input-col", po::value<std::string>()->default_value("u")->value_name("NAME"), "input column (held between samples)")(
      "output-col", po::value<std::string>()->default_value("y")->value_name("NAME"), "measured output column")(
      "estimate", po::value<std::string>()->value_name("START:STOP"), "time window fitted [s] (default: all samples)")(
      "validate", po::value<std::string>()->value_name("START:STOP"), "time window for the validation fit % [s]")(
      "T", po::value<std::string>()->value_name("SECONDS"), "sampling period of the discrete model (default: [sampling] T)")(
      "no-offset", "no output offset c (default: y = model output + c, c estimated)")(
      "initial", po::value<std::string>()->value_name("STATE"),
      "rest: x(t0) = 0, u = 0 before t0;  steady: in steady state with u(t0)  (default: rest)")(
      "algorithm", po::value<std::string>()->value_name("ALG"),
      "lbfgs (NLopt LD_LBFGS, exact gradient) or bobyqa (LN_BOBYQA)  (default: lbfgs)")(
      "restarts", po::value<int>()->value_name("N"), "extra local searches from perturbed starts (default: 3)")(
      "write-config", po::value<std::string>()->value_name("FILE"),
      "write the --config system file (or the paper's) with the identified [plant] to FILE (atomic)")(
      "plot", po::value<std::string>()->value_name("FILE"), "plot measured vs model output (.svg, .png or .pdf)")(
      "quiet,q", "no progress line on stderr (shown only on a terminal, for a fit running over 1 s)");
  po::positional_options_description pos;
  pos.add("data", 1);
  auto parsed = parse(args, desc, "DATA.csv [OPTIONS]",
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
                      "system file (docs/sysid.md). A fit whose pole runs away (an integrator, a static gain) is an error.",
                      "  wncs sysid fit examples/motor-step.csv\n"
                      "  wncs sysid fit examples/motor-step.csv --model first-order-delay --estimate 0:6 --validate 6:10\n"
                      "  wncs sysid fit log.csv --time-col time --input-col pwm --output-col rps --write-config motor.toml\n"
                      "  wncs analyze tcrit --config motor.toml      # the identified plant, passed along\n",
                      true, &pos);
  if (!parsed) return 0;
  const auto& vm = parsed->vm;
  if (!vm.count("data")) throw UsageError("missing DATA.csv (see --help)");
  const Config cfg = load_config(*parsed);
  sysid::FitOptions opt = sysid::fit_options_from_config(cfg);
  const System sys = system_from_config(cfg);
  if (vm.count("model")) opt.model = choice(vm, "model", sysid::parse_model);
  if (vm.count("no-offset")) opt.offset = false;
  if (vm.count("initial")) opt.initial = choice(vm, "initial", sysid::parse_initial);
  if (vm.count("algorithm")) opt.algorithm = choice(vm, "algorithm", sysid::parse_algorithm);
  if (vm.count("restarts")) {
    opt.restarts = vm["restarts"].as<int>();
    if (opt.restarts < 0 || opt.restarts > 50) throw UsageError(fmt::format("--restarts must be in [0, 50], got {}", opt.restarts));
  }
  if (vm.count("estimate")) opt.estimate = parse_window(vm["estimate"].as<std::string>(), "--estimate");
  if (vm.count("validate")) {
    opt.validate = parse_window(vm["validate"].as<std::string>(), "--validate");
    opt.has_validate = true;
  }
  const double T = vm.count("T") ? parse_number(vm["T"].as<std::string>(), "--T") : sys.T;
  if (!(T > 0)) throw UsageError(fmt::format("--T must be > 0, got {}", T));

  const std::string path = vm["data"].as<std::string>();
  const sysid::IoData data = sysid::read_csv_file(
      path, {vm["time-col"].as<std::string>(), vm["input-col"].as<std::string>(), vm["output-col"].as<std::string>()});
  Progress progress(vm.count("quiet") > 0);
  if (progress.enabled())
    opt.progress = [&](int evals) {
      progress.update(fmt::format("sysid fit: {} samples, {} model evaluations", data.size(), evals));
    };
  const sysid::FitResult r = sysid::fit(data, opt);
  progress.done();
  if (opt.has_validate && r.validation.n == 0)
    throw InputError(fmt::format("--validate {}: no samples of {} in that window (t = {} .. {})",
                                 vm["validate"].as<std::string>(), path, data.t.front(), data.t.back()));
  if (!r.converged) throw InputError(fmt::format("{}: {}", path, r.message));
  const sysid::Discrete z = sysid::discretize(r.params, T);
  const bool delay = opt.model == sysid::Model::first_order_delay;

  if (parsed->format == Format::json) {
    nlohmann::ordered_json j;
    j["model"] = sysid::model_name(r.model);
    j["K"] = r.params.K;
    j["a"] = r.params.a;
    j["time_constant"] = 1.0 / r.params.a;
    j["theta"] = r.params.theta;
    j["offset"] = r.params.offset;
    j["fit_percent"] = r.estimation.fit_percent;
    j["r2"] = r.estimation.r2;
    j["rmse"] = r.estimation.rmse;
    j["n_estimation"] = r.estimation.n;
    if (opt.has_validate) {
      j["validation"] = {{"fit_percent", r.validation.fit_percent}, {"r2", r.validation.r2},
                         {"rmse", r.validation.rmse}, {"n", r.validation.n}};
    }
    j["std_errors"] = {{"K", num_or_null(r.std_errors.K)},
                       {"a", num_or_null(r.std_errors.a)},
                       {"theta", num_or_null(r.std_errors.theta)},
                       {"offset", num_or_null(r.std_errors.offset)}};
    j["termination"] = r.termination;
    j["algorithm"] = sysid::algorithm_name(opt.algorithm);
    j["evaluations"] = r.evaluations;
    j["local_searches"] = r.local_searches;
    j["initial"] = sysid::initial_name(opt.initial);
    j["initial_guess"] = {{"K", r.initial_guess.K}, {"a", r.initial_guess.a}, {"theta", r.initial_guess.theta},
                          {"offset", r.initial_guess.offset}};
    j["discrete"] = {{"T", z.T},
                     {"zoh", {{"b1", z.b1_zoh}, {"b2", z.b2_zoh}, {"p", z.p_zoh}, {"d", z.d}, {"l", z.l}}},
                     {"paper_form", {{"b", z.b_euler}, {"p", z.p_euler}}}};
    std::cout << j.dump(2) << "\n";
  } else if (parsed->format == Format::csv) {
    using render::num;
    auto se = [](double v) { return std::isfinite(v) ? num(v, 4) : std::string(); };
    std::vector<std::vector<std::string>> rows{
        {"K", num(r.params.K, 10), se(r.std_errors.K)},
        {"a", num(r.params.a, 10), se(r.std_errors.a)},
        {"time_constant", num(1 / r.params.a, 10), se(r.std_errors.a / (r.params.a * r.params.a))},
        {"theta", num(r.params.theta, 10), se(r.std_errors.theta)},
        {"offset", num(r.params.offset, 10), se(r.std_errors.offset)},
        {"fit_percent", num(r.estimation.fit_percent, 8), ""},
        {"r2", num(r.estimation.r2, 8), ""}};
    if (opt.has_validate) {
      rows.push_back({"validation_fit_percent", num(r.validation.fit_percent, 8), ""});
      rows.push_back({"validation_r2", num(r.validation.r2, 8), ""});
    }
    rows.push_back({"zoh_b1", num(z.b1_zoh, 10), ""});
    rows.push_back({"zoh_b2", num(z.b2_zoh, 10), ""});
    rows.push_back({"zoh_p", num(z.p_zoh, 10), ""});
    rows.push_back({"zoh_d", std::to_string(z.d), ""});
    rows.push_back({"paper_form_b", num(z.b_euler, 10), ""});
    rows.push_back({"paper_form_p", num(z.p_euler, 10), ""});
    render::print_csv(std::cout, {"quantity", "value", "std_error"}, rows);
  } else {
    using render::num;
    std::cout << fmt::format("{}: {} samples, t = {} .. {} s; model {}{}, NLopt {} ({} evaluations in {} searches)\n\n",
                             path, data.size(), num(data.t.front()), num(data.t.back()), sysid::model_name(r.model),
                             opt.offset ? " + offset" : "", sysid::algorithm_name(opt.algorithm), r.evaluations,
                             r.local_searches);
    render::Table t({"parameter", "value", "std error", "initial guess"});
    auto se = [](double v) { return std::isfinite(v) ? num(v, 3) : std::string("-"); };
    t.add({"K", num(r.params.K), se(r.std_errors.K), num(r.initial_guess.K)});
    t.add({"a [1/s]", num(r.params.a), se(r.std_errors.a), num(r.initial_guess.a)});
    t.add({"1/a [s]", num(1 / r.params.a), se(r.std_errors.a / (r.params.a * r.params.a)), num(1 / r.initial_guess.a)});
    if (delay) t.add({"theta [s]", num(r.params.theta), se(r.std_errors.theta), num(r.initial_guess.theta)});
    if (opt.offset) t.add({"offset c", num(r.params.offset), se(r.std_errors.offset), num(r.initial_guess.offset)});
    t.print(std::cout);
    std::cout << fmt::format("\nG(s) = {}{}/(s + {})\n", num(r.params.K),
                             delay && r.params.theta != 0.0 ? fmt::format(" e^(-{} s)", num(r.params.theta)) : std::string(), num(r.params.a));
    std::cout << fmt::format("estimation  t in [{}, {}]: {} samples, fit {}%, R^2 {}, RMSE {}\n",
                             num(data.t[r.estimate_range.first]), num(data.t[r.estimate_range.last - 1]),
                             r.estimation.n, num(r.estimation.fit_percent, 5), num(r.estimation.r2, 6),
                             num(r.estimation.rmse, 4));
    if (opt.has_validate)
      std::cout << fmt::format("validation  t in [{}, {}]: {} samples, fit {}%, R^2 {}, RMSE {}\n",
                               num(data.t[r.validate_range.first]), num(data.t[r.validate_range.last - 1]),
                               r.validation.n, num(r.validation.fit_percent, 5), num(r.validation.r2, 6),
                               num(r.validation.rmse, 4));
    std::cout << fmt::format("termination {}\n\n", r.termination);
    std::cout << fmt::format("Discrete model at T = {} s (paper eq. (2)):\n", num(T));
    if (z.d == 0 && z.l == 0)
      std::cout << fmt::format("  ZOH (exact)               G(z) = {}/(z - {})\n", num(z.b1_zoh), num(z.p_zoh));
    else
      std::cout << fmt::format("  ZOH (exact)               G(z) = ({} z + {})/(z^{} (z - {}))   [theta = {} T + {} T]\n",
                               num(z.b1_zoh), num(z.b2_zoh), z.d + 1, num(z.p_zoh), z.d, num(z.l, 4));
    std::cout << fmt::format("  paper's form (fwd Euler)  G(z) = {}/(z - {})   [b = K T, p = 1 - a T{}]\n",
                             num(z.b_euler), num(z.p_euler), delay && r.params.theta > 0 ? "; without the dead time" : "");
  }

  OutputSet outputs;  // --write-config and --plot are committed together (a failed plot writes neither)
  std::string wrote;
  if (vm.count("write-config")) {
    const std::string out = vm["write-config"].as<std::string>();
    const std::string base = parsed->config_path ? [&] {
      std::ifstream in(*parsed->config_path);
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
                         parsed->config_path ? *parsed->config_path : "of the paper");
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
  return 0;
}

}  // namespace wncs::cli
