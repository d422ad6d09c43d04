// wncs discretize predictor: the adaptive Smith predictor G_sp(z) = (1 - G_dm(z)) G_hat(z) of paper
// eqs. (9)-(12), derived exactly in tau for any series and plant; symbolic (text, json, c, latex) or
// numeric at one delay (--tau).
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "options.hpp"
#include "render/table.hpp"
#include "wncs/approx/series.hpp"
#include "wncs/core/system.hpp"
#include "wncs/core/text.hpp"
#include "wncs/discretize/emit.hpp"
#include "wncs/discretize/options.hpp"
#include "wncs/discretize/predictor.hpp"
#include "wncs/sim/options.hpp"

namespace wncs::cli {

namespace cmd_discretize_predictor_impl {  // this file's own names: the CLI's sources are compiled in batches
                                           // (WNCS_UNITY)
namespace {

nlohmann::json tau_polys(const discretize::QPoly& q) {
  nlohmann::json a = nlohmann::json::array();
  for (int k = 0; k <= q.degree(); ++k) a.push_back(q.at(k).to_double().c);
  return a;
}

nlohmann::json tau_polys_exact(const discretize::QPoly& q) {
  nlohmann::json a = nlohmann::json::array();
  for (int k = 0; k <= q.degree(); ++k) a.push_back(discretize::to_string(q.at(k)));
  return a;
}

nlohmann::json constants(const discretize::QPoly& q) {
  nlohmann::json a = nlohmann::json::array();
  for (int k = 0; k <= q.degree(); ++k) a.push_back(q.at(k).eval(0.0));
  return a;
}

/// The symbolic result as one long-format CSV table (one table, numbers only in numeric columns):
/// filter (gdm | ghat | sp), part (num | den), k (the coefficient of z^-k), tau_power j, coefficient of tau^j
/// (the same numbers as the JSON's gdm/ghat/num/den arrays).
std::string symbolic_csv(const discretize::ExactPredictor& ex) {
  std::vector<std::vector<std::string>> rows;
  auto add = [&](const char* filter, const char* part, const discretize::QPoly& q, bool constant) {
    for (int k = 0; k <= q.degree(); ++k) {
      if (constant) {
        rows.push_back({filter, part, std::to_string(k), "0", render::num(q.at(k).eval(0.0), 12)});
        continue;
      }
      const auto c = q.at(k).to_double().c;
      for (std::size_t j = 0; j < c.size(); ++j)
        rows.push_back({filter, part, std::to_string(k), std::to_string(j), render::num(c[j], 12)});
    }
  };
  add("gdm", "num", ex.gdm.num, false);
  add("gdm", "den", ex.gdm.den, false);
  add("ghat", "num", ex.ghat.num, true);
  add("ghat", "den", ex.ghat.den, true);
  add("sp", "num", ex.sp.num, false);
  add("sp", "den", ex.sp.den, false);
  std::ostringstream os;
  render::print_csv(os, {"filter", "part", "k", "tau_power", "coefficient"}, rows);
  return os.str();
}

constexpr const char* kDescription =
    "Derive the adaptive digital Smith predictor of the paper (section 4.1, eqs. (9)-(12)):\n"
    "  G_dm(z): the delay series e^{-s tau} ~ num(s tau)/den(s tau) discretized by Tustin at T (eq. (10)),\n"
    "  G_hat(z): the plant discretized (forward Euler by default, which gives eq. (2)),\n"
    "  G_sp(z) = (1 - G_dm(z)) G_hat(z) in negative powers of z (eq. (11)) and its difference equation (12).\n"
    "Every coefficient is derived exactly (rational arithmetic; decimals of the system file are taken as\n"
    "written, 4.159 = 4159/1000) as a polynomial in tau over one common denominator D(tau). For every unit-DC-\n"
    "gain series the numerator vanishes at z = 1 (the predictor's steady-state output is 0): the paper's\n"
    "printed g(t_m) = f(t_m) is a sign typo, g = -f (docs/paper-errata.md).\n"
    "--emit c gives C99 functions computing the coefficients for a tau with D computed once (what the\n"
    "embedded controller uses). With --tau it prints the numbers at one delay; JSON keys\n"
    "{\"series\",\"T\",\"tau\",\"num\":[b0,b1,..],\"den\":[1,a1,..]}, index k the coefficient of z^-k.\n"
    "--format csv without --tau: one table filter,part,k,tau_power,coefficient (filter gdm, ghat or sp;\n"
    "part num or den; the coefficient of tau^tau_power in the coefficient of z^-k).\n"
    "System file keys ([predictor]): series, series_method, plant_method, ghat_num, ghat_den, c_prefix.";

constexpr const char* kExamples =
    "  wncs discretize predictor --series dfr\n"
    "  wncs discretize predictor --series pade --tau 0.24 --format json\n"
    "  wncs discretize predictor --series 'pade(3,3)' --emit c -o sp.c\n"
    "  wncs discretize predictor --emit latex\n";

/// What the command line and the system file ask for: the settings ([predictor], then the flags of
/// discretize::predictor_option_table), the system (its plant and user series), T, the output format.
struct Request {
  discretize::PredictorSettings s;
  Config cfg;
  System sys;
  double T = 0;
  Format format = Format::table;
};

std::optional<Request> parse_request(const Args& args) {
  const auto table = discretize::predictor_option_table();
  po::options_description desc("Options");
  add_flags(desc, table, "allow-implausible", "output");
  auto p = parse(args, desc,
                 "[--series NAME] [--T SECONDS] [--emit text|json|c|latex] [--tau SECONDS [--format table|json|csv]]",
                 kDescription, kExamples);
  if (!p) return std::nullopt;
  Config cfg = load_config(*p);  // before the aggregate: see load_config in common.cpp
  Request q{{}, std::move(cfg), {}, 0, p->format};
  // [predictor] also holds simulate's keys (lib/sim's table): accepted here, read there.
  q.s = discretize::predictor_settings_from_config(q.cfg, option_keys(sim::sim_option_table(), "predictor"));
  q.sys = system_from_config(q.cfg);
  apply_flags(p->vm, table, q.s);
  q.T = q.s.T.value_or(q.sys.T);
  implausible(implausible_sampling(q.sys, q.T, q.s.T ? "--T" : "sampling.T"), q.s.allow_implausible);
  if (q.s.tau && q.s.emit && *q.s.emit != "json")
    throw UsageError("--tau prints numeric coefficients; combine it with --format (or --emit json), not --emit " +
                     *q.s.emit);
  return q;
}

/// G_hat(z) of [predictor] ghat_num / ghat_den (plant_method "given"), exact.
discretize::QRational given_ghat(const Request& q) {
  if (!q.s.ghat_num || !q.s.ghat_den)
    throw InputError(
        fmt::format("--plant-method given needs [predictor] ghat_num and ghat_den (descending powers "
                    "of z, e.g. ghat_num = [0.0831], ghat_den = [1, -0.92]){}",
                    q.cfg.where("predictor")));
  try {
    return discretize::exact_discrete_tf(*q.s.ghat_num, *q.s.ghat_den);
  } catch (const InputError& e) {
    q.cfg.fail("predictor.ghat_den", e.what());
  }
}

/// Eqs. (9)-(11), exact in tau.
discretize::ExactPredictor derive(const Request& q) {
  const auto series = approx::series_by_name(q.s.series, &q.cfg);
  discretize::PredictorOptions opt;
  opt.series_method = q.s.series_method;
  if (q.s.plant_method == "given") return discretize::derive_predictor(series, given_ghat(q), q.T, opt);
  opt.plant_method = discretize::method_from_name(q.s.plant_method, "--plant-method");
  return discretize::derive_predictor(series, q.sys.plant, q.T, opt);
}

/// The numbers at one delay: JSON {series, T, tau, num, den}, CSV k,num,den or a table.
std::string numeric_text(const Request& q, const discretize::ExactPredictor& ex, double tau) {
  const auto c = discretize::evaluate(discretize::to_filter(ex), tau);
  if (q.format == Format::json || q.s.emit)  // --emit with --tau is json (parse_request)
    return nlohmann::json{{"series", ex.series}, {"T", q.T}, {"tau", tau}, {"num", c.num}, {"den", c.den}}.dump(2) +
           "\n";
  std::vector<std::vector<std::string>> rows;
  const std::size_t n = std::max(c.num.size(), c.den.size());
  for (std::size_t k = 0; k < n; ++k)
    rows.push_back({std::to_string(k), k < c.num.size() ? render::num(c.num[k], 12) : "0",
                    k < c.den.size() ? render::num(c.den[k], 12) : "0"});
  std::ostringstream os;
  if (q.format == Format::csv) {
    render::print_csv(os, {"k", "num", "den"}, rows);
    return os.str();
  }
  os << fmt::format("G_sp(z) for series {} at tau = {} s, T = {} s (coefficient k multiplies z^-k)\n", ex.series, tau,
                    q.T);
  render::Table t({"k", "num (b_k)", "den (a_k)"});
  for (auto& r : rows) t.add(r);
  t.print(os);
  return os.str();
}

/// The symbolic derivation as JSON: the series, both filters and G_sp as tau-polynomials, exact and in double.
std::string symbolic_json(const discretize::ExactPredictor& ex, double T) {
  nlohmann::json j{{"series", ex.series},
                   {"T", T},
                   {"series_method", ex.series_method},
                   {"plant_method", ex.plant_method},
                   {"series_num", ex.series_num.to_double().c},
                   {"series_den", ex.series_den.to_double().c},
                   {"gdm", {{"num", tau_polys(ex.gdm.num)}, {"den", tau_polys(ex.gdm.den)}}},
                   {"ghat", {{"num", constants(ex.ghat.num)}, {"den", constants(ex.ghat.den)}}},
                   {"num", tau_polys(ex.sp.num)},
                   {"den", tau_polys(ex.sp.den)},
                   {"exact",
                    {{"gdm_num", tau_polys_exact(ex.gdm.num)},
                     {"gdm_den", tau_polys_exact(ex.gdm.den)},
                     {"num", tau_polys_exact(ex.sp.num)},
                     {"den", tau_polys_exact(ex.sp.den)}}},
                   {"num_at_z1", discretize::to_string(ex.num_at_dc)}};
  return j.dump(2) + "\n";
}

/// The symbolic derivation in the --emit form (text: or the long CSV with --format csv).
std::string symbolic_text(const Request& q, const discretize::ExactPredictor& ex) {
  const std::string emit = q.s.emit.value_or("text");
  if (emit == "text") return q.format == Format::csv ? symbolic_csv(ex) : discretize::emit_text(ex);
  if (emit == "latex") return discretize::emit_latex(ex);
  if (emit == "c") {
    discretize::COptions co;
    co.prefix = q.s.c_prefix;
    return discretize::emit_c(ex, co);
  }
  return symbolic_json(ex, q.T);
}

}  // namespace
}  // namespace cmd_discretize_predictor_impl

int cmd_discretize_predictor(const Args& args) {
  using namespace cmd_discretize_predictor_impl;
  const std::optional<Request> q = parse_request(args);
  if (!q) return 0;
  const discretize::ExactPredictor ex = derive(*q);
  const std::string text = q->s.tau ? numeric_text(*q, ex, *q->s.tau) : symbolic_text(*q, ex);
  if (q->s.output)
    write_file_atomic(*q->s.output, text);
  else
    std::cout << text;
  return 0;
}

}  // namespace wncs::cli
