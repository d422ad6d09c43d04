// wncs approx compare: Table 3 of the paper recomputed with the exact ISE of every delay approximant
// (paper section 4.1.1, Tables 2 and 3). Parses its options and calls wncs::approx::compare.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>

#include "commands.hpp"
#include "options.hpp"
#include "render/fields.hpp"
#include "render/plot.hpp"
#include "render/table.hpp"
#include "wncs/approx/compare.hpp"
#include "wncs/approx/options.hpp"
#include "wncs/sim/defaults.hpp"
#include "wncs/sim/loop.hpp"

namespace wncs::cli {

/// The two plot panels shared by `approx compare` and `approx fit`: step responses at tau against the
/// exact delayed step, and the phase error against the exact delay over w tau (degrees, log axis).
std::vector<render::Panel> approx_plot_panels(const std::vector<approx::Approximant>& series, double tau) {
  render::Panel step{fmt::format("Unit-step responses at tau = {} s vs the exact delayed step H(t - tau)", tau),
                     "t [s]",
                     "y(t)",
                     {},
                     {},
                     {},
                     false,
                     {},
                     {},
                     {},
                     {}};
  std::vector<double> t;
  for (int i = 0; i <= 400; ++i) t.push_back(4.0 * tau * i / 400.0);
  step.series.push_back({"exact delay", {0.0, tau, tau, 4.0 * tau}, {0.0, 0.0, 1.0, 1.0}, "lines", 3});
  for (const auto& a : series) step.series.push_back({a.name, t, approx::step_response(a, tau, t)});
  render::Panel phase{"Phase error arg G(jw) + w tau against the exact delay",
                      "w tau [rad]",
                      "phase error [deg]",
                      {},
                      {},
                      {},
                      true,
                      -180.0,
                      180.0,
                      {},
                      {}};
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

namespace cmd_approx_compare_impl {  // this file's own names: the CLI's sources are compiled in batches (WNCS_UNITY)
namespace {

using render::Field;
using render::Fields;

nlohmann::json opt_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }
nlohmann::json complex_list(const std::vector<std::complex<double>>& z) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& c : z) j.push_back({c.real(), c.imag()});
  return j;
}
std::string opt_num(const std::optional<double>& v, int sig = 6) { return v ? render::num(*v, sig) : "-"; }

// ---- The field lists of one series: head (who it is), one list per delay, tail (average and rank).
// The JSON is head + "ise": [cells] + tail; the CSV has one row per (series, delay): head + cell + tail.

Fields series_head(const approx::CompareRow& r) {
  const auto& a = r.analysis;
  return {render::text_only("series", r.approximant.name),
          render::json_only("name", r.approximant.name),
          render::json_only("stable", a.stability == approx::Stability::stable),
          render::text("stability", approx::to_string(a.stability)),
          render::json_only("num", r.approximant.num.c),
          render::json_only("den", r.approximant.den.c),
          render::json_only("dc_gain", a.dc_gain),
          render::json_only("all_pass", a.all_pass),
          render::json_only("poles_x", complex_list(a.poles)),
          render::json_only("zeros_x", complex_list(a.zeros)),
          render::json_only("phase_bandwidth_5deg_wtau", opt_json(r.wtau_5deg))};
}

Fields cell_fields(const approx::CompareCell& c) {
  Fields f{render::number("tau", "s", c.tau, 10),
           render::json_only("value", opt_json(c.ise.value)),
           render::text_only("ise", render::number("", "", c.ise.value, 10).text),
           render::text_only("finite_horizon_ise", render::number("", "", c.ise.finite_value, 10).text),
           render::number("paper", "", c.paper, 10),
           render::number("ratio", "", c.ratio, 6)};
  if (!c.ise.value) {
    f.push_back(render::json_only("reason", c.ise.reason));
    f.push_back(render::json_only("finite_value", opt_json(c.ise.finite_value)));
    f.push_back(render::json_only("finite_horizon", c.ise.finite_horizon));
  }
  return f;
}

Fields series_tail(const approx::CompareRow& r) {
  Fields f{render::json_only("average", opt_json(r.average)),
           render::text_only("average", render::number("", "", r.average ? r.average : r.average_finite, 10).text)};
  if (!r.average) f.push_back(render::json_only("average_finite", opt_json(r.average_finite)));
  f.push_back(render::number("paper_average", "", r.paper_average, 10));
  f.push_back(Field{"rank", "", r.rank, std::to_string(r.rank), Field::Show::all});
  f.push_back(r.paper_rank ? Field{"paper_rank", "", *r.paper_rank, std::to_string(*r.paper_rank), Field::Show::all}
                           : render::number("paper_rank", "", std::nullopt, 0));
  return f;
}

struct Rankings {
  std::vector<std::string> exact, paper;
};

Rankings rankings(const approx::CompareResult& res) {
  Rankings k;
  k.exact.resize(res.rows.size());
  for (const auto& r : res.rows) k.exact[static_cast<std::size_t>(r.rank - 1)] = r.approximant.name;
  std::vector<std::pair<int, std::string>> pr;
  for (const auto& r : res.rows)
    if (r.paper_rank) pr.emplace_back(*r.paper_rank, r.approximant.name);
  std::sort(pr.begin(), pr.end());
  for (auto& p : pr) k.paper.push_back(p.second);
  return k;
}

void print_json(const approx::CompareOptions& opt, const approx::CompareResult& res, const Rankings& k) {
  nlohmann::ordered_json series = nlohmann::ordered_json::array();
  for (const auto& r : res.rows) {
    nlohmann::ordered_json s = render::to_json(series_head(r));
    s["ise"] = nlohmann::ordered_json::array();
    for (const auto& c : r.cells) s["ise"].push_back(render::to_json(cell_fields(c)));
    series.push_back(render::to_json(series_tail(r), s));
  }
  const Fields top{
      render::json_only("horizon", opt.ise.horizon ? nlohmann::json(*opt.ise.horizon) : nlohmann::json("inf")),
      render::json_only("fallback_horizon", opt.ise.fallback_horizon),
      render::json_only("taus", res.taus),
      render::json_only("average_taus", res.average_taus),
      render::json_only("series", series),
      render::json_only("ranking", k.exact),
      render::json_only("paper_ranking", k.paper),
      render::json_only("ranking_differs", res.ranking_differs)};
  std::cout << render::to_json(top).dump(2) << "\n";
}

void print_csv(const approx::CompareResult& res) {
  std::vector<Fields> records;
  for (const auto& r : res.rows)
    for (const auto& c : r.cells) {
      Fields rec = series_head(r);
      for (auto& f : cell_fields(c)) rec.push_back(std::move(f));
      for (auto& f : series_tail(r)) rec.push_back(std::move(f));
      records.push_back(std::move(rec));
    }
  render::print_csv(std::cout, records);
}

/// The table: one row per series, the delays across (the human view of the same result, 5 digits).
std::vector<std::string> table_row(const approx::CompareRow& r) {
  auto bracketed = [](const std::optional<double>& v, const std::optional<double>& finite) {
    return v ? render::num(*v, 5) : (finite ? fmt::format("[{}]", render::num(*finite, 5)) : "none");
  };
  std::vector<std::string> row{r.approximant.name, approx::to_string(r.analysis.stability)};
  for (const auto& c : r.cells) {
    row.push_back(bracketed(c.ise.value, c.ise.finite_value));
    row.push_back(opt_num(c.paper, 5));
    row.push_back(c.ratio ? render::num(*c.ratio, 4) : "-");
  }
  row.push_back(bracketed(r.average, r.average_finite));
  row.push_back(opt_num(r.paper_average, 5));
  row.push_back(std::to_string(r.rank));
  row.push_back(r.paper_rank ? std::to_string(*r.paper_rank) : "-");
  row.push_back(opt_num(r.wtau_5deg, 4));
  return row;
}

void print_table(const approx::CompareOptions& opt, const approx::CompareResult& res, const Rankings& k) {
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
    table.add(table_row(r));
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
  std::cout << "ranking (exact): " << join(k.exact) << "\n";
  if (!k.paper.empty()) {
    std::cout << "ranking (paper): " << join(k.paper) << "\n";
    std::cout << (res.ranking_differs ? "the exact figures change the paper's ranking\n"
                                      : "the exact figures keep the paper's ranking\n");
  }
}

}  // namespace

