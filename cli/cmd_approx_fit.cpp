// wncs approx fit: the delay approximant of a given form that minimises the exact ISE (NLopt), and how it
// compares with every series of Table 2. Parses its options and calls wncs::approx::fit.
#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "options.hpp"
#include "render/fields.hpp"
#include "render/plot.hpp"
#include "render/table.hpp"
#include "wncs/approx/compare.hpp"
#include "wncs/approx/fit.hpp"
#include "wncs/approx/options.hpp"
#include "wncs/core/text.hpp"

namespace wncs::cli {

std::vector<render::Panel> approx_plot_panels(const std::vector<approx::Approximant>& series, double tau);

namespace cmd_approx_fit_impl {  // this file's own names: the CLI's sources are compiled in batches (WNCS_UNITY)
namespace {

std::string poly_text(const Poly& p) {
  std::string s;
  for (std::size_t k = 0; k < p.c.size(); ++k) {
    const double c = p.c[k];
    if (k == 0)
      s = render::num(c, 10);
    else
      s += fmt::format(" {} {} x{}", c < 0 ? "-" : "+", render::num(std::abs(c), 10),
                       k > 1 ? fmt::format("^{}", k) : "");
  }
  return s;
}

}  // namespace

namespace {

using render::Field;
using render::Fields;

/// One series of the comparison (the fit, then Table 2) at tau = 1 and at each --tau: JSON {name,
/// ise_tau1, ratio_to_fit}; CSV the same plus one ise_tau_<tau> column per delay. Missing: null / empty.
Fields comparison_fields(const approx::Approximant& a, const approx::IseResult& e, double fit_ise,
                         const std::vector<double>& taus) {
  std::optional<double> ratio;
  if (e.value) ratio = *e.value / fit_ise;
  Fields f{render::text_only("series", a.name), render::json_only("name", a.name),
           render::number("ise_tau1", "s", e.value, 10), render::number("ratio_to_fit", "", ratio, 6)};
  for (double t : taus)
    f.push_back(render::text_only(fmt::format("ise_tau_{}", render::num(t)),
                                  render::number("", "s", approx::ise(a, t).value, 10).text));
  return f;
}

using Comparison = std::vector<std::pair<approx::Approximant, approx::IseResult>>;

void print_fit_json(const approx::FitSettings& f, const approx::FitResult& r, const approx::Analysis& an,
                    const approx::Approximant& start, const Comparison& cmp) {
  const auto& opt = f.fit;
  nlohmann::ordered_json ise = nlohmann::ordered_json::array();
  for (double t : f.taus) ise.push_back({{"tau", t}, {"value", *approx::ise(r.approximant, t).value}});
  nlohmann::json poles = nlohmann::json::array();
  for (const auto& p : an.poles) poles.push_back({p.real(), p.imag()});
  nlohmann::ordered_json comparison = nlohmann::ordered_json::array();
  for (const auto& [a, e] : cmp) comparison.push_back(render::to_json(comparison_fields(a, e, r.ise, {})));
  Fields top{render::json_only("name", r.approximant.name),
             render::json_only("form", opt.all_pass ? "allpass" : "general"),
             render::json_only("m", r.approximant.num.degree()),
             render::json_only("n", r.approximant.den.degree()),
             render::json_only("num", r.approximant.num.c),
             render::json_only("den", r.approximant.den.c)};
  if (opt.all_pass && opt.n == 2)
    top.push_back(render::json_only("coefficients", {{"a", r.params[0]}, {"b", r.params[1]}}));
  for (auto&& x :
       {render::json_only("ise_tau1", r.ise), render::json_only("ise", ise), render::json_only("start", start.name),
        render::json_only("start_ise_tau1", r.start_ise), render::json_only("status", termination_name(r.status)),
        render::json_only("evaluations", r.evaluations), render::json_only("restarts", r.restarts),
        render::json_only("gradient_norm", r.gradient_norm),
        render::json_only("stable", an.stability == approx::Stability::stable), render::json_only("poles_x", poles),
        render::json_only("comparison", comparison)})
    top.push_back(x);
  std::cout << render::to_json(top).dump(2) << "\n";
}

void print_fit_csv(const approx::FitSettings& f, const approx::FitResult& r, const Comparison& cmp) {
  std::vector<Fields> records;
  for (const auto& [a, e] : cmp) records.push_back(comparison_fields(a, e, r.ise, f.taus));
  render::print_csv(std::cout, records);
}

void print_fit_table(const approx::FitSettings& f, const approx::FitResult& r, const approx::Analysis& an,
                     const approx::Approximant& start, const Comparison& cmp) {
  const auto& opt = f.fit;
  std::cout << fmt::format(
      "{}: minimum-ISE {} form, x = s tau\n", r.approximant.name,
      opt.all_pass ? fmt::format("all-pass order {}", opt.n) : fmt::format("({},{})", opt.m, opt.n));
  std::cout << "  num(x) = " << poly_text(r.approximant.num) << "\n";
  std::cout << "  den(x) = " << poly_text(r.approximant.den) << "\n";
  if (opt.all_pass && opt.n == 2)
    std::cout << fmt::format("  a = {}, b = {}   (Table 2's DFR: a = 0.49, b = 0.0954; Pade: 0.5, 1/12)\n",
                             render::num(r.params[0], 8), render::num(r.params[1], 8));
  std::cout << fmt::format("  ISE(tau) = {} * tau   (start {}: {} * tau)\n", render::num(r.ise, 8), start.name,
                           render::num(r.start_ise, 8));
  std::cout << fmt::format("  NLopt LN_NELDERMEAD: {}, {} evaluations, {} restart(s), |grad ISE| = {}\n",
                           termination_name(r.status), r.evaluations, r.restarts, render::num(r.gradient_norm, 2));
  std::cout << fmt::format("  poles (x): ");
  for (std::size_t i = 0; i < an.poles.size(); ++i)
    std::cout << (i ? ", " : "") << fmt::format("{}{:+.6g}j", render::num(an.poles[i].real(), 6), an.poles[i].imag());
  std::cout << fmt::format("   ({})\n\n", approx::to_string(an.stability));
  std::vector<std::string> head{"series", "ISE(1)", "vs fit"};
  for (double t : f.taus) head.push_back(fmt::format("tau={}", render::num(t)));
  render::Table table(head);
  for (const auto& [a, e] : cmp) {
    std::vector<std::string> row{a.name, e.value ? render::num(*e.value, 6) : "none",
                                 e.value ? fmt::format("{:+.1f}%", (*e.value / r.ise - 1) * 100) : "-"};
    for (double t : f.taus) {
      const approx::IseResult v = approx::ise(a, t);
      row.push_back(v.value ? render::num(*v.value, 5) : "none");
    }
    table.add(row);
  }
  table.print(std::cout);
  std::cout << fmt::format("\nuse it as: --series {}   (none = no infinite-horizon ISE: marginally stable)\n",
                           r.approximant.name);
}

}  // namespace

namespace {

constexpr const char* kDescription =
    "Fit the coefficients of a rational approximant of e^{-s tau} that minimise the exact infinite-horizon\n"
    "ISE of its unit-step response against H(t - tau) (the closed-form ISE of `wncs approx compare`).\n"
    "The ISE scales exactly as tau ISE(1), so the fit is done once at tau = 1 and holds for every delay.\n"
    "Default: the second-order all-pass form (1 - a s tau + b s^2 tau^2)/(1 + a s tau + b s^2 tau^2) of\n"
    "Table 2. NLopt Nelder-Mead (LN_NELDERMEAD) from the Pade start, restarted from its own optimum until\n"
    "it stops improving; unstable candidates are rejected. Prints the coefficients, the ISE, NLopt's\n"
    "termination reason, the evaluations, the gradient norm at the optimum (evidence of a minimum) and\n"
    "a comparison with every series of Table 2. The result is usable wherever a series is named:\n"
    "--series ise2 (all-pass, n = 2), ise_allpass(N), ise(M,N) (fitted on first use, deterministic).";

constexpr const char* kExamples =
    "  wncs approx fit                                  # the minimum-ISE all-pass 2nd-order series (ise2)\n"
    "  wncs approx fit --general 2,2 --format json\n"
    "  wncs approx compare --series dfr,product,ise2     # then use it like any other series\n";

struct FitRequest {
  approx::FitSettings s;
  Format format = Format::table;
};

/// The flags (approx::fit_option_table); --order and --general exclude each other.
std::optional<FitRequest> parse_fit(const Args& args) {
  po::options_description desc("Options");
  add_flags(desc, approx::fit_option_table(), "order", "plot-tau");
  auto parsed = parse(args, desc, "[--order N | --general M,N] [--tau LIST] [--plot FILE]", kDescription, kExamples);
  if (!parsed) return std::nullopt;
  const auto& vm = parsed->vm;
  if (vm.count("general") && !vm["order"].defaulted())
    throw UsageError("give either --order N (all-pass) or --general M,N, not both");
  // The fit reads nothing from the system file, but a command that takes --config reads it: a malformed file
  // or a bad [approx] series is an error here as in approx compare, never ignored.
  if (parsed->config_path) {
    const Config cfg = load_config(*parsed);
    (void)approx::series_names(&cfg);
  }
  FitRequest q{{}, parsed->format};
  apply_flags(vm, approx::fit_option_table(), q.s);
  return q;
}

/// The fit and every Table 2 series at tau = 1 (exact ISE; ISE(tau) = tau ISE(1)).
Comparison comparison(const approx::FitResult& r) {
  Comparison cmp;
  cmp.emplace_back(r.approximant, approx::ise(r.approximant, 1.0));
  for (const auto& a : approx::table2()) cmp.emplace_back(a, approx::ise(a, 1.0));
  return cmp;
}

/// The plot: the fit, its Pade start, DFR and the product series.
void plot_fit(const approx::FitSettings& f, const approx::FitResult& r, const approx::Approximant& start) {
  std::vector<approx::Approximant> s{r.approximant, start};
  for (const auto& a : approx::table2())
    if (a.name == "dfr" || a.name == "product") s.push_back(a);
  render::plot(approx_plot_panels(s, f.plot_tau), *f.plot);
  std::cerr << "wrote " << *f.plot << "\n";
}

}  // namespace
}  // namespace cmd_approx_fit_impl

int cmd_approx_fit(const Args& args) {
  using namespace cmd_approx_fit_impl;
  const std::optional<FitRequest> q = parse_fit(args);
  if (!q) return 0;
  const approx::FitSettings& f = q->s;
  const approx::FitResult r = approx::fit(f.fit);
  const approx::Analysis an = approx::analyse(r.approximant);
  const Comparison cmp = comparison(r);
  const approx::Approximant start = approx::pade(f.fit.all_pass ? f.fit.n : f.fit.m, f.fit.n);
  if (f.plot) plot_fit(f, r, start);
  if (q->format == Format::json)
    print_fit_json(f, r, an, start, cmp);
  else if (q->format == Format::csv)
    print_fit_csv(f, r, cmp);
  else
    print_fit_table(f, r, an, start, cmp);
  return 0;
}

}  // namespace wncs::cli
