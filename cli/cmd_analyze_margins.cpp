// wncs analyze margins: gain, phase and delay margins of the loop without predictor, continuous (Gc(s) =
// Kp + (Ki/T)/s times the plant, the PI of eq. (3) as built; --model dde16-as-printed: Kp + Ki/s as eq. (15)
// prints it) and as sampled on the boards (ZOH G(z), the PI of eq. (3)),
// like MATLAB's allmargin; --plot draws the Bode diagram with the margins marked. Calls lib/freq.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "commands.hpp"
#include "options.hpp"
#include "render/plot.hpp"
#include "render/table.hpp"
#include "wncs/core/system.hpp"
#include "wncs/discretize/plant.hpp"
#include "wncs/freq/format.hpp"
#include "wncs/freq/margins.hpp"
#include "wncs/freq/options.hpp"
#include "wncs/freq/pi_loop.hpp"

namespace wncs::cli {
namespace {

using nlohmann::ordered_json;
using render::num;

ordered_json opt_json(const std::optional<freq::Crossing>& c, bool frequency) {
  if (!c) return nullptr;
  return frequency ? c->w : c->margin;
}

ordered_json margins_json(const freq::Margins& m, std::optional<double> T) {
  ordered_json j;
  j["gain_margin"] = opt_json(m.gain, false);
  j["gain_margin_db"] = m.gain ? ordered_json(20 * std::log10(m.gain->margin)) : ordered_json(nullptr);
  j["phase_crossover"] = opt_json(m.gain, true);
  j["phase_margin"] = opt_json(m.phase, false);
  j["gain_crossover"] = opt_json(m.phase, true);
  j["delay_margin"] = opt_json(m.delay, false);
  j["delay_margin_frequency"] = opt_json(m.delay, true);
  if (T) j["delay_margin_samples"] = m.delay ? ordered_json(m.delay->margin / *T) : ordered_json(nullptr);
  auto list = [](const std::vector<freq::Crossing>& v) {
    ordered_json a = ordered_json::array();
    for (const auto& c : v) a.push_back({{"frequency", c.w}, {"margin", c.margin}});
    return a;
  };
  j["all"] = {
      {"gain_margins", list(m.all_gain)}, {"phase_margins", list(m.all_phase)}, {"delay_margins", list(m.all_delay)}};
  j["frequency_range"] = {m.w_min, m.w_max};
  return j;
}

std::string cell(const std::optional<freq::Crossing>& c, bool frequency, int digits = 6) {
  if (!c) return frequency ? "-" : "inf";
  return num(frequency ? c->w : c->margin, digits);
}

/// What the command line asks for (freq::margins_option_table), with the system and the output format.
struct Request {
  freq::MarginsSettings s;
  Config cfg;
  System sys;
  Format format = Format::table;
};

std::optional<Request> parse_request(const Args& args) {
  po::options_description desc("Options");
  add_flags(desc, freq::margins_option_table(), "allow-implausible", "model");
  auto p = parse(
      args, desc, "[--plot FILE] [--model as-built|dde16-as-printed] [--format table|json|csv]",
      "Gain, phase and delay margins of the loop without predictor, like MATLAB's allmargin, for\n"
      "  continuous: L(s) = (Kp + ki_c/s) G(s) e^{-theta s}, ki_c = Ki/T (--model as-built, the default: the PI\n"
      "              of eq. (3) adds Ki e(i) every period) or ki_c = Ki (--model dde16-as-printed: eq. (15) as\n"
      "              the paper prints it, the loop of DDE (16)), and\n"
      "  sampled:    L(z) = (Kp + Ki/(z - 1)) G_zoh(z) (the boards: the PI of eq. (3) sums Ki e(i) once per\n"
      "              sample; G(z) the ZOH of the plant at T, a fractional dead time by the modified z-transform).\n"
      "Phase crossover: arg L = -180 deg, where the gain margin 1/|L| is measured; gain crossover: |L| = 1,\n"
      "where the phase margin 180 + arg L [deg] and the delay margin (phase margin in rad)/omega [s] are\n"
      "measured. With several crossings: the smallest gain margin, the phase margin of smallest magnitude, the\n"
      "smallest delay margin (python-control's stability_margins); the table lists every crossing. The\n"
      "continuous delay margin equals `analyze tcrit`'s t_crit; the sampled one bounds the whole-sample delay\n"
      "d: the loop is stable for d T < delay margin. Frequencies in rad/s (sampled: up to Nyquist pi/T).\n"
      "JSON: gain_margin (ratio), gain_margin_db, phase_crossover, phase_margin [deg], gain_crossover,\n"
      "delay_margin [s], delay_margin_frequency, all {...}, and sampled {the same keys, delay_margin_samples};\n"
      "a margin without crossing (infinite) is null.",
      "  wncs analyze margins\n  wncs analyze margins --format json\n  wncs analyze margins --plot bode.png\n");
  if (!p) return std::nullopt;
  Config cfg = load_config(*p);  // before the aggregate: see load_config in common.cpp
  Request q{{}, std::move(cfg), {}, p->format};
  apply_flags(p->vm, freq::margins_option_table(), q.s);
  q.sys = system_from_config(q.cfg);
  implausible(implausible_sampling(q.sys, q.sys.T, "sampling.T"), q.s.allow_implausible);
  return q;
}

/// Both loops and their margins: continuous L(s) (eq. (15)) and sampled L(z) (ZOH G(z), the PI of eq. (3)), as
/// lib/freq computes them for wncs.freq.margins too.
using MarginsResult = freq::PiLoopMargins;

void print_json(const MarginsResult& m) {
  const System& sys = m.sys;
  ordered_json j = margins_json(m.mc, std::nullopt);
  j["closed_loop_stable"] = m.stable_c ? ordered_json(*m.stable_c) : ordered_json(nullptr);
  j["loop"] = fmt::format("({} + {}/s) G(s)", num(sys.pi.kp), num(m.ki_c));
  j["model"] = pi_model_name(m.model);
  j["plant"] = freq::continuous_tf_string(sys.plant.tf, sys.plant.dead_time);
  ordered_json s = margins_json(m.md, sys.T);
  s["closed_loop_stable"] = m.stable_d;
  s["T"] = sys.T;
  s["plant"] = freq::discrete_tf_string(m.g.num, m.g.den, sys.T);
  j["sampled"] = s;
  std::cout << j.dump(2) << "\n";
}

/// The rows of the table and the CSV: one margin per row, continuous and sampled side by side.
std::vector<std::vector<std::string>> margin_rows(const MarginsResult& m) {
  const freq::Margins &mc = m.mc, &md = m.md;
  return {
      {"gain margin", cell(mc.gain, false), cell(md.gain, false)},
      {"gain margin [dB]", mc.gain ? num(20 * std::log10(mc.gain->margin), 6) : "inf",
       md.gain ? num(20 * std::log10(md.gain->margin), 6) : "inf"},
      {"phase crossover [rad/s]", cell(mc.gain, true), cell(md.gain, true)},
      {"phase margin [deg]", cell(mc.phase, false), cell(md.phase, false)},
      {"gain crossover [rad/s]", cell(mc.phase, true), cell(md.phase, true)},
      {"delay margin [s]", cell(mc.delay, false), cell(md.delay, false)},
      {"delay margin [samples]", "-", md.delay ? num(md.delay->margin / m.sys.T, 6) : "inf"},
      {"closed loop stable", m.stable_c ? (*m.stable_c ? "yes" : "NO") : "-", m.stable_d ? "yes" : "NO"},
  };
}

const std::vector<std::string> kHeaders{"margin", "continuous", "sampled (ZOH, eq. (3))"};

void print_table(const MarginsResult& m, const Config& cfg) {
  const System& sys = m.sys;
  std::cout << fmt::format("Margins of the loop without predictor of {}:\n", cfg.source());
  std::cout << fmt::format(
      "  continuous L(s) = ({} + {}/s) G(s),  G(s) = {}   ({})\n", num(sys.pi.kp), num(m.ki_c),
      freq::continuous_tf_string(sys.plant.tf, sys.plant.dead_time),
      m.model == PiModel::as_built ? "PI as built: Ki/T per second" : "PI as DDE (16) prints it: Ki read per second");
  std::cout << fmt::format("  sampled    L(z) = ({} + {}/(z - 1)) G(z),  G(z) = {}\n\n", num(sys.pi.kp), num(sys.pi.ki),
                           freq::discrete_tf_string(m.g.num, m.g.den, sys.T));
  render::Table t(kHeaders);
  for (auto& r : margin_rows(m)) t.add(r);
  t.print(std::cout);
  auto list = [](const char* what, const std::vector<freq::Crossing>& v, const char* unit) {
    std::string s;
    for (const auto& c : v)
      s += fmt::format("{}{}{}{} at {} rad/s", s.empty() ? "" : "; ", num(c.margin), *unit ? " " : "", unit, num(c.w));
    return fmt::format("  {}: {}\n", what, s.empty() ? "none" : s);
  };
  std::cout << "\nevery crossing (allmargin), continuous:\n"
            << list("gain margins", m.mc.all_gain, "") << list("phase margins", m.mc.all_phase, "deg") << "sampled:\n"
            << list("gain margins", m.md.all_gain, "") << list("phase margins", m.md.all_phase, "deg");
}

/// The Bode diagram's frequencies [rad/s]: continuous over [w_lo, w_hi] covering every crossing, sampled up
/// to Nyquist.
std::pair<std::vector<double>, std::vector<double>> bode_grids(const MarginsResult& m, double nyq) {
  double lo = 1e30, hi = 0;
  for (const auto* x : {&m.mc, &m.md})
    for (const auto& v : {x->all_gain, x->all_phase})
      for (const auto& c : v) {
        lo = std::min(lo, c.w);
        hi = std::max(hi, c.w);
      }
  if (hi == 0) lo = hi = 1.0;
  lo = lo / 100;
  hi = std::max(hi * 10, nyq);
  auto wc = freq::logspace(lo, hi, 800);
  std::vector<double> wd;
  for (double w : wc)
    if (w <= nyq) wd.push_back(w);
  wd.push_back(nyq * (1 - 1e-9));
  return {std::move(wc), std::move(wd)};
}

/// "GM .. dB, PM .. deg, DM .. s" of a loop (the magnitude panel's title).
std::string margins_summary(const freq::Margins& x) {
  std::string out = x.gain ? fmt::format("GM {} dB, ", num(20 * std::log10(x.gain->margin), 4)) : "";
  return out + fmt::format("PM {} deg, DM {} s", x.phase ? num(x.phase->margin, 4) : "inf",
                           x.delay ? num(x.delay->margin, 4) : "inf");
}

/// The Bode diagram of both loops with the margins marked.
void plot_bode(const MarginsResult& m, const std::string& file) {
  const double nyq = std::numbers::pi / m.sys.T;
  const auto [wc, wd] = bode_grids(m, nyq);
  const auto bc = freq::bode(freq::continuous_response(m.Lc, m.sys.plant.dead_time), wc);
  const auto bd = freq::bode(freq::sampled_response(m.Ld), wd);
  render::Panel mag, ph;
  mag.xlabel = ph.xlabel = "omega [rad/s]";
  mag.ylabel = "|L| [dB]";
  ph.ylabel = "arg L [deg]";
  mag.logx = ph.logx = true;
  mag.series = {{"continuous L(j omega)", bc.w, bc.mag_db}, {"sampled L(z), z = exp(j omega T)", bd.w, bd.mag_db}};
  ph.series = {{"continuous", bc.w, bc.phase_deg}, {"sampled", bd.w, bd.phase_deg}};
  mag.hlines.push_back({0.0, "0 dB"});
  ph.hlines.push_back({-180.0, "-180 deg"});
  // Crossover frequencies marked (short labels: the lines can be close), the margins in the titles.
  auto mark = [&](const freq::Margins& mm, const char* tag) {
    if (mm.phase) {
      mag.vlines.push_back({mm.phase->w, *tag == 'c' ? "c" : "   s"});
      ph.vlines.push_back({mm.phase->w, ""});
    }
    if (mm.gain && mm.gain->w < nyq * (1 - 1e-9)) {
      mag.vlines.push_back({mm.gain->w, tag});
      ph.vlines.push_back({mm.gain->w, ""});
    }
  };
  mark(m.mc, "c");
  mark(m.md, "s");
  mag.vlines.push_back({nyq, "pi/T"});
  mag.title = fmt::format("c: {};  s: {}", margins_summary(m.mc), margins_summary(m.md));
  ph.title = "Phase (gain crossover: |L| = 1; phase crossover: arg L = -180 deg)";
  // Phase axis: the interesting band around -180 deg (the continuous dead time can wind far below).
  double pmin = -180, pmax = -180;
  for (const auto* b : {&bc, &bd})
    for (double v : b->phase_deg) {
      pmin = std::min(pmin, v);
      pmax = std::max(pmax, v);
    }
  ph.ymin = std::max(pmin, -540.0) - 10;
  ph.ymax = pmax + 10;
  render::plot({mag, ph}, file);
}

}  // namespace

int cmd_analyze_margins(const Args& args) {
  const std::optional<Request> q = parse_request(args);
  if (!q) return 0;
  const MarginsResult m = freq::pi_loop_margins(q->sys, q->s.model);
  if (q->format == Format::json)
    print_json(m);
  else if (q->format == Format::csv)
    render::print_csv(std::cout, kHeaders, margin_rows(m));
  else
    print_table(m, q->cfg);
  if (q->s.plot) plot_bode(m, *q->s.plot);
  return 0;
}

}  // namespace wncs::cli
