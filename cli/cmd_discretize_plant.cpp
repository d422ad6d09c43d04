// wncs discretize plant: the plant G(s) of the system file discretized at T by every c2d method of
// python-control / scipy (zoh, foh, tustin with prewarp, euler, backward_diff, impulse, matched, gbt; paper
// eq. (1) -> eq. (2)), with its distance from the paper's printed G(z) = 0.0831/(z - 0.92).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "commands.hpp"
#include "options.hpp"
#include "render/table.hpp"
#include "wncs/core/sampling.hpp"
#include "wncs/core/system.hpp"
#include "wncs/discretize/plant.hpp"
#include "wncs/freq/format.hpp"

namespace wncs::cli {

namespace cmd_discretize_plant_impl {  // this file's own names: the CLI's sources are compiled in batches (WNCS_UNITY)
namespace {

using discretize::DiscreteTf;

// Largest relative difference |G(e^{jwT}) - P(e^{jwT})| / |P| over 400 frequencies up to Nyquist.
double max_rel_diff(const DiscreteTf& g, const DiscreteTf& p) {
  double worst = 0;
  for (int i = 0; i <= 400; ++i) {
    const double theta = M_PI * i / 400.0;
    const std::complex<double> z = std::polar(1.0, theta);
    worst = std::max(worst, std::abs(g(z) - p(z)) / std::abs(p(z)));
  }
  return worst;
}

/// What the command line asks for: the plant, T, the methods and their parameters.
struct PlantRequest {
  Config cfg;
  System sys;
  double T = 0;
  std::string mname;
  discretize::C2dOptions opt;
  std::vector<discretize::Method> methods;
  Format format = Format::table;
};

std::optional<PlantRequest> parse_plant_request(const Args& args) {
  po::options_description desc("Options");
  desc.add_options()("allow-implausible",
                     "proceed (with a warning) when T is more than 20 times the plant's slowest time constant")(
      "method,m", po::value<std::string>()->default_value("euler")->value_name("M"),
      "zoh | foh | tustin (bilinear) | euler (forward_euler) | backward_diff | impulse | matched | gbt "
      "| all")("T", po::value<std::string>()->value_name("SECONDS"),
               "sample time, seconds or with a unit (20ms); default: [sampling] T of the system file (0.02)")(
      "prewarp", po::value<double>()->value_name("W"),
      "tustin: match the frequency response at W rad/s, 0 < W < pi/T (python-control's prewarp_frequency)")(
      "alpha", po::value<double>()->value_name("A"),
      "gbt: s = (z - 1)/(T (A z + 1 - A)), A in [0, 1]: 0 forward Euler, 0.5 tustin, 1 backward Euler (default 0.5)");
  auto p = parse(args, desc, "[--method M|all] [--T SECONDS] [--prewarp W] [--alpha A] [--format table|json|csv]",
                 "Discretize the plant G(s) e^{-theta s} of the system file ([plant] num/den or A, B, C, D; paper\n"
                 "eq. (1)) at sample time T, with the names and conventions of python-control's c2d and scipy's\n"
                 "cont2discrete: zoh holds the input (exact for a piecewise-constant drive); foh the triangle\n"
                 "(first-order, non-causal) hold; tustin s = (2/T)(1 - z^-1)/(1 + z^-1), with --prewarp W\n"
                 "s = (W/tan(W T/2))(..); euler s = (z - 1)/T; backward_diff s = (z - 1)/(T z); impulse the impulse\n"
                 "response sampled and scaled by T (MATLAB, scipy); matched maps poles and zeros by e^{sT} and keeps\n"
                 "the DC gain (python-control); gbt the generalized bilinear transform with --alpha.\n"
                 "Biproper plants (a direct feed-through, e.g. [plant] D != 0) are accepted (not by impulse). A dead\n"
                 "time theta = d T becomes z^-d; zoh also takes a fractional one (modified z-transform: one more\n"
                 "numerator term and a pole at z = 0). Prints G(z) in negative powers of z (index k = coefficient\n"
                 "of z^-k, den[0] = 1) and in positive powers with T, its poles and DC gain. euler is the default\n"
                 "because it gives the paper's G(z) = 0.0831/(z - 0.92) (eq. (2)): 4.159 T = 0.08318,\n"
                 "1 - 3.888 T = 0.92224; for the paper's system the table shows each method's largest relative\n"
                 "difference from eq. (2) up to Nyquist. JSON: {\"method\":..,\"T\":..,\"num\":[..],\"den\":[..]}\n"
                 "(gbt adds \"alpha\", tustin with --prewarp \"prewarp\"; --method all: a list of them, methods\n"
                 "that do not apply to this plant are left out with a note on stderr). CSV: one row per method,\n"
                 "columns method,T,alpha,prewarp_rad_per_s,num_0..,den_0..,pole_1_re,pole_1_im,..,dc_gain (empty\n"
                 "where a value does not apply; max_rel_diff_vs_eq2 for the paper's system).",
                 "  wncs discretize plant\n  wncs discretize plant --method all\n"
                 "  wncs discretize plant --method zoh --T 0.01 --format json\n"
                 "  wncs discretize plant --method tustin --prewarp 5.86\n"
                 "  wncs discretize plant --method gbt --alpha 0.25\n");
  if (!p) return std::nullopt;
  const auto& vm = p->vm;
  Config cfg = load_config(*p);  // before the aggregate: see load_config in common.cpp
  std::string method = vm["method"].as<std::string>();
  PlantRequest q{std::move(cfg), System{}, 0, std::move(method), {}, {}, p->format};
  q.sys = system_from_config(q.cfg, /*allow_biproper=*/true);
  q.T = vm.count("T") ? parse_duration(vm["T"].as<std::string>(), "--T") : q.sys.T;
  // The one range of a sampling period, as for sampling.T; exit 2, as every flag.
  if (vm.count("T")) check_flag_value(OptionType::duration, sampling_period_range(), q.T, "--T");
  implausible(implausible_sampling(q.sys, q.T, vm.count("T") ? "--T" : "sampling.T"),
              vm.count("allow-implausible") > 0);
  if (vm.count("prewarp")) q.opt.prewarp = vm["prewarp"].as<double>();
  if (vm.count("alpha")) q.opt.alpha = vm["alpha"].as<double>();
  if (q.mname == "all")
    q.methods = {discretize::Method::zoh,           discretize::Method::foh,
                 discretize::Method::tustin,        discretize::Method::euler,
                 discretize::Method::backward_diff, discretize::Method::impulse,
                 discretize::Method::matched,       discretize::Method::gbt};
  else
    q.methods = {usage_choice([&] { return discretize::method_from_name(q.mname, "--method"); })};
  auto has = [&](discretize::Method m) { return std::find(q.methods.begin(), q.methods.end(), m) != q.methods.end(); };
  if (vm.count("prewarp") && !has(discretize::Method::tustin))
    throw UsageError("--prewarp applies to --method tustin (or all) only");
  if (vm.count("alpha") && !has(discretize::Method::gbt))
    throw UsageError("--alpha applies to --method gbt (or all) only");
  return q;
}

/// G(z) of each method; with several, a method that does not apply is left out with a note on stderr.
std::vector<DiscreteTf> discretize_all(const PlantRequest& q) {
  std::vector<DiscreteTf> out;
  for (auto m : q.methods) {
    if (q.methods.size() == 1) {
      out.push_back(discretize::discretize_plant(q.sys.plant, q.T, m, q.opt));
      continue;
    }
    try {
      out.push_back(discretize::discretize_plant(q.sys.plant, q.T, m, q.opt));
    } catch (const InputError& e) {
      std::cerr << fmt::format("wncs: note: {} left out: {}\n", discretize::method_name(m), e.what());
    }
  }
  if (out.empty()) throw InputError("no discretization method applies to this plant (see the notes above)");
  return out;
}

std::string method_label(const DiscreteTf& g, const discretize::C2dOptions& opt) {
  if (g.method == discretize::Method::gbt) return fmt::format("gbt (alpha {})", render::num(opt.alpha));
  if (g.method == discretize::Method::tustin && opt.prewarp != 0.0)
    return fmt::format("tustin (prewarp {} rad/s)", render::num(opt.prewarp));
  return discretize::method_name(g.method);
}

/// The paper's printed eq. (2), G(z) = 0.0831/(z - 0.92), applies to the paper's own plant and T only.
const DiscreteTf kPaperEq2{discretize::Method::euler, 0.02, {0.0, 0.0831}, {1.0, -0.92}};
bool is_paper_system(const PlantRequest& q) {
  return q.sys.plant.tf.num == Poly{4.159} && q.sys.plant.tf.den == Poly{3.888, 1.0} && q.sys.plant.dead_time == 0.0 &&
         q.T == 0.02;
}

void print_plant_json(std::ostream& os, const PlantRequest& q, const std::vector<DiscreteTf>& out) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& g : out) {
    nlohmann::json j{{"method", discretize::method_name(g.method)}, {"T", g.T}, {"num", g.num}, {"den", g.den}};
    if (g.method == discretize::Method::gbt) j["alpha"] = q.opt.alpha;
    if (g.method == discretize::Method::tustin && q.opt.prewarp != 0.0) j["prewarp"] = q.opt.prewarp;
    list.push_back(j);
  }
  os << (q.mname == "all" ? list : list[0]).dump(2) << "\n";
}

void print_plant_csv(std::ostream& os, const PlantRequest& q, const std::vector<DiscreteTf>& out, bool paper_system) {
  const DiscreteTf& paper = kPaperEq2;
  // One column per number: num_k / den_k the coefficients of z^-k, pole_i_re / pole_i_im, the
  // method's parameters in their own columns (empty where they do not apply).
  std::size_t nn = 0, nd = 0, np = 0;
  for (const auto& g : out) {
    nn = std::max(nn, g.num.size());
    nd = std::max(nd, g.den.size());
    np = std::max(np, g.poles().size());
  }
  std::vector<std::string> headers{"method", "T", "alpha", "prewarp_rad_per_s"};
  for (std::size_t k = 0; k < nn; ++k) headers.push_back(fmt::format("num_{}", k));
  for (std::size_t k = 0; k < nd; ++k) headers.push_back(fmt::format("den_{}", k));
  for (std::size_t i = 1; i <= np; ++i) {
    headers.push_back(fmt::format("pole_{}_re", i));
    headers.push_back(fmt::format("pole_{}_im", i));
  }
  headers.push_back("dc_gain");
  if (paper_system) headers.push_back("max_rel_diff_vs_eq2");
  std::vector<std::vector<std::string>> rows;
  for (const auto& g : out) {
    std::vector<std::string> row{
        discretize::method_name(g.method), render::num(g.T, 12),
        g.method == discretize::Method::gbt ? render::num(q.opt.alpha, 12) : "",
        g.method == discretize::Method::tustin && q.opt.prewarp != 0.0 ? render::num(q.opt.prewarp, 12) : ""};
    // Coefficients beyond a polynomial's length are zero (a shorter numerator), not missing.
    for (std::size_t k = 0; k < nn; ++k) row.push_back(k < g.num.size() ? render::num(g.num[k], 12) : "0");
    for (std::size_t k = 0; k < nd; ++k) row.push_back(k < g.den.size() ? render::num(g.den[k], 12) : "0");
    const auto poles = g.poles();
    for (std::size_t i = 0; i < np; ++i) {
      row.push_back(i < poles.size() ? render::num(poles[i].real(), 12) : "");
      row.push_back(i < poles.size() ? render::num(poles[i].imag(), 12) : "");
    }
    row.push_back(render::num(g.dc_gain(), 12));
    if (paper_system) row.push_back(render::num(max_rel_diff(g, paper), 6));
    rows.push_back(std::move(row));
  }
  render::print_csv(os, headers, rows);
}

void print_plant_table(std::ostream& os, const PlantRequest& q, const std::vector<DiscreteTf>& out, bool paper_system) {
  const DiscreteTf& paper = kPaperEq2;
  std::vector<std::string> headers{"method", "G(z)", "num (z^-k)", "den (z^-k)", "poles", "DC gain"};
  if (paper_system) headers.push_back("max rel diff vs eq. (2)");
  std::vector<std::vector<std::string>> rows;
  for (const auto& g : out) {
    auto list = [](const std::vector<double>& v) {
      std::string s;
      for (double x : v) {  // append, not operator+ on temporaries: GCC 12 warns -Wrestrict on that (a false positive)
        if (!s.empty()) s += ' ';
        s += render::num(x, 8);
      }
      return s;
    };
    std::string poles;
    for (auto z : g.poles()) {
      if (!poles.empty()) poles += ' ';
      poles += std::abs(z.imag()) < 1e-12 ? render::num(z.real(), 8)
                                          : fmt::format("{}{:+}j", render::num(z.real(), 6), z.imag());
    }
    std::vector<std::string> row{method_label(g, q.opt),
                                 freq::discrete_tf_string(g.num, g.den, g.T),
                                 list(g.num),
                                 list(g.den),
                                 poles.empty() ? "-" : poles,
                                 render::num(g.dc_gain(), 8)};
    if (paper_system) row.push_back(render::num(max_rel_diff(g, paper), 4));
    rows.push_back(std::move(row));
  }
  render::Table t(headers);
  for (auto& r : rows) t.add(r);
  os << fmt::format("Plant G(s) = {} of {} discretized at T = {} s (continuous DC gain {})\n",
                    freq::continuous_tf_string(q.sys.plant.tf, q.sys.plant.dead_time), q.cfg.source(), q.T,
                    render::num(q.sys.plant.tf.dc_gain(), 8));
  t.print(os);
  if (paper_system)
    os << "paper eq. (2): G(z) = 0.0831 / (z - 0.92); euler gives 0.08318 / (z - 0.92224), the printed "
          "digits truncated (0.08318 rounds to 0.0832)\n";
}

}  // namespace
}  // namespace cmd_discretize_plant_impl

int cmd_discretize_plant(const Args& args) {
  using namespace cmd_discretize_plant_impl;
  const std::optional<PlantRequest> q = parse_plant_request(args);
  if (!q) return 0;
  const std::vector<DiscreteTf> out = discretize_all(*q);
  const bool paper_system = is_paper_system(*q);
  if (q->format == Format::json)
    print_plant_json(std::cout, *q, out);
  else if (q->format == Format::csv)
    print_plant_csv(std::cout, *q, out, paper_system);
  else
    print_plant_table(std::cout, *q, out, paper_system);
  return 0;
}

}  // namespace wncs::cli
