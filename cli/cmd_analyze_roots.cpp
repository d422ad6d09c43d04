// wncs analyze roots: rightmost characteristic roots of the delayed loop (paper section 5, DDE (16), Fig. 9),
// at one delay or over a delay grid. Parses its options and calls wncs::tds::rightmost_roots or sweep_roots.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "options.hpp"
#include "progress.hpp"
#include "render/fields.hpp"
#include "render/plot.hpp"
#include "render/table.hpp"
#include "wncs/core/text.hpp"
#include "wncs/tds/crossing.hpp"
#include "wncs/tds/options.hpp"
#include "wncs/tds/roots.hpp"

namespace wncs::cli {
namespace cmd_analyze_roots_impl {  // this file's own names: the CLI's sources are compiled in batches (WNCS_UNITY)
namespace {

using render::num;

/// |Re s| <= kAxisTol (1 + |s|) counts as on the imaginary axis (one of the three verdicts: stable, marginal,
/// unstable).
constexpr double kAxisTol = 1e-9;

std::string describe(const tds::DdeSpec& spec) {
  if (!spec.from_loop)
    return fmt::format("[dde] of {}: n = {}, {} delay(s)", spec.source, spec.dde.dim(), spec.dde.delays.size());
  const std::string model =
      spec.model == PiModel::as_built
          ? fmt::format("PI as built, Kp + (Ki/T)/s = {} + {}/s", num(spec.kp, 6), num(spec.ki_c, 6))
          : fmt::format("{}PI as printed, Kp + Ki/s = {} + {}/s", spec.is_paper ? "DDE (16), " : "", num(spec.kp, 6),
                        num(spec.ki_c, 6));
  return fmt::format("loop without predictor{} of {} ({})", spec.is_paper ? " (eq. 14)" : "", spec.source, model);
}

/// What the command line asks for: the settings (tds::roots_option_table), the DDE of the system file, the
/// output format.
struct Request {
  tds::RootsSettings s;
  tds::DdeSpec spec;
  Format format = Format::table;
};

/// The roots at one delay with the evidence the outputs show.
struct OneDelay {
  double tau = 0;
  tds::RootsResult r;
  tds::Stability st;
  int found = 0;               ///< roots found, with multiplicity
  std::string exhausted_note;  ///< why fewer than --count exist ("" when not)
};

OneDelay roots_at(const tds::Dde& d, double tau, const tds::RootsOptions& opt) {
  OneDelay o{tau, tds::rightmost_roots(d, opt), {}, 0, {}};
  const tds::RootsResult& r = o.r;
  // Exit 0 means the requested roots are all there: otherwise one line with the reason, exit 1.
  if (!r.converged || r.roots.empty())
    throw InputError(fmt::format("analyze roots at tau = {} s: {}", num(tau, 10),
                                 r.message.empty() ? "no root passed Newton refinement" : r.message));
  o.st = tds::classify(r.roots, kAxisTol, tds::root_unit(d));
  for (const auto& x : r.roots) o.found += x.multiplicity;
  if (r.exhausted)
    o.exhausted_note = fmt::format(
        "the system has only {} root{} (with multiplicity) right of Re s = {}: every other "
        "eigenvalue of the order-{} discretisation failed Newton refinement",
        o.found, o.found == 1 ? "" : "s", num(r.roots.back().s.real(), 6), r.order);
  return o;
}

/// One root as the JSON's roots[] object and the CSV's row (the CSV's rows also carry the delay).
render::Fields root_fields(double tau, const tds::Root& x) {
  return {render::text_only("tau", num(tau, 10)), render::number("re", "1/s", x.s.real(), 15),
          render::number("im", "rad/s", x.s.imag(), 15),
          render::Field{"multiplicity", "", x.multiplicity, std::to_string(x.multiplicity)},
          render::number("residual", "", x.residual, 3)};
}

void print_one_json(const OneDelay& o, const tds::RootsOptions& opt) {
  const tds::RootsResult& r = o.r;
  nlohmann::ordered_json j;
  j["tau"] = o.tau;
  j["roots"] = nlohmann::json::array();
  for (const auto& x : r.roots) j["roots"].push_back(render::to_json(root_fields(o.tau, x)));
  j["order"] = r.order;
  j["N"] = r.order;
  j["path"] = tds::path_name(r.path);
  j["method"] = tds::path_name(r.path);
  j["converged"] = r.converged;
  j["count"] = opt.count;
  j["found"] = o.found;
  j["exhausted"] = r.exhausted;
  j["verdict"] = tds::verdict_name(o.st.verdict);
  j["axis_tolerance"] = o.st.tolerance;
  j["axis_tolerance_unit"] = o.st.unit;
  std::cout << j.dump(2) << "\n";
}

void print_one_csv(const OneDelay& o) {
  std::vector<render::Fields> records;
  for (const auto& x : o.r.roots) records.push_back(root_fields(o.tau, x));
  render::print_csv(std::cout, records);
}

void print_one_table(const OneDelay& o, const tds::DdeSpec& spec) {
  const tds::RootsResult& r = o.r;
  const tds::Stability& st = o.st;
  std::cout << fmt::format("Rightmost roots, {}\n", describe(spec));
  std::cout << fmt::format(
      "delay tau = {} s{}; collocation order N = {} ({}), converged\n\n", num(o.tau, 10),
      spec.from_loop && spec.dead_time > 0 ? fmt::format(" (+ dead time {} s)", num(spec.dead_time)) : "", r.order,
      tds::path_name(r.path));
  render::Table t({"#", "re [1/s]", "im [rad/s]", "mult.", "residual"});
  int k = 1;
  for (const auto& x : r.roots)
    t.add({std::to_string(k++), num(x.s.real(), 12), num(x.s.imag(), 12), std::to_string(x.multiplicity),
           num(x.residual, 2)});
  t.print(std::cout);
  if (!o.exhausted_note.empty()) std::cout << "\nnote: " << o.exhausted_note << "\n";
  std::cout << fmt::format(
      "\n{} at tau = {} s: rightmost real part {} ({}; on the axis means |Re s| <= {} ({} + |s|))\n",
      st.verdict == tds::Verdict::unstable ? "UNSTABLE" : tds::verdict_name(st.verdict), num(o.tau, 10),
      num(st.rightmost, 6), st.reason, num(st.tolerance), num(st.unit));
}

/// The spectrum: refined roots and the collocation eigenvalues they were refined from.
void plot_spectrum(const OneDelay& o, const tds::Dde& d, const std::string& file) {
  const tds::RootsResult& r = o.r;
  render::Panel panel;
  panel.title = fmt::format("Rightmost characteristic roots at tau = {} s", num(o.tau));
  panel.xlabel = "Re s [1/s]";
  panel.ylabel = "Im s [rad/s]";
  render::Series ev{fmt::format("collocation eigenvalues (N = {})", r.order), {}, {}, "points", 1};
  double lo = 0;
  for (const auto& x : r.roots) lo = std::min(lo, x.s.real());
  for (const auto& e : tds::collocation_eigenvalues(d, std::max(r.order, 2)))
    if (e.real() >= 1.5 * lo - 1.0) {
      ev.x.push_back(e.real());
      ev.y.push_back(e.imag());
    }
  render::Series rs{"refined roots", {}, {}, "points", 2};
  for (const auto& x : r.roots) {
    rs.x.push_back(x.s.real());
    rs.y.push_back(x.s.imag());
  }
  panel.series = {ev, rs};
  panel.vlines.push_back({0.0, "Re s = 0"});
  // Keep the imaginary axis inside the frame, with a margin on both sides of the points.
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0;
  for (const auto& sr : panel.series)
    for (std::size_t i = 0; i < sr.x.size(); ++i)
      xlo = std::min(xlo, sr.x[i]), xhi = std::max(xhi, sr.x[i]), ylo = std::min(ylo, sr.y[i]),
      yhi = std::max(yhi, sr.y[i]);
  const double wx = std::max(xhi - xlo, 1e-3), wy = std::max(yhi - ylo, 1e-3);
  panel.xmin = xlo - 0.05 * wx;
  panel.xmax = xhi + 0.1 * wx;
  panel.ymin = ylo - 0.05 * wy;
  panel.ymax = yhi + 0.05 * wy;
  render::plot({panel}, file);
}

int one_delay(const Request& q, const tds::Dde& d, double tau) {
  const OneDelay o = roots_at(d, tau, q.s.roots);
  if (q.format == Format::json)
    print_one_json(o, q.s.roots);
  else if (q.format == Format::csv)
    print_one_csv(o);
  else
    print_one_table(o, q.spec);
  if (q.s.plot) plot_spectrum(o, d, *q.s.plot);
  return 0;
}

void print_sweep_json(const tds::SweepResult& r, const tds::RootsOptions& ropt) {
  nlohmann::ordered_json j;
  j["taus"] = nlohmann::json::array();
  j["roots"] = nlohmann::json::array();
  for (const auto& pt : r.points) {
    j["taus"].push_back(pt.tau);
    auto row = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < pt.roots.size(); ++k)
      row.push_back({{"re", pt.roots[k].s.real()}, {"im", pt.roots[k].s.imag()}, {"branch", pt.branch[k]}});
    j["roots"].push_back(row);
  }
  j["order"] = r.order;
  j["count"] = ropt.count;
  std::cout << j.dump() << "\n";
}

void print_sweep_csv(const tds::SweepResult& r) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& pt : r.points)
    for (std::size_t k = 0; k < pt.roots.size(); ++k)
      rows.push_back({num(pt.tau, 10), std::to_string(k + 1), std::to_string(pt.branch[k]),
                      num(pt.roots[k].s.real(), 15), num(pt.roots[k].s.imag(), 15), num(pt.roots[k].residual, 3)});
  render::print_csv(std::cout, {"tau", "rank", "branch", "re", "im", "residual"}, rows);
}

