// wncs discretize plant: the plant G(s) of the system file discretized at T by ZOH, Tustin, forward or
// backward Euler (paper eq. (1) -> eq. (2)), with its distance from the paper's printed G(z) = 0.0831/(z - 0.92).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "render/table.hpp"
#include "wncs/core/system.hpp"
#include "wncs/discretize/plant.hpp"

namespace wncs::cli {

namespace {

using discretize::DiscreteTf;

// "0.08318 / (z - 0.92224)": the transfer function in positive powers of z.
std::string positive_powers(const DiscreteTf& g) {
  const int n = static_cast<int>(g.den.size()) - 1;
  auto poly = [&](const std::vector<double>& c) {
    std::string s;
    for (int k = 0; k < static_cast<int>(c.size()); ++k) {
      const double v = c[static_cast<std::size_t>(k)];
      if (v == 0.0) continue;
      const int p = n - k;
      std::string mag = render::num(std::abs(v), 6);
      std::string zt = p == 0 ? "" : (p == 1 ? "z" : fmt::format("z^{}", p));
      std::string term = (zt.empty() ? mag : (mag == "1" ? zt : mag + " " + zt));
      if (s.empty())
        s = (v < 0 ? "-" : "") + term;
      else
        s += (v < 0 ? " - " : " + ") + term;
    }
    return s.empty() ? std::string("0") : s;
  };
  std::string num = poly(g.num), den = poly(g.den);
  if (n == 0) return num;
  const bool several = std::count_if(g.num.begin(), g.num.end(), [](double v) { return v != 0.0; }) > 1;
  return (several ? "(" + num + ")" : num) + " / (" + den + ")";
}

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

}  // namespace

int cmd_discretize_plant(const Args& args) {
  po::options_description desc("Options");
  desc.add_options()("method,m", po::value<std::string>()->default_value("euler")->value_name("M"),
                     "zoh | tustin (bilinear) | euler (forward) | backward_diff | all")(
      "T", po::value<double>()->value_name("SECONDS"), "sample time; default: [sampling] T of the system file (0.02)");
  auto p = parse(args, desc, "[--method zoh|tustin|euler|backward_diff|all] [--T SECONDS] [--format table|json|csv]",
                 "Discretize the plant G(s) of the system file ([plant] num/den, paper eq. (1)) at sample time T.\n"
                 "Prints G(z) in negative powers of z (index k = coefficient of z^-k, den[0] = 1) and in positive\n"
                 "powers, its poles and DC gain. zoh holds the input (exact for a piecewise-constant drive); tustin\n"
                 "substitutes s = (2/T)(1 - z^-1)/(1 + z^-1); euler s = (z - 1)/T; backward_diff s = (z - 1)/(T z).\n"
                 "euler is the default because it is the method that gives the paper's G(z) = 0.0831/(z - 0.92)\n"
                 "(eq. (2)): 4.159 T = 0.08318, 1 - 3.888 T = 0.92224. For the paper's system the table shows how\n"
                 "far each method is from eq. (2) (largest relative difference of the frequency response up to\n"
                 "Nyquist). JSON: {\"method\":..,\"T\":..,\"num\":[..],\"den\":[..]} (--method all: a list of them).",
                 "  wncs discretize plant\n  wncs discretize plant --method all\n"
                 "  wncs discretize plant --method zoh --T 0.01 --format json\n");
  if (!p) return 0;
  const Config cfg = load_config(*p);
  const System sys = system_from_config(cfg);
  const double T = p->vm.count("T") ? p->vm["T"].as<double>() : sys.T;
  const std::string mname = p->vm["method"].as<std::string>();
  std::vector<discretize::Method> methods;
  if (mname == "all")
    methods = {discretize::Method::zoh, discretize::Method::tustin, discretize::Method::euler,
               discretize::Method::backward_diff};
  else
    methods = {usage_choice([&] { return discretize::method_from_name(mname, "--method"); })};
  std::vector<DiscreteTf> out;
  for (auto m : methods) out.push_back(discretize::discretize_plant(sys.plant, T, m));

  // The paper's printed eq. (2) applies to the paper's own plant and T only.
  const bool paper_system = sys.plant.tf.num == Poly{4.159} && sys.plant.tf.den == Poly{3.888, 1.0} &&
                            sys.plant.dead_time == 0.0 && T == 0.02;
  const DiscreteTf paper{discretize::Method::euler, 0.02, {0.0, 0.0831}, {1.0, -0.92}};

  if (p->format == Format::json) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& g : out)
      list.push_back({{"method", discretize::method_name(g.method)}, {"T", g.T}, {"num", g.num},
                      {"den", g.den}});
    std::cout << (mname == "all" ? list : list[0]).dump(2) << "\n";
    return 0;
  }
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
    std::vector<std::string> row{discretize::method_name(g.method), positive_powers(g), list(g.num), list(g.den),
                                 poles.empty() ? "-" : poles, render::num(g.dc_gain(), 8)};
    if (paper_system) row.push_back(render::num(max_rel_diff(g, paper), 4));
    rows.push_back(std::move(row));
  }
  if (p->format == Format::csv) {
    render::print_csv(std::cout, headers, rows);
    return 0;
  }
  render::Table t(headers);
  for (auto& r : rows) t.add(r);
  std::cout << fmt::format("Plant G(s) of {} discretized at T = {} s (continuous DC gain {})\n", cfg.source(), T,
                           render::num(sys.plant.tf.dc_gain(), 8));
  t.print(std::cout);
  if (paper_system)
    std::cout << "paper eq. (2): G(z) = 0.0831 / (z - 0.92); euler gives 0.08318 / (z - 0.92224), the printed "
                 "digits truncated (0.08318 rounds to 0.0832)\n";
  return 0;
}

}  // namespace wncs::cli
