#pragma once
/// @file network.hpp
/// The network of Fig. 6 (the intermediate node AB3): a forward delay t1 (controller -> plant) and a
/// backward delay t2 (plant -> controller) drawn per message, independent packet loss, and reordering
/// as the delays imply (section 3). Seeded and reproducible.
#include <cstdint>
#include <random>
#include <string>
#include <string_view>
#include <vector>

namespace wncs::sim {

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
  std::string trace_source;     ///< file name, for messages
};

/// Parse a delay spec: "uniform:MIN:MAX", "constant:RTT", "bursty:MIN:MAX:BURST_MAX" (seconds, RTT
/// bounds) or "trace:FILE" (CSV with header forward,backward, seconds). Keeps opt.loss. Throws InputError
/// naming `what` for a malformed spec, a negative delay, min > max, or an unreadable trace.
NetworkOptions parse_delay_spec(std::string_view spec, NetworkOptions opt = {}, std::string_view what = "--delay");
/// Validate every field (ranges above); throws InputError naming the field.
void validate(const NetworkOptions& opt);
/// "uniform:0.03:0.13" etc., for reports.
std::string describe(const NetworkOptions& opt);

/// A seeded delay/loss source for one run. One independent stream per direction.
class Network {
 public:
  Network(const NetworkOptions& opt, std::uint64_t seed);
  /// Delay of the next controller -> plant message [s]; negative means the message is lost.
  double forward();
  /// Delay of the next plant -> controller message [s]; negative means lost.
  double backward();
  /// After forward() / backward() gave a message the delay `delay` (>= 0): the delay of a duplicate copy
  /// of it, or a negative value when the network does not duplicate it (probability `duplicate`). The
  /// copy is never earlier than the original: max(delay, an independent draw of the same model; the
  /// original's delay for constant and trace). Draws come from streams of their own, so the delays and
  /// losses of a run do not change with `duplicate`.
  double forward_copy(double delay);
  double backward_copy(double delay);

 private:
  struct Direction {
    std::mt19937_64 rng;
    bool bad = false;
    std::size_t index = 0;
  };
  double draw(Direction& d, const std::vector<double>& trace);
  double copy(std::mt19937_64& rng, double delay);
  NetworkOptions opt_;
  Direction fwd_, bwd_;
  std::mt19937_64 fwd_copy_, bwd_copy_;
};

/// A 64-bit mixer (splitmix64): derives independent run seeds from (seed, run index).
std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t index);

}  // namespace wncs::sim
