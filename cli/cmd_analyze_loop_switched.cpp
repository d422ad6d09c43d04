// analyze loop --delay bounded:MIN:MAX: the loop as a switched linear system over every round trip of the range
// (lib/loop switched.hpp); the verdict (certified, not stable, undecided) with both bounds on the joint spectral
// radius, the worst periodic pattern found and, with --trace-out, that pattern as a simulate trace.
#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "analyze_loop_switched.hpp"
#include "options.hpp"
#include "render/table.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/number.hpp"
#include "wncs/core/text.hpp"
#include "wncs/loop/switched.hpp"

namespace wncs::cli {
namespace cmd_analyze_loop_switched_impl {  // this file's own names: the CLI's sources are compiled in batches
                                            // (WNCS_UNITY)
namespace {

using render::num;

/// A bound of bounded:MIN:MAX in seconds (unit suffixes accepted) as the loop's round trip in samples: a round
/// trip in ((d-1)T, dT] acts as d samples.
int bound_samples(const std::string& s, double T, std::string_view what) {
  const auto v = wncs::parse_duration(s);
  if (!v || !std::isfinite(*v))
    throw UsageError(
        fmt::format("--delay bounded: {} '{}' is not a duration (seconds, or with a unit: 130ms)", what, echo(s)));
  if (*v < 0) throw UsageError(fmt::format("--delay bounded: {} must be >= 0 s, got '{}'", what, echo(s)));
  const double d = std::ceil(*v / T - 1e-9);
  if (!(d <= 2000))
    throw UsageError(
        fmt::format("--delay bounded: {} '{}' is more than 2000 samples of T = {} s", what, echo(s), num(T)));
  return static_cast<int>(std::max(0.0, d));
}

std::string pattern_text(const std::vector<int>& d) {
  std::string o;
  for (int v : d) {
    if (!o.empty()) o += ' ';
    o += std::to_string(v);
  }
  return o;
}

/// The pattern as simulate's trace (docs/simulation.md: rows forward,backward in seconds, cycled per message):
/// each row a round trip of (d - 1/2) T split evenly, which the loop counts as d samples.
std::string trace_csv(const std::vector<int>& d, double T) {
  std::string o = "forward,backward\n";
  for (int v : d) {
    const double half = v == 0 ? 0.0 : 0.5 * (v - 0.5) * T;
    o += fmt::format("{},{}\n", num(half, 12), num(half, 12));
  }
  return o;
}

nlohmann::ordered_json result_json(const loop::SwitchedResult& r, double T) {
  nlohmann::ordered_json j;
  j["verdict"] = loop::verdict_name(r.verdict);
  j["jsr_lower"] = r.jsr_lower;
  j["jsr_upper"] = r.jsr_upper;
  j["worst_pattern"] = r.worst.d;
  std::vector<double> secs;
  for (int v : r.worst.d) secs.push_back(v * T);
  j["worst_pattern_s"] = secs;
  j["worst_pattern_radius"] = r.worst.radius;
  j["certificate"] = r.cert ? nlohmann::ordered_json{{"kind", r.cert->mode_dependent ? "mode-dependent" : "common"},
                                                     {"gamma", r.cert->gamma},
                                                     {"min_relative_eigenvalue", r.cert->min_eig}}
                            : nlohmann::ordered_json(nullptr);
  j["states"] = r.states;
  j["nodes"] = r.nodes;
  j["edges"] = r.edges;
  j["pattern_length"] = r.pattern_length;
  j["method"] = r.method;
  j["undecided_hint"] = r.undecided_hint.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.undecided_hint);
  return j;
}

std::string verdict_text(loop::Verdict v) {
  switch (v) {
    case loop::Verdict::certified: return "certified: stable for every admissible sequence";
    case loop::Verdict::not_stable: return "NOT STABLE: a periodic pattern grows";
    case loop::Verdict::undecided: return "undecided";
  }
  return "undecided";
}

}  // namespace
}  // namespace cmd_analyze_loop_switched_impl

