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
#include "progress.hpp"
#include "render/plot.hpp"
#include "render/table.hpp"
#include "wncs/core/text.hpp"
#include "wncs/tds/crossing.hpp"
#include "wncs/tds/roots.hpp"

namespace wncs::cli {
namespace {

using render::num;

/// |Re s| <= kAxisTol (1 + |s|) counts as on the imaginary axis (the three verdicts of issue 11).
constexpr double kAxisTol = 1e-9;

/// A delay from the command line: not a number -> usage error (2); NaN, inf or < 0 -> input error (1).
double parse_tau(const std::string& s, std::string_view what) {
  const double v = parse_duration(s, what);  // seconds or with a unit (300ms)
  if (v < 0) throw InputError(fmt::format("{} must be >= 0 s, got {:g} s", what, v));
  return v;
}

std::string describe(const tds::DdeSpec& spec) {
  if (!spec.from_loop)
    return fmt::format("[dde] of {}: n = {}, {} delay(s)", spec.source, spec.dde.dim(), spec.dde.delays.size());
  return fmt::format("loop without predictor (eq. 14) of {}{}", spec.source, spec.is_paper ? ": DDE (16)" : "");
}

int one_delay(const Parsed& p, const tds::DdeSpec& spec, const tds::Dde& d, double tau, const tds::RootsOptions& opt) {
  const tds::RootsResult r = tds::rightmost_roots(d, opt);
  // Exit 0 means the requested roots are all there (issue 11): otherwise one line with the reason, exit 1.
  if (!r.converged || r.roots.empty())
    throw InputError(fmt::format("analyze roots at tau = {} s: {}", num(tau, 10),
                                 r.message.empty() ? "no root passed Newton refinement" : r.message));
  const tds::Stability st = tds::classify(r.roots, kAxisTol, tds::root_unit(d));
  int found = 0;
  for (const auto& x : r.roots) found += x.multiplicity;
  const std::string exhausted_note =
      r.exhausted ? fmt::format(
                        "the system has only {} root{} (with multiplicity) right of Re s = {}: every other "
                        "eigenvalue of the order-{} discretisation failed Newton refinement",
                        found, found == 1 ? "" : "s", num(r.roots.back().s.real(), 6), r.order)
                  : std::string();
  if (p.format == Format::json) {
    nlohmann::ordered_json j;
    j["tau"] = tau;
    j["roots"] = nlohmann::json::array();
    for (const auto& x : r.roots)
      j["roots"].push_back(
          {{"re", x.s.real()}, {"im", x.s.imag()}, {"multiplicity", x.multiplicity}, {"residual", x.residual}});
    j["order"] = r.order;
    j["N"] = r.order;
    j["path"] = tds::path_name(r.path);
    j["method"] = tds::path_name(r.path);
    j["converged"] = r.converged;
    j["count"] = opt.count;
    j["found"] = found;
    j["exhausted"] = r.exhausted;
    j["verdict"] = tds::verdict_name(st.verdict);
    j["axis_tolerance"] = st.tolerance;
    j["axis_tolerance_unit"] = st.unit;
    std::cout << j.dump(2) << "\n";
  } else if (p.format == Format::csv) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& x : r.roots)
      rows.push_back(
          {num(tau, 10), num(x.s.real(), 15), num(x.s.imag(), 15), std::to_string(x.multiplicity), num(x.residual, 3)});
    render::print_csv(std::cout, {"tau", "re", "im", "multiplicity", "residual"}, rows);
  } else {
    std::cout << fmt::format("Rightmost roots, {}\n", describe(spec));
    std::cout << fmt::format(
        "delay tau = {} s{}; collocation order N = {} ({}), converged\n\n", num(tau, 10),
        spec.from_loop && spec.dead_time > 0 ? fmt::format(" (+ dead time {} s)", num(spec.dead_time)) : "", r.order,
        tds::path_name(r.path));
    render::Table t({"#", "re [1/s]", "im [rad/s]", "mult.", "residual"});
    int k = 1;
    for (const auto& x : r.roots)
      t.add({std::to_string(k++), num(x.s.real(), 12), num(x.s.imag(), 12), std::to_string(x.multiplicity),
             num(x.residual, 2)});
    t.print(std::cout);
    if (!exhausted_note.empty()) std::cout << "\nnote: " << exhausted_note << "\n";
    std::cout << fmt::format(
        "\n{} at tau = {} s: rightmost real part {} ({}; on the axis means |Re s| <= {} ({} + |s|))\n",
        st.verdict == tds::Verdict::unstable ? "UNSTABLE" : tds::verdict_name(st.verdict), num(tau, 10),
        num(st.rightmost, 6), st.reason, num(st.tolerance), num(st.unit));
  }
  if (p.vm.count("plot")) {
    // The spectrum: refined roots and the collocation eigenvalues they were refined from.
    render::Panel panel;
    panel.title = fmt::format("Rightmost characteristic roots at tau = {} s", num(tau));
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
    render::plot({panel}, p.vm["plot"].as<std::string>());
  }
  return 0;
}

