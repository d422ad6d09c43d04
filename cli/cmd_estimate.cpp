// wncs estimate: replay a logged controller event trace through the runtime's delay estimator
// (section 3.1, eq. (4), Table 1). Parses its options and calls sim::replay_estimator.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "render/table.hpp"
#include "wncs/core/system.hpp"
#include "wncs/sim/estimate.hpp"

namespace wncs::cli {

int cmd_estimate(const Args& args) {
  po::options_description desc("Options");
  desc.add_options()("log", po::value<std::string>()->value_name("LOG.csv"), "the event log (CSV header t,event,seq)")(
      "T", po::value<std::string>()->value_name("MS"), "sampling period in ms (default: [sampling] T of the system, 20 ms)")(
      "tm-initial", po::value<std::string>()->value_name("MS"), "t_m before the first measurement, ms (default: 0, as Table 1)");
  po::positional_options_description pos;
  pos.add("log", 1);
  auto parsed = parse(args, desc, "LOG.csv [OPTIONS]",
                      "Replay a logged event trace through the delay estimator of the embedded controller (the\n"
                      "lib/runtime C code, section 3.1 and eq. (4)). LOG.csv has the header t,event,seq: t in ms,\n"
                      "event send (a drive left the controller), recv (a feedback arrived) or tick (a sampling\n"
                      "instant), seq the message a send or recv concerns (for recv: the drive the plant had applied;\n"
                      "empty = none). At every tick the rules give t_m: vacant sampling (no matched arrival: previous\n"
                      "t_m + T), normal transmission / delayed transmission (one arrival: its RTT, below / at least\n"
                      "T), message rejection (several: the most recent arrival's RTT). Matching by seq survives loss,\n"
                      "duplication and reordering. Output per tick: t, tm (ms), rule.",
                      "  wncs estimate examples/table1-trace.csv             # reproduces Table 1's t_m column\n"
                      "  wncs estimate examples/table1-trace.csv --format json\n"
                      "  wncs simulate --scenario fig12 --events log.csv && wncs estimate log.csv --format csv\n",
                      true, &pos);
  if (!parsed) return 0;
  const auto& vm = parsed->vm;
  if (!vm.count("log")) throw UsageError("missing LOG.csv (see --help)");
  const Config cfg = load_config(*parsed);
  const System sys = system_from_config(cfg);
  double T_ms = vm.count("T") ? parse_number(vm["T"].as<std::string>(), "--T") : sys.T * 1000.0;
  double tm0 = vm.count("tm-initial") ? parse_number(vm["tm-initial"].as<std::string>(), "--tm-initial") : 0.0;
  const auto ticks = sim::replay_estimator(sim::read_event_log(vm["log"].as<std::string>()), T_ms, tm0);
  using render::num;
  if (parsed->format == Format::json) {
    nlohmann::ordered_json j;
    j["T_ms"] = T_ms;
    j["ticks"] = nlohmann::ordered_json::array();
    for (const auto& t : ticks)
      j["ticks"].push_back({{"t", t.t_ms}, {"tm", t.tm_ms}, {"rule", t.rule}, {"matched", t.matched},
                            {"unmatched", t.unmatched}, {"duplicates", t.duplicates}});
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::vector<std::vector<std::string>> rows;
  for (const auto& t : ticks)
    rows.push_back({num(t.t_ms, 10), num(t.tm_ms, 10), t.rule, std::to_string(t.matched), std::to_string(t.unmatched),
                    std::to_string(t.duplicates)});
  std::vector<std::string> head{"t", "tm", "rule", "matched", "unmatched", "duplicates"};
  if (parsed->format == Format::csv) {
    render::print_csv(std::cout, head, rows);
    return 0;
  }
  render::Table tab({"t [ms]", "tm [ms]", "rule", "matched", "unmatched", "duplicates"});
  for (auto& r : rows) tab.add(r);
  tab.print(std::cout);
  return 0;
}

}  // namespace wncs::cli