int run_switched(const Parsed& parsed, const System& sys, const loop::LoopModel& model, const loop::LoopOptions& lo) {
  using namespace cmd_analyze_loop_switched_impl;
  const auto& vm = parsed.vm;
  const std::string spec = vm["delay"].as<std::string>();
  const std::string body = spec.substr(8);
  const auto colon = body.find(':');
  if (colon == std::string::npos || body.find(':', colon + 1) != std::string::npos)
    throw UsageError(fmt::format("--delay bounded:MIN:MAX (or bounded:MIN:auto), got '{}'", echo(spec)));
  const std::string smin = body.substr(0, colon), smax = body.substr(colon + 1);
  loop::SwitchedOptions so;
  so.dmin = bound_samples(smin, sys.T, "MIN");
  const bool autorange = smax == "auto";
  if (!autorange) {
    so.dmax = bound_samples(smax, sys.T, "MAX");
    if (so.dmax < so.dmin || wncs::parse_duration(smax).value() < wncs::parse_duration(smin).value())
      throw UsageError(fmt::format("--delay bounded: MAX must be >= MIN, got '{}'", echo(spec)));
  }
  if (vm.count("switching"))
    so.switching = usage_choice([&] { return loop::switching_from_name(vm["switching"].as<std::string>()); });
  const std::string pred = loop::predictor_name(lo.predictor);
  const bool has_series = lo.predictor == loop::Predictor::csp || lo.predictor == loop::Predictor::asp;
  const std::string what =
      fmt::format("{} with predictor {}{}", sys.source, pred, has_series ? " (" + lo.series + ")" : "");
  if (autorange) {
    if (vm.count("trace-out")) throw UsageError("--trace-out applies to --delay bounded:MIN:MAX, not to auto");
    int limit = so.dmin + 60;
    if (vm.count("search-max")) {
      limit = vm["search-max"].as<int>();
      check_flag_value(OptionType::integer, Range::closed(0, 2000), limit, "--search-max");
      if (limit < so.dmin) throw UsageError("--search-max must be >= MIN in samples");
    }
    const loop::RangeSearch rs = loop::search_range(model, so, limit);
    if (rs.steps.empty()) throw InputError(fmt::format("--delay bounded:{}:auto: {}", smin, rs.stop_reason));
    auto opt_int = [](const std::optional<int>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
    auto opt_s = [&](const std::optional<int>& v) { return v ? nlohmann::json(*v * sys.T) : nlohmann::json(nullptr); };
    if (parsed.format == Format::json) {
      nlohmann::ordered_json j;
      j["predictor"] = pred;
      j["series"] = has_series ? nlohmann::json(lo.series) : nlohmann::json(nullptr);
      j["switching"] = loop::switching_name(so.switching);
      j["T"] = sys.T;
      j["min_samples"] = so.dmin;
      j["certified_max_samples"] = opt_int(rs.certified_max);
      j["certified_max"] = opt_s(rs.certified_max);
      j["unstable_min_samples"] = opt_int(rs.unstable_min);
      j["unstable_min"] = opt_s(rs.unstable_min);
      j["limited"] = rs.limited;
      j["stop_reason"] = rs.stop_reason.empty() ? nlohmann::json(nullptr) : nlohmann::json(rs.stop_reason);
      j["steps"] = nlohmann::json::array();
      for (const auto& [dmax, r] : rs.steps) {
        auto e = result_json(r, sys.T);
        e["max_samples"] = dmax;
        j["steps"].push_back(e);
      }
      std::cout << j.dump(2) << "\n";
      return 0;
    }
    if (parsed.format == Format::csv) {
      std::vector<std::vector<std::string>> rows;
      for (const auto& [dmax, r] : rs.steps)
        rows.push_back({std::to_string(so.dmin), std::to_string(dmax), num(dmax * sys.T, 10),
                        loop::verdict_name(r.verdict), num(r.jsr_lower, 12), num(r.jsr_upper, 12)});
      render::print_csv(std::cout, {"min_samples", "max_samples", "max_s", "verdict", "jsr_lower", "jsr_upper"}, rows);
      return 0;
    }
    std::cout << fmt::format("Largest certified round-trip range from {} samples ({} s) of {}, {} switching\n", so.dmin,
                             num(so.dmin * sys.T), what, loop::switching_name(so.switching));
    render::Table t({"MAX [samples]", "MAX [s]", "verdict", "JSR lower", "JSR upper", "worst pattern"});
    for (const auto& [dmax, r] : rs.steps)
      t.add({std::to_string(dmax), num(dmax * sys.T, 6), loop::verdict_name(r.verdict), num(r.jsr_lower, 8),
             num(r.jsr_upper, 8), pattern_text(r.worst.d)});
    t.print(std::cout);
    std::cout << "\n"
              << (rs.certified_max ? fmt::format("largest certified MAX: {} samples = {} s", *rs.certified_max,
                                                 num(*rs.certified_max * sys.T, 6))
                                   : std::string("no MAX certified"))
              << "\n"
              << (rs.unstable_min ? fmt::format("smallest MAX with a counterexample: {} samples = {} s",
                                                *rs.unstable_min, num(*rs.unstable_min * sys.T, 6))
                                  : fmt::format("no counterexample found ({})", rs.stop_reason))
              << "\n";
    return 0;
  }

  const loop::SwitchedResult r = loop::analyze_switched(model, so);
  std::optional<std::string> trace_path;
  if (vm.count("trace-out")) {
    if (r.verdict != loop::Verdict::not_stable)
      throw InputError(fmt::format(
          "--trace-out: no counterexample to write (verdict {}; the worst pattern found, {}, decays at rate {})",
          loop::verdict_name(r.verdict), pattern_text(r.worst.d), num(r.jsr_lower, 8)));
    trace_path = vm["trace-out"].as<std::string>();
    write_file_atomic(*trace_path, trace_csv(r.worst.d, sys.T));
  }
  if (parsed.format == Format::json) {
    nlohmann::ordered_json j;
    j["predictor"] = pred;
    j["series"] = has_series ? nlohmann::json(lo.series) : nlohmann::json(nullptr);
    j["switching"] = loop::switching_name(so.switching);
    j["T"] = sys.T;
    j["round_trip"] = {
        {"min_samples", so.dmin}, {"max_samples", so.dmax}, {"min", so.dmin * sys.T}, {"max", so.dmax * sys.T}};
    auto body_j = result_json(r, sys.T);
    for (auto it = body_j.begin(); it != body_j.end(); ++it) j[it.key()] = it.value();
    j["trace_file"] = trace_path ? nlohmann::json(*trace_path) : nlohmann::json(nullptr);
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  if (parsed.format == Format::csv) {
    render::print_csv(
        std::cout, {"verdict", "jsr_lower", "jsr_upper", "worst_pattern_samples"},
        {{loop::verdict_name(r.verdict), num(r.jsr_lower, 12), num(r.jsr_upper, 12), pattern_text(r.worst.d)}});
    return 0;
  }
  std::cout << fmt::format("Worst case of {} over every round trip of {} to {} samples ({} to {} s), {} switching\n",
                           what, so.dmin, so.dmax, num(so.dmin * sys.T), num(so.dmax * sys.T),
                           loop::switching_name(so.switching));
  std::cout << fmt::format("model: {}\n\n", r.method);
  render::Table t({"quantity", "value"});
  t.add({"verdict", verdict_text(r.verdict)});
  t.add({"JSR lower bound (worst pattern found)", num(r.jsr_lower, 8)});
  t.add({r.cert ? "JSR upper bound (verified Lyapunov function)" : "JSR upper bound (largest induced 2-norm)",
         num(r.jsr_upper, 8)});
  t.add({"worst pattern [samples]", pattern_text(r.worst.d)});
  t.add({"  its product's spectral radius", num(r.worst.radius, 8)});
  if (r.cert)
    t.add({"Lyapunov function",
           fmt::format("{} P, smallest LMI eigenvalue {} of its scale",
                       r.cert->mode_dependent ? "mode-dependent" : "common", num(r.cert->min_eig, 3))});
  t.print(std::cout);
  if (trace_path)
    std::cout << fmt::format("\ncounterexample written to {} (replay: wncs simulate --delay trace:{})\n",
                             echo(*trace_path), echo(*trace_path));
  if (r.verdict == loop::Verdict::undecided) std::cout << fmt::format("\nundecided: {}\n", r.undecided_hint);
  return 0;
}

}  // namespace wncs::cli
