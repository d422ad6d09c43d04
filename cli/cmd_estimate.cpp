// wncs estimate: replay a logged controller event trace through the runtime's delay estimator
// (section 3.1, eq. (4), Table 1). Parses its options and calls sim::replay_estimator.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "options.hpp"
#include "render/table.hpp"
#include "wncs/core/system.hpp"
#include "wncs/core/text.hpp"
#include "wncs/sim/estimate.hpp"
#include "wncs/sim/options.hpp"

namespace wncs::cli {

namespace {

constexpr const char* kDescription =
    "Replay a logged event trace through the delay estimator of the embedded controller (the\n"
    "lib/runtime C code, section 3.1 and eq. (4)). LOG.csv has the header t_ms,event,seq (t in ms,\n"
    "as `wncs simulate --events` and `wncs capture` write it) or t,event,seq / t_s,event,seq (t in\n"
    "seconds; --time-unit ms reads a bare t column as ms); event send (a drive left the controller),\n"
    "recv (a feedback arrived) or tick (a sampling instant), seq the message a send or recv concerns\n"
    "(for recv: the drive the plant had applied; empty = none). At every tick the rules give t_m:\n"
    "vacant sampling (no matched arrival: previous t_m + T), normal transmission / delayed\n"
    "transmission (one arrival: its RTT, below / at least T), message rejection (several: the most\n"
    "recent arrival's RTT). Matching by seq survives loss, duplication and reordering. The runtime\n"
    "counts microseconds in 32 bits (they wrap every 71.6 min): a longer log is read whole, its times\n"
    "past the wrap or restarting from 0 there (unwrapped). Output per tick, in seconds: t_s, tm_s,\n"
    "rule, matched, unmatched, duplicates (JSON: T_s and ticks [{t_s, tm_s, ...}]).\n"
    "Plausibility: ticks 100 times more or less than T apart (a log in ms read as seconds, or --T\n"
    "typed in ms) are an error (exit 1); --allow-implausible turns it into a warning.";

constexpr const char* kExamples =
    "  wncs estimate examples/table1-trace.csv             # reproduces Table 1's t_m column\n"
    "  wncs estimate examples/table1-trace.csv --format json\n"
    "  wncs estimate old-log.csv --time-unit ms --T 20ms   # a log whose bare t column is in ms\n"
    "  wncs simulate --scenario fig12 --events log.csv && wncs estimate log.csv --format csv\n";

/// What the command line asks for: the log, the replay's settings, the output format.
struct Request {
  std::string path;
  sim::ReplayOptions o;
  bool allow_implausible = false;
  Format format = Format::table;
};

/// The flags (replay_option_table, lib/sim options.hpp): T from [sampling] T of the system unless --T.
std::optional<Request> parse_request(const Args& args) {
  po::options_description desc("Options");
  desc.add_options()("log", po::value<std::string>()->value_name("LOG.csv"),
                     "the event log (CSV header t,event,seq or t_ms,event,seq)");
  add_flags(desc, sim::replay_option_table(), "T", "time-unit");
  desc.add_options()("allow-implausible",
                     "proceed (with a warning) when the ticks are 100 times more or less than T apart");
  po::positional_options_description pos;
  pos.add("log", 1);
  auto parsed = parse(args, desc, "LOG.csv [OPTIONS]", kDescription, kExamples, true, &pos);
  if (!parsed) return std::nullopt;
  const auto& vm = parsed->vm;
  if (!vm.count("log")) throw UsageError("missing LOG.csv (see --help)");
  Request q{vm["log"].as<std::string>(), {}, vm.count("allow-implausible") > 0, parsed->format};
  q.o.T = system_from_config(load_config(*parsed)).T;
  apply_flags(vm, sim::replay_option_table(), q.o);
  return q;
}

/// Ticks 100 times more or less than T apart: an error unless --allow-implausible, then a warning.
void check_spacing(const Request& q, const sim::EventLog& log) {
  if (auto odd = sim::check_tick_spacing(log, q.o.T)) {
    if (!q.allow_implausible)
      throw InputError(fmt::format("{}: {}; --allow-implausible proceeds anyway", echo(q.path), *odd));
    std::cerr << "warning: " << echo(q.path) << ": " << *odd << "\n";
  }
}

/// The ticks as JSON ({T_s, ticks: [...]}), CSV or a table.
void print_ticks(std::ostream& os, const Request& q, const std::vector<sim::TickEstimate>& ticks) {
  using render::num;
  if (q.format == Format::json) {
    nlohmann::ordered_json j;
    j["T_s"] = q.o.T;
    j["ticks"] = nlohmann::ordered_json::array();
    for (const auto& t : ticks)
      j["ticks"].push_back({{"t_s", t.t},
                            {"tm_s", t.tm},
                            {"rule", t.rule},
                            {"matched", t.matched},
                            {"unmatched", t.unmatched},
                            {"duplicates", t.duplicates}});
    os << j.dump(2) << "\n";
    return;
  }
  std::vector<std::vector<std::string>> rows;
  for (const auto& t : ticks)
    rows.push_back({num(t.t, 10), num(t.tm, 10), t.rule, std::to_string(t.matched), std::to_string(t.unmatched),
                    std::to_string(t.duplicates)});
  if (q.format == Format::csv) {
    render::print_csv(os, {"t_s", "tm_s", "rule", "matched", "unmatched", "duplicates"}, rows);
    return;
  }
  render::Table tab({"t [s]", "tm [s]", "rule", "matched", "unmatched", "duplicates"});
  for (auto& r : rows) tab.add(r);
  tab.print(os);
}

}  // namespace

int cmd_estimate(const Args& args) {
  const std::optional<Request> q = parse_request(args);
  if (!q) return 0;
  const sim::EventLog log = sim::read_event_log(q->path, q->o.unit);
  check_spacing(*q, log);
  print_ticks(std::cout, *q, sim::replay_estimator(log.events, q->o.T, q->o.tm_initial));
  return 0;
}

}  // namespace wncs::cli
