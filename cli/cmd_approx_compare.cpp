// wncs approx compare: Table 3 of the paper recomputed with the exact ISE of every delay approximant
// (paper section 4.1.1, Tables 2 and 3). Parses its options and calls wncs::approx::compare.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "render/plot.hpp"
#include "render/table.hpp"
#include "wncs/approx/compare.hpp"

namespace wncs::cli {

/// The two plot panels shared by `approx compare` and `approx fit`: step responses at tau against the
/// exact delayed step, and the phase error against the exact delay over w tau (degrees, log axis).
std::vector<render::Panel> approx_plot_panels(const std::vector<approx::Approximant>& series, double tau) {
  render::Panel step{fmt::format("Unit-step responses at tau = {} s vs the exact delayed step H(t - tau)", tau),
                     "t [s]", "y(t)", {}, {}, {}, false, {}, {}, {}, {}};
  std::vector<double> t;
  for (int i = 0; i <= 400; ++i) t.push_back(4.0 * tau * i / 400.0);
  step.series.push_back({"exact delay", {0.0, tau, tau, 4.0 * tau}, {0.0, 0.0, 1.0, 1.0}, "lines", 3});
  for (const auto& a : series) step.series.push_back({a.name, t, approx::step_response(a, tau, t)});
  render::Panel phase{"Phase error arg G(jw) + w tau against the exact delay", "w tau [rad]", "phase error [deg]",
                      {}, {}, {}, true, -180.0, 180.0, {}, {}};
  std::vector<double> x;
  for (int i = 0; i <= 300; ++i) x.push_back(0.01 * std::pow(10.0, 3.0 * i / 300.0));
  phase.series.push_back({"exact delay", {x.front(), x.back()}, {0.0, 0.0}, "lines", 3});  // same colours as above
  for (const auto& a : series) {
    const approx::FrequencyError fe = approx::frequency_error(a, x);
    std::vector<double> deg;
    for (double p : fe.phase_err) deg.push_back(p * 180.0 / std::numbers::pi);
    phase.series.push_back({a.name, x, deg});
  }
  return {step, phase};
}

namespace {

nlohmann::json opt_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }
nlohmann::json complex_list(const std::vector<std::complex<double>>& z) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& c : z) j.push_back({c.real(), c.imag()});
  return j;
}
std::string opt_num(const std::optional<double>& v, int sig = 6) { return v ? render::num(*v, sig) : "-"; }

}  // namespace

