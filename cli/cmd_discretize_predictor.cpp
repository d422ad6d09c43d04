// wncs discretize predictor: the adaptive Smith predictor G_sp(z) = (1 - G_dm(z)) G_hat(z) of paper
// eqs. (9)-(12), derived exactly in tau for any series and plant; symbolic (text, json, c, latex) or
// numeric at one delay (--tau).
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "render/table.hpp"
#include "wncs/approx/series.hpp"
#include "wncs/core/system.hpp"
#include "wncs/core/text.hpp"
#include "wncs/discretize/emit.hpp"
#include "wncs/discretize/predictor.hpp"

namespace wncs::cli {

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

/// The symbolic result as one long-format CSV table (issue 15: one table, numbers only in numeric columns):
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

std::string choose(const po::variables_map& vm, const char* opt, const Config& cfg, const char* key,
                   const std::string& fallback) {
  if (vm.count(opt)) return vm[opt].as<std::string>();
  return cfg.string(key, fallback);
}

}  // namespace

int cmd_discretize_predictor(const Args& args) {
  po::options_description desc("Options");
  desc.add_options()("allow-implausible",
                     "proceed (with a warning) when T is more than 20 times the plant's slowest time constant")(
      "series,s", po::value<std::string>()->value_name("NAME"),
      "delay series: pade, marshall, product, laguerre, paynter, dfr (Table 2), pade(m,n), a fitted "
      "ise2, or [approx.series.NAME] of the system file; default: [predictor] series, else dfr")(
      "T", po::value<std::string>()->value_name("SECONDS"),
      "sample time, seconds or with a unit (20ms); default: [sampling] T (0.02)")(
      "emit,e", po::value<std::string>()->value_name("KIND"),
      "text (default) | json | c | latex: the symbolic derivation")(
      "tau,t", po::value<std::string>()->value_name("SECONDS"),
      "print the numeric coefficients at this delay instead (table, or --format json|csv)")(
      "series-method", po::value<std::string>()->value_name("M"),
      "how G_dm is discretized: tustin (default, as in the paper), euler, backward_diff")(
      "plant-method", po::value<std::string>()->value_name("M"),
      "how G_hat is obtained: euler (default: gives the paper's eq. (2)), zoh, tustin, backward_diff, or given "
      "([predictor] ghat_num/ghat_den of the system file, descending powers of z)")(
      "prefix", po::value<std::string>()->value_name("ID"), "C identifier prefix for --emit c; default wncs_sp")(
      "output,o", po::value<std::string>()->value_name("FILE"),
      "write the result to FILE (atomically) instead of stdout");
  auto p = parse(
      args, desc, "[--series NAME] [--T SECONDS] [--emit text|json|c|latex] [--tau SECONDS [--format table|json|csv]]",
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
      "System file keys ([predictor]): series, series_method, plant_method, ghat_num, ghat_den, c_prefix.",
      "  wncs discretize predictor --series dfr\n"
      "  wncs discretize predictor --series pade --tau 0.24 --format json\n"
      "  wncs discretize predictor --series 'pade(3,3)' --emit c -o sp.c\n"
      "  wncs discretize predictor --emit latex\n");
  if (!p) return 0;
  const Config cfg = load_config(*p);
  cfg.require_known_keys("predictor", {"series", "series_method", "plant_method", "ghat_num", "ghat_den", "c_prefix"});
  const System sys = system_from_config(cfg);
  const double T = p->vm.count("T") ? parse_duration(p->vm["T"].as<std::string>(), "--T") : sys.T;
  implausible(implausible_sampling(sys, T, p->vm.count("T") ? "--T" : "sampling.T"),
              p->vm.count("allow-implausible") > 0);
  const std::string series_name = choose(p->vm, "series", cfg, "predictor.series", "dfr");
  const auto series = approx::series_by_name(series_name, &cfg);
  discretize::PredictorOptions opt;
  opt.series_method = discretize::method_from_name(
      choose(p->vm, "series-method", cfg, "predictor.series_method", "tustin"), "--series-method");
  const std::string plant_method = choose(p->vm, "plant-method", cfg, "predictor.plant_method", "euler");
  discretize::ExactPredictor ex;
  if (plant_method == "given") {
    auto num = cfg.numbers("predictor.ghat_num");
    auto den = cfg.numbers("predictor.ghat_den");
    if (!num || !den)
      throw InputError(
          fmt::format("--plant-method given needs [predictor] ghat_num and ghat_den (descending powers "
                      "of z, e.g. ghat_num = [0.0831], ghat_den = [1, -0.92]){}",
                      cfg.where("predictor")));
    discretize::QRational ghat;
    try {
      ghat = discretize::exact_discrete_tf(*num, *den);
    } catch (const InputError& e) {
      cfg.fail("predictor.ghat_den", e.what());
    }
    ex = discretize::derive_predictor(series, ghat, T, opt);
  } else {
    opt.plant_method = discretize::method_from_name(plant_method, "--plant-method");
    ex = discretize::derive_predictor(series, sys.plant, T, opt);
  }

  std::string text;
  const std::string emit = p->vm.count("emit") ? p->vm["emit"].as<std::string>() : "text";
  if (emit != "text" && emit != "json" && emit != "c" && emit != "latex")
    throw UsageError(fmt::format("--emit must be one of text, json, c, latex; got '{}'", echo(emit)));
  if (p->vm.count("tau")) {
    if (p->vm.count("emit") && emit != "json")
      throw UsageError("--tau prints numeric coefficients; combine it with --format (or --emit json), not --emit " +
                       emit);
    const double tau = parse_duration(p->vm["tau"].as<std::string>(), "--tau");
    const auto c = discretize::evaluate(discretize::to_filter(ex), tau);
    if (p->format == Format::json || emit == "json") {
      nlohmann::json j{{"series", ex.series}, {"T", T}, {"tau", tau}, {"num", c.num}, {"den", c.den}};
      text = j.dump(2) + "\n";
    } else {
      std::vector<std::vector<std::string>> rows;
      const std::size_t n = std::max(c.num.size(), c.den.size());
      for (std::size_t k = 0; k < n; ++k)
        rows.push_back({std::to_string(k), k < c.num.size() ? render::num(c.num[k], 12) : "0",
                        k < c.den.size() ? render::num(c.den[k], 12) : "0"});
      std::ostringstream os;
      if (p->format == Format::csv) {
        render::print_csv(os, {"k", "num", "den"}, rows);
      } else {
        os << fmt::format("G_sp(z) for series {} at tau = {} s, T = {} s (coefficient k multiplies z^-k)\n", ex.series,
                          tau, T);
        render::Table t({"k", "num (b_k)", "den (a_k)"});
        for (auto& r : rows) t.add(r);
        t.print(os);
      }
      text = os.str();
    }
  } else if (emit == "text" && p->format == Format::csv) {
    text = symbolic_csv(ex);
  } else if (emit == "text") {
    text = discretize::emit_text(ex);
  } else if (emit == "latex") {
    text = discretize::emit_latex(ex);
  } else if (emit == "c") {
    discretize::COptions co;
    co.prefix = p->vm.count("prefix") ? p->vm["prefix"].as<std::string>() : cfg.string("predictor.c_prefix", "wncs_sp");
    text = discretize::emit_c(ex, co);
  } else {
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
    text = j.dump(2) + "\n";
  }
  if (p->vm.count("output"))
    write_file_atomic(p->vm["output"].as<std::string>(), text);
  else
    std::cout << text;
  return 0;
}

}  // namespace wncs::cli