void print_sweep_table(const tds::SweepResult& r, const tds::DdeSpec& spec) {
  std::size_t width = 0;
  for (const auto& pt : r.points) width = std::max(width, pt.roots.size());
  std::cout << fmt::format("Rightmost roots over {} delays, {}; collocation order N = {}\n\n", r.points.size(),
                           describe(spec), r.order);
  std::vector<std::string> head{"tau"};
  for (std::size_t k = 1; k <= width; ++k) head.push_back(fmt::format("root {}", k));
  render::Table t(head);
  for (const auto& pt : r.points) {
    std::vector<std::string> row{num(pt.tau, 8)};
    for (std::size_t k = 0; k < width; ++k)
      row.push_back(k < pt.roots.size()
                        ? fmt::format("{}{}{}i", num(pt.roots[k].s.real(), 7), pt.roots[k].s.imag() < 0 ? "-" : "+",
                                      num(std::abs(pt.roots[k].s.imag()), 7))
                        : "");
    t.add(row);
  }
  t.print(std::cout);
}

/// Fig. 9's lines: the real parts of the kRanks rightmost roots at each delay, by rank (rank k = the k-th
/// largest real part in the upper half plane; a conjugate pair counts once). Ranked real parts are continuous
/// in tau, so no line appears or vanishes when two roots swap places (branch numbers would).
std::vector<render::Series> rank_series(const tds::SweepResult& pr, const std::vector<double>& taus, int ranks_n) {
  std::vector<render::Series> ranks(static_cast<std::size_t>(ranks_n));
  for (std::size_t i = 0; i < pr.points.size(); ++i) {
    std::vector<double> re;
    for (const auto& x : pr.points[i].roots)
      if (x.s.imag() >= 0)
        for (int m = 0; m < x.multiplicity; ++m) re.push_back(x.s.real());
    std::sort(re.begin(), re.end(), std::greater<>());
    for (int k = 0; k < ranks_n && k < static_cast<int>(re.size()); ++k) {
      ranks[static_cast<std::size_t>(k)].x.push_back(taus[i]);
      ranks[static_cast<std::size_t>(k)].y.push_back(re[static_cast<std::size_t>(k)]);
    }
  }
  std::vector<render::Series> out;
  for (int k = 0; k < ranks_n; ++k) {
    auto& sr = ranks[static_cast<std::size_t>(k)];
    sr.title = k == 0 ? "rank 1 (rightmost root)" : fmt::format("rank {}", k + 1);
    sr.style = "lines";
    if (!sr.x.empty()) out.push_back(sr);
  }
  return out;
}

