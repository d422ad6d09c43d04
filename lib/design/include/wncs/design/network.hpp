#pragma once
/// @file network.hpp
/// The network model of a design (Fig. 6, the intermediate node AB3): how the forward delay t1
/// (controller -> plant) and the backward delay t2 (plant -> controller) are distributed, the loss and
/// duplicate probabilities, and the delay spec syntax of --delay / [sim] delay. A value type: the
/// seeded random source that draws from it is sim::Network (lib/sim), the board that emulates it is the
/// relay node (lib/codegen).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace wncs::design {

enum class DelayModel {
  constant,  ///< t1 = t2 = rtt/2 for every message
  uniform,   ///< t1, t2 independent, each uniform on [rtt_min/2, rtt_max/2]: RTT t1 + t2 in [rtt_min, rtt_max]
  bursty,    ///< Gilbert-Elliott per direction: good state as uniform, bad state uniform on [rtt_max/2, burst_max/2]
  trace      ///< per-message delays from a recorded file (columns forward,backward in s), cycled
};

/// Network options (CLI --delay / --loss; system file [sim] delay / loss). Defaults: fig10's range.
struct NetworkOptions {
  DelayModel model = DelayModel::uniform;
  double rtt_min = 0.03;        ///< s, >= 0 (constant: the RTT)
  double rtt_max = 0.13;        ///< s, >= rtt_min
  double burst_max = 0.8;       ///< s, bursty: RTT bound in the bad state, >= rtt_max
  double p_good_to_bad = 0.02;  ///< bursty: per-message probability of entering a burst, [0, 1]
  double p_bad_to_good = 0.2;   ///< bursty: per-message probability of leaving it, (0, 1]
  double loss = 0.0;            ///< per-message loss probability in each direction, [0, 1]
  double duplicate = 0.0;       ///< per-message probability, each direction, that a second copy arrives too, [0, 1]
  std::vector<double> trace_forward, trace_backward;  ///< trace model: delays [s], >= 0, same length
  std::string trace_source;                           ///< file name, for messages
};

/// Parse a delay spec: "uniform:MIN:MAX", "constant:RTT", "bursty:MIN:MAX:BURST_MAX" (seconds, RTT
/// bounds) or "trace:FILE" (CSV with header forward,backward, seconds). Keeps opt.loss. Throws InputError
/// naming `what` for a malformed spec, a negative delay, min > max, or an unreadable trace.
NetworkOptions parse_delay_spec(std::string_view spec, NetworkOptions opt = {}, std::string_view what = "--delay");
/// Validate every field (ranges above); throws InputError naming the field.
void validate(const NetworkOptions& opt);
/// Plausibility: a smallest round trip of 1000 or more sampling periods T and 100 or more times
/// the plant's slowest time constant `slowest_tc` [s] (0: none known) is milliseconds typed as seconds
/// (uniform:30:130 for 30..130 ms). Returns a one-line description, or nullopt when plausible. Trace
/// delays: their smallest round trip forward + backward.
std::optional<std::string> implausible_delays(const NetworkOptions& opt, double T, double slowest_tc);
/// "uniform:0.03:0.13" etc., for reports.
std::string describe(const NetworkOptions& opt);

}  // namespace wncs::design