int sweep(const Parsed& p, const tds::DdeSpec& spec, const std::vector<double>& taus, const tds::RootsOptions& ropt,
          int threads) {
  tds::SweepOptions opt;
  opt.roots = ropt;
  opt.threads = threads;
  Progress progress(p.vm.count("quiet") > 0);  // one line on a terminal once the sweep runs over 1 s
  if (progress.enabled())
    opt.progress = [&progress](std::size_t done, std::size_t total) {
      progress.update(fmt::format("analyze roots: {}/{} delays", done, total));
    };
  const double offset = spec.from_loop ? spec.dead_time : 0.0;  // loop delay = network delay + dead time
  std::vector<double> loop_taus = taus;
  for (double& t : loop_taus) t += offset;
  tds::SweepResult r = tds::sweep_roots(spec.at(0.0), loop_taus, opt);
  progress.done();
  for (std::size_t i = 0; i < r.points.size(); ++i) r.points[i].tau = taus[i];  // report the delays as given
  if (!r.converged) std::cerr << "warning: some delays have fewer than the requested roots\n";
  if (p.format == Format::json) {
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
  } else if (p.format == Format::csv) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& pt : r.points)
      for (std::size_t k = 0; k < pt.roots.size(); ++k)
        rows.push_back({num(pt.tau, 10), std::to_string(k + 1), std::to_string(pt.branch[k]),
                        num(pt.roots[k].s.real(), 15), num(pt.roots[k].s.imag(), 15), num(pt.roots[k].residual, 3)});
    render::print_csv(std::cout, {"tau", "rank", "branch", "re", "im", "residual"}, rows);
  } else {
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
  if (p.vm.count("plot")) {
    // Fig. 9: real parts of the 4 rightmost roots vs delay, labelled by rank at each delay (rank k = the k-th
    // largest real part in the upper half plane; a conjugate pair counts once). Ranked real parts are continuous
    // in tau, so no line appears or vanishes when two roots swap places (branch numbers would). The plot has
    // its own sweep with enough roots for 4 ranks, whatever --count is.
    constexpr int kRanks = 4;
    tds::SweepOptions popt = opt;
    popt.roots.count = std::max(ropt.count, 2 * kRanks);
    popt.progress = nullptr;
    const tds::SweepResult pr = tds::sweep_roots(spec.at(0.0), loop_taus, popt);
    render::Panel panel;
    panel.title = "Real parts of the 4 rightmost characteristic roots, by rank (Fig. 9)";
    panel.xlabel = spec.from_loop ? "network delay t_d [s]" : "delay tau [s]";
    panel.ylabel = "Re s [1/s]";
    std::vector<render::Series> ranks(kRanks);
    for (std::size_t i = 0; i < pr.points.size(); ++i) {
      std::vector<double> re;
      for (const auto& x : pr.points[i].roots)
        if (x.s.imag() >= 0)
          for (int m = 0; m < x.multiplicity; ++m) re.push_back(x.s.real());
      std::sort(re.begin(), re.end(), std::greater<>());
      for (int k = 0; k < kRanks && k < static_cast<int>(re.size()); ++k) {
        ranks[static_cast<std::size_t>(k)].x.push_back(taus[i]);
        ranks[static_cast<std::size_t>(k)].y.push_back(re[static_cast<std::size_t>(k)]);
      }
    }
    for (int k = 0; k < kRanks; ++k) {
      auto& sr = ranks[static_cast<std::size_t>(k)];
      sr.title = k == 0 ? "rank 1 (rightmost root)" : fmt::format("rank {}", k + 1);
      sr.style = "lines";
      if (!sr.x.empty()) panel.series.push_back(sr);
    }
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
    render::plot({panel}, p.vm["plot"].as<std::string>());
  }
  return 0;
}

}  // namespace

