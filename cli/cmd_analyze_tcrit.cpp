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
namespace cmd_analyze_tcrit_impl {  // this file's own names: the CLI's sources are compiled in batches (WNCS_UNITY)
namespace {

using render::num;

/// The paper's own figure for DDE (16): its Galerkin estimate read from Fig. 9 (section 5).
constexpr double kPaperTcrit = 0.369;
/// The bound on the work a user can ask for: 1e6 delays printed 932k lines. (--max-tau's own
/// bound, (0, 1e6] s, is its row in tds::tcrit_option_table.)
constexpr int kMaxCrossingsListed = 1000;

constexpr const char* kDescription =
    "The critical delay t_crit (delay margin) of the loop without predictor: the smallest delay at\n"
    "which a characteristic root reaches the imaginary axis, and every crossing up to --max-tau with\n"
    "its direction. The continuous loop is the controller the boards run: the PI of eq. (3) adds\n"
    "Ki e(i) every period T, so Gc(s) = Kp + (Ki/T)/s (--model as-built, the default and what\n"
    "--require-tcrit gates). --model dde16-as-printed reads Ki per second, Kp + Ki/s, as the paper's\n"
    "DDE (16) does (a reproduction). One delay: exact crossing conditions; s = i omega is a root at\n"
    "delay tau iff i omega is an eigenvalue of A0 + A1 e^{-i theta} with omega tau = theta + 2 pi k (for\n"
    "P(s) + Q(s) e^{-s tau}: |P(i omega)| = |Q(i omega)|); the direction is the sign of Re ds/dtau.\n"
    "Several delays ([dde] with more delays): all delays scaled together, sweep of the rightmost real\n"
    "part plus bisection. Default --max-tau: 10 time scales of the loop (1/|slowest non-zero pole| at\n"
    "zero delay), with one delay widened until the first crossing (at most 1e6 s); the window is printed.\n"
    "For the paper's system the output shows DDE (16) as printed beside the paper's Galerkin estimate\n"
    "(0.369 s, Fig. 9) and the loop as built.\n\n"
    "Also reported: the critical delay of the sampled loop (JSON key sampled_loop): G(z) by ZOH at T,\n"
    "the PI of eq. (3) summing errors per sample, and a round-trip delay of d whole samples; the\n"
    "largest d for which every closed-loop pole is inside the unit circle, and tau_crit = d T\n"
    "(docs/analysis.md, continuous and sampled).";

constexpr const char* kExamples =
    "  wncs analyze tcrit\n"
    "  wncs analyze tcrit --format json\n"
    "  wncs analyze tcrit --config examples/dde-3state.toml --max-tau 5\n"
    "  wncs analyze tcrit --model dde16-as-printed   # the paper's DDE (16) as printed\n"
    "  wncs analyze tcrit --require-tcrit 0.15 && echo 'delay margin ok'   # exit 3 if not\n";

/// What the command line asks for (tds::tcrit_option_table), with the system file and the output format.
struct Request {
  tds::TcritSettings s;
  Config cfg;
  Format format = Format::table;
};

std::optional<Request> parse_request(const Args& args) {
  po::options_description desc("Options");
  add_flags(desc, tds::tcrit_option_table(), "max-tau", "model");
  auto parsed = parse(args, desc, "[--max-tau T] [--require-tcrit X] [--model M] [--format table|json|csv]",
                      kDescription, kExamples);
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
  std::optional<tds::AutoWindow> window;  ///< the window from the system (no --max-tau)
  /// The paper's system only: the same loop under the other PI model (DDE (16) as printed, or as built).
  std::optional<tds::CriticalResult> other;
  std::optional<loop::SampledLoopMargin> sampled;
  std::string sampled_note;  ///< why `sampled` was not computed ("" when it was, or not asked)
};

PiModel other_model(PiModel m) { return m == PiModel::as_built ? PiModel::dde16_as_printed : PiModel::as_built; }

Tcrit compute(const Request& q) {
  Tcrit t;
  t.spec = tds::dde_from_config(q.cfg, 0.2, q.s.model);
  t.opt.max_crossings = kMaxCrossingsListed;
  t.opt.offset = t.spec.from_loop ? t.spec.dead_time : 0.0;
  if (q.s.max_tau) {
    t.opt.max_tau = *q.s.max_tau;
    t.r = tds::critical_delay(t.spec.dde, t.opt);
  } else {
    t.window.emplace();
    t.r = tds::critical_delay_auto(t.spec.dde, t.opt, *t.window);
    t.opt.max_tau = t.window->max_tau;
  }
  if (t.spec.is_paper)  // the paper's three numbers side by side: DDE (16) as printed, as built, sampled
    t.other = tds::critical_delay(tds::dde_from_config(q.cfg, 0.2, other_model(q.s.model)).dde, t.opt);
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
  if (t.window)
    j["window"] = {{"from", "system"},
                   {"time_scale", t.window->time_scale},
                   {"to_first_crossing", t.window->to_first_crossing},
                   {"capped", t.window->capped}};
  else
    j["window"] = {{"from", "--max-tau"}};
  if (t.spec.from_loop) {
    j["model"] = pi_model_name(t.spec.model);
    j["ki_per_second"] = t.spec.ki_c;
  }
  j["crossings_truncated"] = r.truncated;
  j["max_crossings"] = t.opt.max_crossings;
  j["method"] = r.method;
  if (t.spec.is_paper) {
    j["paper_tau_crit"] = kPaperTcrit;
    const tds::CriticalResult& o = *t.other;
    j[t.spec.model == PiModel::as_built ? "dde16_as_printed_tau_crit" : "as_built_tau_crit"] =
        o.tau_crit ? nlohmann::json(*o.tau_crit) : nlohmann::json(nullptr);
  }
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

/// "Kp + ki_c/s" of the loop's model, and the model's words.
std::string model_text(const tds::DdeSpec& spec) {
  return spec.model == PiModel::as_built
             ? fmt::format("PI as built, Kp + (Ki/T)/s = {} + {}/s", num(spec.kp, 6), num(spec.ki_c, 6))
             : fmt::format("PI as DDE (16) prints it, Kp + Ki/s = {} + {}/s (Ki read per second)", num(spec.kp, 6),
                           num(spec.ki_c, 6));
}

/// The line of a t_crit (or its absence over the window).
std::string tcrit_text(const tds::CriticalResult& r, const Tcrit& t) {
  if (r.tau_crit) return fmt::format("t_crit = {} s at omega = {} rad/s", num(*r.tau_crit, 6), num(r.omega, 6));
  if (t.window && !t.window->capped && t.spec.single_delay() && r.omegas.empty())
    return "t_crit: none (no crossing frequency: stable for every delay)";
  return fmt::format("t_crit > {} s (no destabilizing crossing up to {})", num(t.opt.max_tau),
                     t.window ? "the window" : "--max-tau");
}

/// The search window in words.
std::string window_text(const Tcrit& t) {
  if (!t.window) return fmt::format("[0, {}] s (--max-tau)", num(t.opt.max_tau));
  const tds::AutoWindow& w = *t.window;
  std::string why = fmt::format("{} x the loop's time scale {} s", num(tds::kAutoWindowScales), num(w.time_scale, 4));
  if (w.to_first_crossing) why = "widened to the first crossing of every crossing frequency";
  if (w.capped) why += fmt::format(", cut at the bound {} s", num(tds::kMaxAutoTau));
  return fmt::format("[0, {}] s ({}; --max-tau to change)", num(t.opt.max_tau, 6), why);
}

/// The table's head: what was analysed, t_crit (beside the paper's), the sampled loop.
void print_summary(const Tcrit& t) {
  const tds::DdeSpec& spec = t.spec;
  const tds::CriticalResult& r = t.r;
  if (spec.from_loop)
    std::cout << fmt::format("Critical delay of the loop without predictor{} of {}\n", spec.is_paper ? " (eq. 14)" : "",
                             spec.source)
              << fmt::format("continuous loop: {}\n", model_text(spec));
  else
    std::cout << fmt::format("Critical delay of [dde] of {} ({} delay{})\n", spec.source, spec.dde.delays.size(),
                             spec.dde.delays.size() == 1 ? "" : "s");
  std::cout << fmt::format("method: {}\n", r.method);
  std::cout << fmt::format("stable at tau = 0: {} (rightmost real part {})\n", r.stable_at_zero ? "yes" : "no",
                           num(r.rightmost_at_zero, 6));
  std::cout << tcrit_text(r, t) << "\n";
  if (spec.is_paper) {
    const bool built = spec.model == PiModel::as_built;
    const std::string other = tcrit_text(*t.other, t);
    std::cout << fmt::format("{}: {}\n",
                             built ? "DDE (16) as printed (Ki per second)" : "continuous loop as built (Ki/T)", other);
    std::cout << fmt::format("paper (Galerkin, Fig. 9, DDE (16) as printed): {} s   (see docs/analysis.md)\n",
                             num(kPaperTcrit));
  }
  if (!t.sampled_note.empty()) std::cout << "sampled loop as implemented: " << t.sampled_note << "\n";
  if (!t.sampled) return;
  if (t.sampled->max_stable_delay_samples < 0)
    std::cout << "sampled loop as implemented (ZOH G(z), PI of eq. (3)): unstable even without delay\n";
  else
    std::cout << fmt::format(
        "sampled loop as implemented (ZOH G(z), PI of eq. (3)): stable up to {}{} samples of round-trip delay,\n"
        "  tau_crit = {} s (whole samples: docs/analysis.md, continuous and sampled)\n",
        t.sampled->limited ? ">= " : "", t.sampled->max_stable_delay_samples, num(t.sampled->tau_crit, 6));
}

void print_table(const Tcrit& t) {
  print_summary(t);
  std::cout << fmt::format("\ncrossings for tau in {}:\n", window_text(t));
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
  const bool every_delay = t.window && !t.window->capped && t.spec.single_delay() && t.r.omegas.empty();
  if (!t.r.tau_crit && !every_delay && t.opt.max_tau < require)
    throw InputError(fmt::format("--require-tcrit {} is beyond the window searched ({} s): raise --max-tau to check it",
                                 require, t.opt.max_tau));
  if (t.r.tau_crit && *t.r.tau_crit < require) {
    std::cerr << fmt::format("requirement not met: t_crit = {} s < --require-tcrit {} s\n", num(*t.r.tau_crit, 6),
                             num(require));
    return static_cast<int>(ExitCode::requirement_not_met);
  }
  return 0;
}

}  // namespace
}  // namespace cmd_analyze_tcrit_impl

int cmd_analyze_tcrit(const Args& args) {
  using namespace cmd_analyze_tcrit_impl;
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