/// Fig. 9: the ranked real parts vs delay, t_crit marked. The plot has its own sweep with enough roots for
/// 4 ranks, whatever --count is.
void plot_fig9(const Request& q, const std::vector<double>& taus, const std::vector<double>& loop_taus,
               tds::SweepOptions popt) {
  constexpr int kRanks = 4;
  const tds::DdeSpec& spec = q.spec;
  popt.roots.count = std::max(q.s.roots.count, 2 * kRanks);
  popt.progress = nullptr;
  const tds::SweepResult pr = tds::sweep_roots(spec.at(0.0), loop_taus, popt);
  render::Panel panel;
  panel.title = "Real parts of the 4 rightmost characteristic roots, by rank (Fig. 9)";
  panel.xlabel = spec.from_loop ? "network delay t_d [s]" : "delay tau [s]";
  panel.ylabel = "Re s [1/s]";
  panel.series = rank_series(pr, taus, kRanks);
  panel.hlines.push_back({0.0, ""});
  // Far-left roots (small delays) would flatten the picture: the range is set by the rightmost rank, where
  // the crossing is, with the other ranks shown down to 3 times its depth (at most -20 1/s, as in Fig. 9).
  double lo1 = 0, hi = 0;
  for (double y : panel.series.empty() ? std::vector<double>{} : panel.series.front().y) lo1 = std::min(lo1, y);
  for (const auto& sr : panel.series)
    for (double y : sr.y) hi = std::max(hi, y);
  panel.ymin = std::max(3.0 * lo1 - 0.5, -20.0);
  panel.ymax = hi + 0.08 * (hi - *panel.ymin) + 0.1;
  if (spec.single_delay()) {
    tds::CriticalOptions co;
    co.max_tau = std::max(taus.back(), 1e-9);
    co.offset = spec.from_loop ? spec.dead_time : 0.0;
    const tds::CriticalResult c = tds::critical_delay(spec.dde, co);
    if (c.tau_crit) panel.vlines.push_back({*c.tau_crit, fmt::format("t_{{crit}} = {} s", num(*c.tau_crit, 5))});
  }
  render::plot({panel}, *q.s.plot);
}

