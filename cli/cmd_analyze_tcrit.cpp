// wncs analyze tcrit: the critical delay (delay margin) of the loop without predictor and every stability
// crossing up to a bound (paper section 5: t_crit of DDE (16)). Parses its options and calls
// wncs::tds::critical_delay. Further analyses add one call, one JSON key and one table line below.
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "options.hpp"
#include "render/fields.hpp"
#include "render/table.hpp"
#include "wncs/core/system.hpp"
#include "wncs/loop/margin.hpp"
#include "wncs/tds/crossing.hpp"
#include "wncs/tds/options.hpp"

namespace wncs::cli {
namespace {

using render::num;

/// The paper's own figure for DDE (16): its Galerkin estimate read from Fig. 9 (section 5).
constexpr double kPaperTcrit = 0.369;
/// The bound on the work a user can ask for: 1e6 delays printed 932k lines. (--max-tau's own
/// bound, (0, 1e6] s, is its row in tds::tcrit_option_table.)
constexpr int kMaxCrossingsListed = 1000;

constexpr const char* kDescription =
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
    "(docs/paper-errata.md).";

constexpr const char* kExamples =
    "  wncs analyze tcrit\n"
    "  wncs analyze tcrit --format json\n"
    "  wncs analyze tcrit --config examples/dde-3state.toml --max-tau 5\n"
    "  wncs analyze tcrit --require-tcrit 0.3 && echo 'delay margin ok'   # exit 3 if not\n";

/// What the command line asks for (tds::tcrit_option_table), with the system file and the output format.
struct Request {
  tds::TcritSettings s;
  Config cfg;
  Format format = Format::table;
};

std::optional<Request> parse_request(const Args& args) {
  po::options_description desc("Options");
  add_flags(desc, tds::tcrit_option_table(), "max-tau", "require-tcrit");
  auto parsed =
      parse(args, desc, "[--max-tau T] [--require-tcrit X] [--format table|json|csv]", kDescription, kExamples);
  if (!parsed) return std::nullopt;
  Config cfg = load_config(*parsed);  // before the aggregate: see load_config in common.cpp
  Request q{{}, std::move(cfg), parsed->format};
  apply_flags(parsed->vm, tds::tcrit_option_table(), q.s);
  return q;
}

/// The results: the DDE's critical delay and crossings, and the loop as the boards run it.
struct Tcrit {
  tds::DdeSpec spec;
  tds::CriticalOptions opt;
  tds::CriticalResult r;
  std::optional<loop::SampledLoopMargin> sampled;
  std::string sampled_note;  ///< why `sampled` was not computed ("" when it was, or not asked)
};

Tcrit compute(const Request& q) {
  Tcrit t;
  t.spec = tds::dde_from_config(q.cfg);
  t.opt.max_tau = q.s.max_tau;
  t.opt.max_crossings = kMaxCrossingsListed;
  t.opt.offset = t.spec.from_loop ? t.spec.dead_time : 0.0;
  t.r = tds::critical_delay(t.spec.dde, t.opt);
  // The loop as actually implemented: G(z) by ZOH, the PI of eq. (3), delay in whole samples.
  if (t.spec.from_loop) {
    const System sys = system_from_config(q.cfg);
    const double d = sys.plant.dead_time / sys.T;
    if (std::abs(d - std::round(d)) < 1e-9)
      t.sampled = loop::sampled_loop_margin(sys);
    else
      t.sampled_note = "not computed: plant.dead_time is not a whole number of samples";
  }
  return t;
}

/// One crossing as the JSON's crossings[] object and the CSV's row (the table shows fewer digits).
render::Fields crossing_fields(const tds::Crossing& c) {
  return {render::number("tau", "s", c.tau, 12), render::number("omega", "rad/s", c.omega, 12),
          render::text("direction", c.destabilizing ? "destabilizing" : "stabilizing"),
          render::number("re_dsdtau", "1/s^2", c.re_dsdtau, 6), render::number("residual", "", c.residual, 3)};
}

void print_json(const Tcrit& t) {
  const tds::CriticalResult& r = t.r;
  nlohmann::ordered_json j;
  j["tau_crit"] = r.tau_crit ? nlohmann::json(*r.tau_crit) : nlohmann::json(nullptr);
  j["omega"] = r.tau_crit ? nlohmann::json(r.omega) : nlohmann::json(nullptr);
  j["crossings"] = nlohmann::json::array();
  for (const auto& c : r.crossings) j["crossings"].push_back(render::to_json(crossing_fields(c)));
  j["stable_at_zero"] = r.stable_at_zero;
  j["max_tau"] = t.opt.max_tau;
  j["crossings_truncated"] = r.truncated;
  j["max_crossings"] = t.opt.max_crossings;
  j["method"] = r.method;
  if (t.spec.is_paper) j["paper_tau_crit"] = kPaperTcrit;
  if (t.sampled)
    j["sampled_loop"] = {{"max_stable_delay_samples", t.sampled->max_stable_delay_samples},
                         {"tau_crit", t.sampled->tau_crit},
                         {"limited", t.sampled->limited}};
  else
    j["sampled_loop"] = nullptr;
  std::cout << j.dump(2) << "\n";
}

void print_csv(const Tcrit& t) {
  std::vector<render::Fields> records;
  for (const auto& c : t.r.crossings) records.push_back(crossing_fields(c));
  render::print_csv(std::cout, records);
}

/// The table's head: what was analysed, t_crit (beside the paper's), the sampled loop.
void print_summary(const Tcrit& t) {
  const tds::DdeSpec& spec = t.spec;
  const tds::CriticalResult& r = t.r;
  std::cout << fmt::format("Critical delay of {}\n",
                           spec.from_loop ? fmt::format("the loop without predictor (eq. 14) of {}{}", spec.source,
                                                        spec.is_paper ? ", DDE (16)" : "")
                                          : fmt::format("[dde] of {} ({} delay{})", spec.source, spec.dde.delays.size(),
                                                        spec.dde.delays.size() == 1 ? "" : "s"));
  std::cout << fmt::format("method: {}\n", r.method);
  std::cout << fmt::format("stable at tau = 0: {} (rightmost real part {})\n", r.stable_at_zero ? "yes" : "no",
                           num(r.rightmost_at_zero, 6));
  if (r.tau_crit)
    std::cout << fmt::format("t_crit = {} s at omega = {} rad/s\n", num(*r.tau_crit, 6), num(r.omega, 6));
  else
    std::cout << fmt::format("t_crit > {} s (no destabilizing crossing up to --max-tau)\n", num(t.opt.max_tau));
  if (spec.is_paper)
    std::cout << fmt::format("paper (Galerkin, Fig. 9): {} s   (exact crossing above; see docs/analysis.md)\n",
                             num(kPaperTcrit));
  if (!t.sampled_note.empty()) std::cout << "sampled loop as implemented: " << t.sampled_note << "\n";
  if (!t.sampled) return;
  if (t.sampled->max_stable_delay_samples < 0)
    std::cout << "sampled loop as implemented (ZOH G(z), PI of eq. (3)): unstable even without delay\n";
  else
    std::cout << fmt::format(
        "sampled loop as implemented (ZOH G(z), PI of eq. (3)): stable up to {}{} samples of round-trip delay,\n"
        "  tau_crit = {} s (a different loop from DDE (16): see docs/paper-errata.md)\n",
        t.sampled->limited ? ">= " : "", t.sampled->max_stable_delay_samples, num(t.sampled->tau_crit, 6));
}

void print_table(const Tcrit& t) {
  print_summary(t);
  std::cout << fmt::format("\ncrossings for tau in [0, {}] s:\n", num(t.opt.max_tau));
  render::Table tab({"tau [s]", "omega [rad/s]", "direction", "Re ds/dtau", "residual"});
  for (const auto& c : t.r.crossings)
    tab.add({num(c.tau, 10), num(c.omega, 10), c.destabilizing ? "destabilizing" : "stabilizing", num(c.re_dsdtau, 4),
             num(c.residual, 2)});
  tab.print(std::cout);
  if (t.r.truncated)
    std::cout << fmt::format("(the first {} crossings only: the bound on the crossings listed; t_crit is the first)\n",
                             t.opt.max_crossings);
}

/// --require-tcrit: exit 3 when t_crit is below it; an error when the search did not reach it.
int check_requirement(const Tcrit& t, double require) {
  if (!t.r.tau_crit && t.opt.max_tau < require)
    throw InputError(
        fmt::format("--require-tcrit {} is beyond --max-tau {}: raise --max-tau to check it", require, t.opt.max_tau));
  if (t.r.tau_crit && *t.r.tau_crit < require) {
    std::cerr << fmt::format("requirement not met: t_crit = {} s < --require-tcrit {} s\n", num(*t.r.tau_crit, 6),
                             num(require));
    return static_cast<int>(ExitCode::requirement_not_met);
  }
  return 0;
}

}  // namespace

int cmd_analyze_tcrit(const Args& args) {
  const std::optional<Request> q = parse_request(args);
  if (!q) return 0;
  const Tcrit t = compute(*q);
  if (q->format == Format::json)
    print_json(t);
  else if (q->format == Format::csv)
    print_csv(t);
  else
    print_table(t);
  if (t.r.truncated && q->format != Format::table)
    std::cerr << fmt::format("note: the first {} crossings only (the bound on the crossings listed)\n",
                             t.opt.max_crossings);
  return q->s.require_tcrit ? check_requirement(t, *q->s.require_tcrit) : 0;
}

}  // namespace wncs::cli
