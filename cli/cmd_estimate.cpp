// wncs estimate: replay a logged controller event trace through the runtime's delay estimator
// (section 3.1, eq. (4), Table 1). Parses its options and calls sim::replay_estimator.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "render/table.hpp"
#include "wncs/core/system.hpp"
#include "wncs/core/text.hpp"
#include "wncs/sim/estimate.hpp"

namespace wncs::cli {

int cmd_estimate(const Args& args) {
  po::options_description desc("Options");
  desc.add_options()("log", po::value<std::string>()->value_name("LOG.csv"),
                     "the event log (CSV header t,event,seq or t_ms,event,seq)")(
      "T", po::value<std::string>()->value_name("SECONDS"),
      "sampling period, seconds or with a unit (20ms) (default: [sampling] T of the system, 0.02 s)")(
      "tm-initial", po::value<std::string>()->value_name("SECONDS"),
      "t_m before the first measurement, seconds or with a unit (default: 0, as Table 1)")(
      "time-unit", po::value<std::string>()->value_name("s|ms"),
      "unit of a bare 't' column (default: s); a 't_ms' or 't_s' header names its own unit")(
      "allow-implausible", "proceed (with a warning) when the ticks are 100 times more or less than T apart");
  po::positional_options_description pos;
  pos.add("log", 1);
  auto parsed =
      parse(args, desc, "LOG.csv [OPTIONS]",
            "Replay a logged event trace through the delay estimator of the embedded controller (the\n"
            "lib/runtime C code, section 3.1 and eq. (4)). LOG.csv has the header t_ms,event,seq (t in ms,\n"
            "as `wncs simulate --events` and `wncs capture` write it) or t,event,seq / t_s,event,seq (t in\n"
            "seconds; --time-unit ms reads a bare t column as ms); event send (a drive left the controller),\n"
            "recv (a feedback arrived) or tick (a sampling instant), seq the message a send or recv concerns\n"
            "(for recv: the drive the plant had applied; empty = none). At every tick the rules give t_m:\n"
            "vacant sampling (no matched arrival: previous t_m + T), normal transmission / delayed\n"
            "transmission (one arrival: its RTT, below / at least T), message rejection (several: the most\n"
            "recent arrival's RTT). Matching by seq survives loss, duplication and reordering. The runtime\n"
            "counts microseconds. Output per tick, in seconds: t_s, tm_s, rule, matched, unmatched,\n"
            "duplicates (JSON: T_s and ticks [{t_s, tm_s, ...}]).\n"
            "Plausibility: ticks 100 times more or less than T apart (a log in ms read as seconds, or --T\n"
            "typed in ms) are an error (exit 1); --allow-implausible turns it into a warning.",
            "  wncs estimate examples/table1-trace.csv             # reproduces Table 1's t_m column\n"
            "  wncs estimate examples/table1-trace.csv --format json\n"
            "  wncs estimate old-log.csv --time-unit ms --T 20ms   # a log whose bare t column is in ms\n"
            "  wncs simulate --scenario fig12 --events log.csv && wncs estimate log.csv --format csv\n",
            true, &pos);
  if (!parsed) return 0;
  const auto& vm = parsed->vm;
  if (!vm.count("log")) throw UsageError("missing LOG.csv (see --help)");
  const Config cfg = load_config(*parsed);
  const System sys = system_from_config(cfg);
  const double T = vm.count("T") ? parse_duration(vm["T"].as<std::string>(), "--T") : sys.T;
  if (!(T > 0 && T <= 60)) throw InputError(fmt::format("--T must be in (0, 60] s, got {:g} s", T));
  const double tm0 = vm.count("tm-initial") ? parse_duration(vm["tm-initial"].as<std::string>(), "--tm-initial") : 0.0;
  if (!(tm0 >= 0 && tm0 <= 3600)) throw InputError(fmt::format("--tm-initial must be in [0, 3600] s, got {:g} s", tm0));
  std::optional<sim::TimeUnit> unit;
  if (vm.count("time-unit"))
    unit = usage_choice([&] { return sim::time_unit_from_name(vm["time-unit"].as<std::string>()); });
  const std::string path = vm["log"].as<std::string>();
  const sim::EventLog log = sim::read_event_log(path, unit);
  if (auto odd = sim::check_tick_spacing(log, T)) {
    if (!vm.count("allow-implausible"))
      throw InputError(fmt::format("{}: {}; --allow-implausible proceeds anyway", echo(path), *odd));
    std::cerr << "warning: " << echo(path) << ": " << *odd << "\n";
  }
  const auto ticks = sim::replay_estimator(log.events, T, tm0);
  using render::num;
  if (parsed->format == Format::json) {
    nlohmann::ordered_json j;
    j["T_s"] = T;
    j["ticks"] = nlohmann::ordered_json::array();
    for (const auto& t : ticks)
      j["ticks"].push_back({{"t_s", t.t},
                            {"tm_s", t.tm},
                            {"rule", t.rule},
                            {"matched", t.matched},
                            {"unmatched", t.unmatched},
                            {"duplicates", t.duplicates}});
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::vector<std::vector<std::string>> rows;
  for (const auto& t : ticks)
    rows.push_back({num(t.t, 10), num(t.tm, 10), t.rule, std::to_string(t.matched), std::to_string(t.unmatched),
                    std::to_string(t.duplicates)});
  std::vector<std::string> head{"t_s", "tm_s", "rule", "matched", "unmatched", "duplicates"};
  if (parsed->format == Format::csv) {
    render::print_csv(std::cout, head, rows);
    return 0;
  }
  render::Table tab({"t [s]", "tm [s]", "rule", "matched", "unmatched", "duplicates"});
  for (auto& r : rows) tab.add(r);
  tab.print(std::cout);
  return 0;
}

}  // namespace wncs::cli