int sweep(const Request& q, const std::vector<double>& taus) {
  tds::SweepOptions opt;
  opt.roots = q.s.roots;
  opt.threads = q.s.threads;
  Progress progress(q.s.quiet);  // one line on a terminal once the sweep runs over 1 s
  if (progress.enabled())
    opt.progress = [&progress](std::size_t done, std::size_t total) {
      progress.update(fmt::format("analyze roots: {}/{} delays", done, total));
    };
  const double offset = q.spec.from_loop ? q.spec.dead_time : 0.0;  // loop delay = network delay + dead time
  std::vector<double> loop_taus = taus;
  for (double& t : loop_taus) t += offset;
  tds::SweepResult r = tds::sweep_roots(q.spec.at(0.0), loop_taus, opt);
  progress.done();
  for (std::size_t i = 0; i < r.points.size(); ++i) r.points[i].tau = taus[i];  // report the delays as given
  if (!r.converged) std::cerr << "warning: some delays have fewer than the requested roots\n";
  if (q.format == Format::json)
    print_sweep_json(r, q.s.roots);
  else if (q.format == Format::csv)
    print_sweep_csv(r);
  else
    print_sweep_table(r, q.spec);
  if (q.s.plot) plot_fig9(q, taus, loop_taus, opt);
  return 0;
}