int cmd_approx_compare(const Args& args) {
  po::options_description desc("Options");
  desc.add_options()("tau", po::value<std::string>()->default_value("0.04,0.24,1")->value_name("LIST"),
                     "delays [s] of the columns, comma-separated, each >= 0 (Table 3's: 0.04,0.24,1)")(
      "series", po::value<std::string>()->value_name("LIST"),
      "series to compare (default: the six of Table 2: pade,marshall,product,laguerre,paynter,dfr); also\n"
      "pade(m,n), ise2, ise(m,n), and [approx.series.NAME] of the --config file")(
      "horizon", po::value<std::string>()->default_value("inf")->value_name("SECONDS|inf"),
      "ISE horizon h: integral over [0, h] (inf: the exact infinite-horizon ISE)")(
      "fallback-horizon", po::value<std::string>()->default_value("20")->value_name("SECONDS"),
      "finite horizon reported when the infinite-horizon ISE does not exist (marginally stable Marshall)")(
      "average-over", po::value<std::string>()->value_name("START:STOP:STEP"),
      "delay grid of the average column (default: the --tau list)")(
      "plot", po::value<std::string>()->value_name("FILE"),
      "plot (.svg, .png or .pdf): top panel step responses at --plot-tau vs H(t - tau); bottom panel phase error vs w tau")(
      "plot-tau", po::value<std::string>()->default_value("1")->value_name("SECONDS"), "delay of the step-response panel, > 0");
  auto parsed = parse(
      args, desc, "[--tau LIST] [--series LIST] [--horizon SECONDS|inf] [--plot FILE]",
      "Table 3 of the paper recomputed exactly. For each rational approximant G_dm(s) = num(s tau)/den(s tau) of\n"
      "e^{-s tau} (Table 2) it prints the integral squared error of the unit-step response against the exact\n"
      "delayed step, ISE = int_0^h (y(t) - H(t - tau))^2 dt, computed in closed form from a state-space\n"
      "realisation (Van Loan matrix exponential over [0, tau], Lyapunov equation for the tail; no sampling),\n"
      "with the paper's published value beside each cell and the ratio exact/paper, the average over a delay\n"
      "grid, and the ranking by that average (paper's ranking beside it). Marshall's poles lie on the\n"
      "imaginary axis: its error oscillates forever, so it has no infinite-horizon ISE; the table shows\n"
      "[value] over the fallback horizon instead (JSON: \"value\": null with \"reason\" and \"finite_value\").\n"
      "The scale-free series have ISE(tau) = tau * ISE(1) exactly. The last column, wtau@5deg, is the phase\n"
      "bandwidth: the normalised frequency w tau at which the phase error first reaches 5 degrees.",
      "  wncs approx compare                                # Table 3, exact, beside the paper's\n"
      "  wncs approx compare --series dfr,product,ise2 --tau 0.04,0.1,0.24 --format json\n"
      "  wncs approx compare --horizon 20                   # every series over [0, 20 s]\n"
      "  wncs approx compare --average-over 0.04:1:0.04 --plot approx.svg\n");
  if (!parsed) return 0;
  const auto& vm = parsed->vm;
  const Config cfg = load_config(*parsed);
  approx::CompareOptions opt;
  opt.taus.clear();
  for (const auto& w : parse_word_list(vm["tau"].as<std::string>())) opt.taus.push_back(parse_duration(w, "--tau"));
  if (opt.taus.empty()) throw UsageError("--tau must be a comma-separated list of delays");
  for (double t : opt.taus)
    if (t < 0) throw InputError(fmt::format("--tau: every delay must be >= 0 s, got {}", t));
  if (vm.count("series")) {
    opt.series = parse_word_list(vm["series"].as<std::string>());
    // "pade(2,2)" contains a comma: re-join words split inside parentheses.
    std::vector<std::string> joined;
    for (const auto& w : opt.series) {
      if (!joined.empty() && std::count(joined.back().begin(), joined.back().end(), '(') >
                                 std::count(joined.back().begin(), joined.back().end(), ')'))
        joined.back() = fmt::format("{},{}", joined.back(), w);
      else
        joined.push_back(w);
    }
    opt.series = joined;
    if (opt.series.empty()) throw UsageError("--series must name at least one series");
  }
  const std::string h = vm["horizon"].as<std::string>();
  if (h != "inf") {
    const double hv = parse_duration(h, "--horizon");
    if (!(hv > 0)) throw InputError(fmt::format("--horizon must be > 0 s or inf, got {}", h));
    opt.ise.horizon = hv;
  }
  opt.ise.fallback_horizon = parse_duration(vm["fallback-horizon"].as<std::string>(), "--fallback-horizon");
  if (!(opt.ise.fallback_horizon > 0))
    throw InputError(fmt::format("--fallback-horizon must be > 0 s, got {}", opt.ise.fallback_horizon));
  if (vm.count("average-over")) {
    opt.average_taus = parse_duration_range(vm["average-over"].as<std::string>(), "--average-over");
    for (double t : opt.average_taus)
      if (t < 0) throw InputError(fmt::format("--average-over: every delay must be >= 0 s, got {}", t));
  }
  const double plot_tau = parse_duration(vm["plot-tau"].as<std::string>(), "--plot-tau");
  if (!(plot_tau > 0)) throw InputError(fmt::format("--plot-tau must be > 0 s, got {}", plot_tau));

  const approx::CompareResult res = approx::compare(opt, &cfg);
  // The plot first: a plot error then leaves neither a half file nor printed data.
  if (vm.count("plot")) {
    std::vector<approx::Approximant> s;
    for (const auto& r : res.rows) s.push_back(r.approximant);
    render::plot(approx_plot_panels(s, plot_tau), vm["plot"].as<std::string>());
    std::cerr << "wrote " << vm["plot"].as<std::string>() << "\n";
  }

  std::vector<std::string> ranking(res.rows.size()), paper_ranking;
  for (const auto& r : res.rows) ranking[static_cast<std::size_t>(r.rank - 1)] = r.approximant.name;
  {
    std::vector<std::pair<int, std::string>> pr;
    for (const auto& r : res.rows)
      if (r.paper_rank) pr.emplace_back(*r.paper_rank, r.approximant.name);
    std::sort(pr.begin(), pr.end());
    for (auto& p : pr) paper_ranking.push_back(p.second);
  }

  if (parsed->format == Format::json) {
    nlohmann::ordered_json j;
    j["horizon"] = opt.ise.horizon ? nlohmann::json(*opt.ise.horizon) : nlohmann::json("inf");
    j["fallback_horizon"] = opt.ise.fallback_horizon;
    j["taus"] = res.taus;
    j["average_taus"] = res.average_taus;
    j["series"] = nlohmann::json::array();
    for (const auto& r : res.rows) {
      nlohmann::ordered_json s;
      s["name"] = r.approximant.name;
      s["stable"] = r.analysis.stability == approx::Stability::stable;
      s["stability"] = approx::to_string(r.analysis.stability);
      s["num"] = r.approximant.num.c;
      s["den"] = r.approximant.den.c;
      s["dc_gain"] = r.analysis.dc_gain;
      s["all_pass"] = r.analysis.all_pass;
      s["poles_x"] = complex_list(r.analysis.poles);
      s["zeros_x"] = complex_list(r.analysis.zeros);
      s["phase_bandwidth_5deg_wtau"] = opt_json(r.wtau_5deg);
      s["ise"] = nlohmann::json::array();
      for (const auto& c : r.cells) {
        nlohmann::ordered_json e;
        e["tau"] = c.tau;
        e["value"] = opt_json(c.ise.value);
        e["paper"] = opt_json(c.paper);
        e["ratio"] = opt_json(c.ratio);
        if (!c.ise.value) {
          e["reason"] = c.ise.reason;
          e["finite_value"] = opt_json(c.ise.finite_value);
          e["finite_horizon"] = c.ise.finite_horizon;
        }
        s["ise"].push_back(e);
      }
      s["average"] = opt_json(r.average);
      if (!r.average) s["average_finite"] = opt_json(r.average_finite);
      s["paper_average"] = opt_json(r.paper_average);
      s["rank"] = r.rank;
      s["paper_rank"] = r.paper_rank ? nlohmann::json(*r.paper_rank) : nlohmann::json(nullptr);
      j["series"].push_back(s);
    }
    j["ranking"] = ranking;
    j["paper_ranking"] = paper_ranking;
    j["ranking_differs"] = res.ranking_differs;
    std::cout << j.dump(2) << "\n";
  } else if (parsed->format == Format::csv) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& r : res.rows)
      for (const auto& c : r.cells)
        rows.push_back({r.approximant.name, approx::to_string(r.analysis.stability), render::num(c.tau, 10),
                        opt_num(c.ise.value, 10), opt_num(c.ise.finite_value, 10), opt_num(c.paper, 10),
                        opt_num(c.ratio, 6), opt_num(r.average ? r.average : r.average_finite, 10),
                        opt_num(r.paper_average, 10), std::to_string(r.rank),
                        r.paper_rank ? std::to_string(*r.paper_rank) : "-"});
    render::print_csv(std::cout,
                      {"series", "stability", "tau", "ise", "finite_horizon_ise", "paper", "ratio", "average",
                       "paper_average", "rank", "paper_rank"},
                      rows);
  } else {
    const std::string hz = opt.ise.horizon ? fmt::format("[0, {} s]", *opt.ise.horizon) : "[0, inf)";
    std::cout << fmt::format("Exact ISE of the unit-step response vs H(t - tau) over {} (paper Table 3 beside)\n\n", hz);
    std::vector<std::string> head{"series", "stability"};
    for (double t : res.taus) {
      head.push_back(fmt::format("tau={}", render::num(t)));
      head.push_back("paper");
      head.push_back("ratio");
    }
    for (const auto& x : {"average", "paper", "rank", "paper", "wtau@5deg"}) head.push_back(x);
    render::Table table(head);
    std::vector<std::string> notes;
    for (const auto& r : res.rows) {
      std::vector<std::string> row{r.approximant.name, approx::to_string(r.analysis.stability)};
      for (const auto& c : r.cells) {
        row.push_back(c.ise.value ? render::num(*c.ise.value, 5)
                                  : (c.ise.finite_value ? fmt::format("[{}]", render::num(*c.ise.finite_value, 5)) : "none"));
        row.push_back(opt_num(c.paper, 5));
        row.push_back(c.ratio ? render::num(*c.ratio, 4) : "-");
      }
      row.push_back(r.average ? render::num(*r.average, 5)
                              : (r.average_finite ? fmt::format("[{}]", render::num(*r.average_finite, 5)) : "none"));
      row.push_back(opt_num(r.paper_average, 5));
      row.push_back(std::to_string(r.rank));
      row.push_back(r.paper_rank ? std::to_string(*r.paper_rank) : "-");
      row.push_back(opt_num(r.wtau_5deg, 4));
      table.add(row);
      for (const auto& c : r.cells)
        if (!c.ise.value) {
          notes.push_back(fmt::format("[..] {}: no infinite-horizon ISE ({}); shown over [0, {} s]", r.approximant.name,
                                      c.ise.reason, c.ise.finite_horizon));
          break;
        }
    }
    table.print(std::cout);
    std::cout << "\n";
    for (const auto& n : notes) std::cout << n << "\n";
    auto join = [](const std::vector<std::string>& v) {
      std::string s;
      for (const auto& w : v) s += (s.empty() ? "" : " < ") + w;
      return s;
    };
    std::cout << fmt::format("average over {} delay(s) from {} to {} s\n", res.average_taus.size(),
                             render::num(*std::min_element(res.average_taus.begin(), res.average_taus.end())),
                             render::num(*std::max_element(res.average_taus.begin(), res.average_taus.end())));
    std::cout << "ranking (exact): " << join(ranking) << "\n";
    if (!paper_ranking.empty()) {
      std::cout << "ranking (paper): " << join(paper_ranking) << "\n";
      std::cout << (res.ranking_differs ? "the exact figures change the paper's ranking\n"
                                        : "the exact figures keep the paper's ranking\n");
    }
  }

  return 0;
}

}  // namespace wncs::cli
