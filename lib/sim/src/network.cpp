#include "wncs/sim/network.hpp"

#include <fmt/format.h>

#include <cmath>

namespace wncs::sim {

std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

Network::Network(const NetworkOptions& opt, std::uint64_t seed) : opt_(opt) {
  fwd_.rng.seed(mix_seed(seed, 0xF0));
  bwd_.rng.seed(mix_seed(seed, 0xB0));
  fwd_copy_.seed(mix_seed(seed, 0xF1));
  bwd_copy_.seed(mix_seed(seed, 0xB1));
}

namespace {
// Uniform in [0, 1) from the top 53 bits: identical on every standard library (unlike the distributions).
double unit(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }
}  // namespace

double Network::draw(Direction& d, const std::vector<double>& trace) {
  if (opt_.loss > 0 && unit(d.rng) < opt_.loss) return -1.0;
  switch (opt_.model) {
    case DelayModel::constant: return 0.5 * opt_.rtt_min;
    case DelayModel::uniform: return 0.5 * (opt_.rtt_min + (opt_.rtt_max - opt_.rtt_min) * unit(d.rng));
    case DelayModel::bursty: {
      double u = unit(d.rng);
      d.bad = d.bad ? !(u < opt_.p_bad_to_good) : (u < opt_.p_good_to_bad);
      double lo = d.bad ? opt_.rtt_max : opt_.rtt_min, hi = d.bad ? opt_.burst_max : opt_.rtt_max;
      return 0.5 * (lo + (hi - lo) * unit(d.rng));
    }
    case DelayModel::trace: {
      double v = trace[d.index % trace.size()];
      ++d.index;
      return v;
    }
  }
  return 0.0;
}

double Network::forward() { return draw(fwd_, opt_.trace_forward); }
double Network::backward() { return draw(bwd_, opt_.trace_backward); }

double Network::copy(std::mt19937_64& rng, double delay) {
  if (!(opt_.duplicate > 0) || delay < 0 || !(unit(rng) < opt_.duplicate)) return -1.0;
  double other = delay;
  if (opt_.model == DelayModel::uniform || opt_.model == DelayModel::bursty)
    other = 0.5 * (opt_.rtt_min + (opt_.rtt_max - opt_.rtt_min) * unit(rng));
  return std::max(delay, other);
}
double Network::forward_copy(double delay) { return copy(fwd_copy_, delay); }
double Network::backward_copy(double delay) { return copy(bwd_copy_, delay); }

}  // namespace wncs::sim