std::optional<Request> parse_request(const Args& args) {
  po::options_description desc("Options");
  add_flags(desc, tds::roots_option_table(), "tau", "model");
  auto parsed =
      parse(args, desc,
            "[--tau T | --sweep START:STOP:STEP] [--count K] [--order N] [--method dense|sparse|auto] [--format "
            "table|json|csv] [--plot FILE] [--model as-built|dde16-as-printed]",
            "The rightmost characteristic roots of the loop without predictor (paper eq. 14), i.e. of the DDE built\n"
            "from the plant and the PI gains: s den(s) + (Kp s + ki_c) num(s) e^{-s tau} = 0, or of the [dde] table\n"
            "x' = A0 x + sum_k A_k x(t - tau_k) of the system file. ki_c = Ki/T by default (--model as-built: the PI\n"
            "of eq. (3) adds Ki e(i) every period, the controller the boards run); --model dde16-as-printed reads Ki\n"
            "per second (ki_c = Ki), as eq. (15) and DDE (16) print it for the paper's system (a reproduction).\n"
            "Method: Chebyshev collocation of the DDE's infinitesimal generator (order N, matrix n (N+1)); the\n"
            "rightmost eigenvalues are refined by Newton on det(s I - A0 - sum A_k e^{-s tau_k}) = 0 and kept only\n"
            "with a residual (normwise backward error, evaluated in logs so it cannot overflow into a pass) <= 1e-9;\n"
            "multiple roots are found with their multiplicity (argument principle) and counted toward --count;\n"
            "N is raised until two orders agree to 1e-10. Fewer verified roots than requested exit 1 with the\n"
            "reason, unless the system has no more (then a note says so). Verdict: stable, marginally stable\n"
            "(simple roots on the axis, none right of it) or unstable, with the tolerance printed.\n"
            "--method auto: dense (Eigen) for n (N+1) <= 600, sparse above (shift-invert Arnoldi whose solves\n"
            "need one LU of an n x n matrix per shift, from the structure of the collocation).\n"
            "Roots are sorted by real part, conjugates both listed. A sweep keeps each root's identity (\"branch\") "
            "from one delay to the next.\n"
            "With a plant dead time, --tau is the network delay and the loop delay is tau + dead time.\n"
            "Defaults: --count 4, --order 0 (automatic), --threads 2, tau 0.2 s for the loop.",
            "  wncs analyze roots --tau 0.3\n"
            "  wncs analyze roots --sweep 0.001:1:0.001 --format json > fig9.json\n"
            "  wncs analyze roots --sweep 0:1:0.01 --plot fig9.svg\n"
            "  wncs analyze roots --config examples/dde-3state.toml --format csv\n");
  if (!parsed) return std::nullopt;
  const auto& vm = parsed->vm;
  if (vm.count("tau") && vm.count("sweep")) throw UsageError("give either --tau or --sweep, not both");
  Request q;
  q.format = parsed->format;
  apply_flags(vm, tds::roots_option_table(), q.s);
  q.spec = tds::dde_from_config(load_config(*parsed), 0.2, q.s.model);
  return q;
}

}  // namespace
}  // namespace cmd_analyze_roots_impl

int cmd_analyze_roots(const Args& args) {
  using namespace cmd_analyze_roots_impl;
  const std::optional<Request> q = parse_request(args);
  if (!q) return 0;
  if (q->s.sweep) return sweep(*q, *q->s.sweep);
  if (q->s.tau) return one_delay(*q, q->spec.at(*q->s.tau), *q->s.tau);
  const tds::DdeSpec& spec = q->spec;
  const double tau = spec.from_loop ? spec.dde.max_delay() - spec.dead_time : spec.dde.max_delay();
  return one_delay(*q, spec.dde, tau);
}

}  // namespace wncs::cli