namespace {

constexpr const char* kDescription =
    "Table 3 of the paper recomputed exactly. For each rational approximant G_dm(s) = num(s tau)/den(s tau) of\n"
    "e^{-s tau} (Table 2) it prints the integral squared error of the unit-step response against the exact\n"
    "delayed step, ISE = int_0^h (y(t) - H(t - tau))^2 dt, computed in closed form from a state-space\n"
    "realisation (Van Loan matrix exponential over [0, tau], Lyapunov equation for the tail; no sampling),\n"
    "with the paper's published value beside each cell and the ratio exact/paper, the average over a delay\n"
    "grid, and the ranking by that average (paper's ranking beside it). Marshall's poles lie on the\n"
    "imaginary axis: its error oscillates forever, so it has no infinite-horizon ISE; the table shows\n"
    "[value] over the fallback horizon instead (JSON: \"value\": null with \"reason\" and \"finite_value\").\n"
    "The scale-free series have ISE(tau) = tau * ISE(1) exactly. The last column, wtau@5deg, is the phase\n"
    "bandwidth: the normalised frequency w tau at which the phase error first reaches 5 degrees.";

constexpr const char* kExamples =
    "  wncs approx compare                                # Table 3, exact, beside the paper's\n"
    "  wncs approx compare --series dfr,product,ise2 --tau 0.04,0.1,0.24 --format json\n"
    "  wncs approx compare --horizon 20                   # every series over [0, 20 s]\n"
    "  wncs approx compare --average-over 0.04:1:0.04 --plot approx.svg\n";

/// What the command line asks for: the settings (approx::compare_option_table), the system file (its user
/// series), the output format.
struct CompareRequest {
  approx::CompareSettings s;
  Config cfg;
  Format format = Format::table;
};

std::optional<CompareRequest> parse_compare(const Args& args) {
  po::options_description desc("Options");
  add_flags(desc, approx::compare_option_table(), "tau", "plot-tau");
  auto parsed =
      parse(args, desc, "[--tau LIST] [--series LIST] [--horizon SECONDS|inf] [--plot FILE]", kDescription, kExamples);
  if (!parsed) return std::nullopt;
  Config cfg = load_config(*parsed);  // before the aggregate: see load_config in common.cpp
  CompareRequest q{{}, std::move(cfg), parsed->format};
  apply_flags(parsed->vm, approx::compare_option_table(), q.s);
  if (parsed->config_path && parsed->vm["tau"].defaulted() && q.cfg.has("sim.delay")) {
    // The delays the file's loop meets, not Table 3's: the smallest, mean and largest round trip of [sim] delay.
    const System sys = system_from_config(q.cfg);
    const sim::NetworkOptions net = sim::design_settings(q.cfg, sys).network;
    std::vector<double> taus{net.model == sim::DelayModel::trace ? sim::mean_round_trip(net) : net.rtt_min,
                             sim::mean_round_trip(net), sim::largest_round_trip(net)};
    std::sort(taus.begin(), taus.end());
    taus.erase(std::unique(taus.begin(), taus.end()), taus.end());
    q.s.compare.taus = taus;
  }
  return q;
}

/// The plot (before any output: a plot error then leaves neither a half file nor printed data).
void plot_compare(const approx::CompareSettings& s, const approx::CompareResult& res) {
  std::vector<approx::Approximant> series;
  for (const auto& r : res.rows) series.push_back(r.approximant);
  render::plot(approx_plot_panels(series, s.plot_tau), *s.plot);
  std::cerr << "wrote " << *s.plot << "\n";
}

}  // namespace
}  // namespace cmd_approx_compare_impl

int cmd_approx_compare(const Args& args) {
  using namespace cmd_approx_compare_impl;
  const std::optional<CompareRequest> q = parse_compare(args);
  if (!q) return 0;
  const approx::CompareResult res = approx::compare(q->s.compare, &q->cfg);
  if (q->s.plot) plot_compare(q->s, res);
  const Rankings k = rankings(res);
  if (q->format == Format::json)
    print_json(q->s.compare, res, k);
  else if (q->format == Format::csv)
    print_csv(res);
  else
    print_table(q->s.compare, res, k);
  return 0;
}

}  // namespace wncs::cli