int cmd_analyze_roots(const Args& args) {
  po::options_description desc("Options");
  desc.add_options()("tau,t", po::value<std::string>()->value_name("T"),
                     "one delay [s], >= 0 (default: [dde] delays, else 0.2 s of network delay)")(
      "sweep", po::value<std::string>()->value_name("START:STOP:STEP"), "a grid of delays [s] (Fig. 9)")(
      "count,k", po::value<int>()->default_value(4)->value_name("K"),
      "rightmost roots wanted, >= 1 (a cut conjugate pair is completed)")(
      "order,N", po::value<int>()->default_value(0)->value_name("N"),
      "collocation order N >= 2; 0 = raise N until the roots agree")(
      "threads", po::value<int>()->default_value(2)->value_name("N"), "worker threads of a sweep, 1..64")(
      "quiet,q", "no progress line on stderr for a sweep (shown only on a terminal, after 1 s)")(
      "method", po::value<std::string>()->default_value("auto")->value_name("M"),
      "eigenvalue solver: dense (all eigenvalues), sparse (structured shift-invert Arnoldi) or auto")(
      "plot", po::value<std::string>()->value_name("FILE"),
      "draw the spectrum (one delay) or Fig. 9 (sweep, t_crit marked) to FILE.svg, FILE.png or FILE.pdf");
  auto parsed =
      parse(args, desc,
            "[--tau T | --sweep START:STOP:STEP] [--count K] [--order N] [--method dense|sparse|auto] [--format "
            "table|json|csv] [--plot FILE]",
            "The rightmost characteristic roots of the loop without predictor (paper eq. 14), i.e. of the DDE built\n"
            "from the plant and the PI gains: s den(s) + (Kp s + Ki) num(s) e^{-s tau} = 0 (eq. 15; DDE (16) for the\n"
            "paper's system), or of the [dde] table x' = A0 x + sum_k A_k x(t - tau_k) of the system file.\n"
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
  if (!parsed) return 0;
  const auto& vm = parsed->vm;
  if (vm.count("tau") && vm.count("sweep")) throw UsageError("give either --tau or --sweep, not both");
  tds::RootsOptions opt;
  opt.count = vm["count"].as<int>();
  opt.order = vm["order"].as<int>();
  if (opt.count < 1 || opt.count > 1000)
    throw UsageError(fmt::format("--count must be in [1, 1000], got {}", opt.count));
  if (opt.order != 0 && (opt.order < 2 || opt.order > 2000))
    throw UsageError(fmt::format("--order must be 0 (automatic) or in [2, 2000], got {}", opt.order));
  const std::string method = vm["method"].as<std::string>();
  if (method == "dense")
    opt.path = tds::Path::dense;
  else if (method == "sparse")
    opt.path = tds::Path::sparse;
  else if (method == "auto")
    opt.path = tds::Path::automatic;
  else
    throw UsageError(fmt::format("--method must be dense, sparse or auto, got '{}'", echo(method)));
  const int threads = vm["threads"].as<int>();
  if (threads < 1 || threads > 64) throw UsageError(fmt::format("--threads must be in [1, 64], got {}", threads));

  const Config cfg = load_config(*parsed);
  const tds::DdeSpec spec = tds::dde_from_config(cfg);
  if (vm.count("sweep")) {
    const std::vector<double> taus = parse_duration_range(vm["sweep"].as<std::string>(), "--sweep");
    if (taus.front() < 0) throw InputError(fmt::format("--sweep: delays must be >= 0, got START = {}", taus.front()));
    return sweep(*parsed, spec, taus, opt, threads);
  }
  if (vm.count("tau")) {
    const double tau = parse_tau(vm["tau"].as<std::string>(), "--tau");
    return one_delay(*parsed, spec, spec.at(tau), tau, opt);
  }
  const double tau = spec.from_loop ? spec.dde.max_delay() - spec.dead_time : spec.dde.max_delay();
  return one_delay(*parsed, spec, spec.dde, tau, opt);
}

}  // namespace wncs::cli
