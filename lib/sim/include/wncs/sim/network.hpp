#pragma once
/// @file network.hpp
/// The network of Fig. 6 (the intermediate node AB3) in software: a forward delay t1 (controller -> plant)
/// and a backward delay t2 (plant -> controller) drawn per message from the design's network model
/// (wncs/design/network.hpp), independent packet loss, and reordering as the delays imply (section 3).
/// Seeded and reproducible.
#include <cstdint>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "wncs/design/network.hpp"

namespace wncs::sim {

// The network model (DelayModel, NetworkOptions, parse_delay_spec, validate, describe) is part of the
// design (lib/design); these names keep sim::NetworkOptions etc. working.
using design::DelayModel;
using design::describe;
using design::NetworkOptions;
using design::parse_delay_spec;
using design::validate;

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
