// wncs analyze tcrit: the critical delay (delay margin) of the loop without predictor and every stability
// crossing up to a bound (paper section 5: t_crit of DDE (16)). Parses its options and calls
// wncs::tds::critical_delay. Further analyses add one call, one JSON key and one table line below.
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "render/table.hpp"
#include "wncs/core/system.hpp"
#include "wncs/loop/margin.hpp"
#include "wncs/tds/crossing.hpp"

namespace wncs::cli {
namespace {

using render::num;

/// The paper's own figure for DDE (16): its Galerkin estimate read from Fig. 9 (section 5).
constexpr double kPaperTcrit = 0.369;
/// Bounds on the work a user can ask for (issue 12): --max-tau 1e308 used to hang, 1e6 printed 932k lines.
constexpr double kMaxTauBound = 1e6;
constexpr int kMaxCrossingsListed = 1000;

double parse_positive(const std::string& s, std::string_view what) {
  const double v = parse_duration(s, what);  // seconds or with a unit (300ms)
  if (!(v > 0)) throw InputError(fmt::format("{} must be > 0 s, got {:g} s", what, v));
  return v;
}

}  // namespace

int cmd_analyze_tcrit(const Args& args) {
  po::options_description desc("Options");
  desc.add_options()("max-tau", po::value<std::string>()->default_value("2")->value_name("T"),
                     "list crossings for delays in [0, T] [s], 0 < T <= 1e6 (at most 1000 crossings are listed)")(
      "require-tcrit", po::value<std::string>()->value_name("X"),
      "design requirement: exit 3 (requirement not met) when t_crit < X [s]");
  auto parsed =
      parse(args, desc, "[--max-tau T] [--require-tcrit X] [--format table|json|csv]",
            "The critical delay t_crit (delay margin) of the loop without predictor (paper eq. 14): the\n"
            "smallest delay at which a characteristic root reaches the imaginary axis, and every crossing\n"
            "up to --max-tau with its direction. One delay: exact crossing conditions; s = i omega is a root\n"
            "at delay tau iff i omega is an eigenvalue of A0 + A1 e^{-i theta} with omega tau = theta + 2 pi k\n"
            "(for P(s) + Q(s) e^{-s tau}: |P(i omega)| = |Q(i omega)|); the direction is the sign of\n"
            "Re ds/dtau. Several delays ([dde] with more delays): all delays scaled together, sweep of the\n"
            "rightmost real part plus bisection. For the paper's system the exact t_crit is printed beside\n"
            "the paper's Galerkin estimate (0.369 s, Fig. 9). Default: --max-tau 2.\n\n"
            "Also reported: the critical delay of the loop as implemented on the boards (JSON key\n"
            "sampled_loop): G(z) by ZOH at T, the PI of eq. (3) summing errors per sample, and a round-trip\n"
            "delay of d whole samples; the largest d for which every closed-loop pole is inside the unit\n"
            "circle, and tau_crit = d T. It differs from DDE (16), which uses Ki as a continuous gain\n"
            "(docs/paper-errata.md).",
            "  wncs analyze tcrit\n"
            "  wncs analyze tcrit --format json\n"
            "  wncs analyze tcrit --config examples/dde-3state.toml --max-tau 5\n"
            "  wncs analyze tcrit --require-tcrit 0.3 && echo 'delay margin ok'   # exit 3 if not\n");
  if (!parsed) return 0;
  const auto& vm = parsed->vm;
  tds::CriticalOptions opt;
  opt.max_tau = parse_positive(vm["max-tau"].as<std::string>(), "--max-tau");
  if (opt.max_tau > kMaxTauBound)
    throw InputError(fmt::format("--max-tau must be <= {:g} s (the bound on the delays searched), got {}", kMaxTauBound,
                                 vm["max-tau"].as<std::string>()));
  opt.max_crossings = kMaxCrossingsListed;
  std::optional<double> require;
  if (vm.count("require-tcrit")) require = parse_positive(vm["require-tcrit"].as<std::string>(), "--require-tcrit");

  const Config cfg = load_config(*parsed);
  const tds::DdeSpec spec = tds::dde_from_config(cfg);
  opt.offset = spec.from_loop ? spec.dead_time : 0.0;
  const tds::CriticalResult r = tds::critical_delay(spec.dde, opt);
  // The loop as actually implemented (issue 4): G(z) by ZOH, the PI of eq. (3), delay in whole samples.
  std::optional<loop::SampledLoopMargin> sampled;
  std::string sampled_note;
  if (spec.from_loop) {
    const System sys = system_from_config(cfg);
    const double d = sys.plant.dead_time / sys.T;
    if (std::abs(d - std::round(d)) < 1e-9)
      sampled = loop::sampled_loop_margin(sys);
    else
      sampled_note = "not computed: plant.dead_time is not a whole number of samples";
  }

  if (parsed->format == Format::json) {
    nlohmann::ordered_json j;
    j["tau_crit"] = r.tau_crit ? nlohmann::json(*r.tau_crit) : nlohmann::json(nullptr);
    j["omega"] = r.tau_crit ? nlohmann::json(r.omega) : nlohmann::json(nullptr);
    j["crossings"] = nlohmann::json::array();
    for (const auto& c : r.crossings)
      j["crossings"].push_back({{"tau", c.tau},
                                {"omega", c.omega},
                                {"direction", c.destabilizing ? "destabilizing" : "stabilizing"},
                                {"re_dsdtau", c.re_dsdtau},
                                {"residual", c.residual}});
    j["stable_at_zero"] = r.stable_at_zero;
    j["max_tau"] = opt.max_tau;
    j["crossings_truncated"] = r.truncated;
    j["max_crossings"] = opt.max_crossings;
    j["method"] = r.method;
    if (spec.is_paper) j["paper_tau_crit"] = kPaperTcrit;
    if (sampled)
      j["sampled_loop"] = {{"max_stable_delay_samples", sampled->max_stable_delay_samples},
                           {"tau_crit", sampled->tau_crit},
                           {"limited", sampled->limited}};
    else
      j["sampled_loop"] = nullptr;
    std::cout << j.dump(2) << "\n";
  } else if (parsed->format == Format::csv) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& c : r.crossings)
      rows.push_back({num(c.tau, 12), num(c.omega, 12), c.destabilizing ? "destabilizing" : "stabilizing",
                      num(c.re_dsdtau, 6), num(c.residual, 3)});
    render::print_csv(std::cout, {"tau", "omega", "direction", "re_dsdtau", "residual"}, rows);
  } else {
    std::cout << fmt::format(
        "Critical delay of {}\n",
        spec.from_loop
            ? fmt::format("the loop without predictor (eq. 14) of {}{}", spec.source, spec.is_paper ? ", DDE (16)" : "")
            : fmt::format("[dde] of {} ({} delay{})", spec.source, spec.dde.delays.size(),
                          spec.dde.delays.size() == 1 ? "" : "s"));
    std::cout << fmt::format("method: {}\n", r.method);
    std::cout << fmt::format("stable at tau = 0: {} (rightmost real part {})\n", r.stable_at_zero ? "yes" : "no",
                             num(r.rightmost_at_zero, 6));
    if (r.tau_crit)
      std::cout << fmt::format("t_crit = {} s at omega = {} rad/s\n", num(*r.tau_crit, 6), num(r.omega, 6));
    else
      std::cout << fmt::format("t_crit > {} s (no destabilizing crossing up to --max-tau)\n", num(opt.max_tau));
    if (spec.is_paper)
      std::cout << fmt::format("paper (Galerkin, Fig. 9): {} s   (exact crossing above; see docs/analysis.md)\n",
                               num(kPaperTcrit));
    if (!sampled_note.empty()) std::cout << "sampled loop as implemented: " << sampled_note << "\n";
    if (sampled) {
      if (sampled->max_stable_delay_samples < 0)
        std::cout << "sampled loop as implemented (ZOH G(z), PI of eq. (3)): unstable even without delay\n";
      else
        std::cout << fmt::format(
            "sampled loop as implemented (ZOH G(z), PI of eq. (3)): stable up to {}{} samples of round-trip delay,\n"
            "  tau_crit = {} s (a different loop from DDE (16): see docs/paper-errata.md)\n",
            sampled->limited ? ">= " : "", sampled->max_stable_delay_samples, num(sampled->tau_crit, 6));
    }
    std::cout << fmt::format("\ncrossings for tau in [0, {}] s:\n", num(opt.max_tau));
    render::Table t({"tau [s]", "omega [rad/s]", "direction", "Re ds/dtau", "residual"});
    for (const auto& c : r.crossings)
      t.add({num(c.tau, 10), num(c.omega, 10), c.destabilizing ? "destabilizing" : "stabilizing", num(c.re_dsdtau, 4),
             num(c.residual, 2)});
    t.print(std::cout);
    if (r.truncated)
      std::cout << fmt::format(
          "(the first {} crossings only: the bound on the crossings listed; t_crit is the first)\n", opt.max_crossings);
  }
  if (r.truncated && parsed->format != Format::table)
    std::cerr << fmt::format("note: the first {} crossings only (the bound on the crossings listed)\n",
                             opt.max_crossings);

  if (require) {
    if (!r.tau_crit && opt.max_tau < *require)
      throw InputError(
          fmt::format("--require-tcrit {} is beyond --max-tau {}: raise --max-tau to check it", *require, opt.max_tau));
    if (r.tau_crit && *r.tau_crit < *require) {
      std::cerr << fmt::format("requirement not met: t_crit = {} s < --require-tcrit {} s\n", num(*r.tau_crit, 6),
                               num(*require));
      return static_cast<int>(ExitCode::requirement_not_met);
    }
  }
  return 0;
}

}  // namespace wncs::cli
