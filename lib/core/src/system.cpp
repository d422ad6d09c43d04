#include "wncs/core/system.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "wncs/core/error.hpp"
#include "wncs/core/plant_output.hpp"
#include "wncs/core/sampling.hpp"
#include "wncs/core/state_space.hpp"

namespace wncs {

namespace {
Poly read_poly(const Config& cfg, std::string_view key, const Poly& fallback) {
  auto v = cfg.numbers(key);
  if (!v) return fallback;
  if (v->empty()) cfg.fail(key, "must have at least one coefficient");
  Poly p = Poly::from_descending(*v);
  if (p.is_zero()) cfg.fail(key, "must not be the zero polynomial");
  return p;
}

// A vector written flat ([1, 0]) or as a one-column/one-row matrix ([[1], [0]] or [[1, 0]]).
std::vector<double> read_vector(const Config& cfg, std::string_view key) {
  try {
    if (auto v = cfg.numbers(key)) return *v;
  } catch (const InputError&) {
  }
  auto m = cfg.matrix(key);
  std::vector<double> out;
  if (m && m->size() == 1) return m->front();
  if (m)
    for (const auto& row : *m) {
      if (row.size() != 1) cfg.fail(key, "must be a vector: [1, 0], a column [[1], [0]] or a row [[1, 0]]");
      out.push_back(row[0]);
    }
  return out;
}

// [plant] A, B, C, D (SISO state space), converted exactly to num/den (wncs/core/state_space.hpp).
TransferFunction read_state_space(const Config& cfg) {
  if (cfg.has("plant.num") || cfg.has("plant.den"))
    cfg.fail("plant.A", "state space (A, B, C, D) and transfer function (num, den) are exclusive: give one form");
  for (const char* k : {"plant.A", "plant.B", "plant.C"})
    if (!cfg.has(k)) cfg.fail(k, "is required with plant.A, plant.B, plant.C (state space); D defaults to 0");
  StateSpace ss;
  ss.A = *cfg.matrix("plant.A");
  if (ss.A.empty()) cfg.fail("plant.A", "must have at least one state");
  ss.B = read_vector(cfg, "plant.B");
  ss.C = read_vector(cfg, "plant.C");
  ss.D = cfg.number("plant.D", 0.0, Range::any());
  const std::size_t n = ss.A.size();
  // The order bound (kMaxOrder below) before the exact conversion, which is what took minutes for 200 states.
  if (n > 20) cfg.fail("plant.A", fmt::format("has {} states: a plant of order {}; at most 20 is supported", n, n));
  if (ss.A.front().size() != n) cfg.fail("plant.A", fmt::format("must be square, got {} x {}", n, ss.A.front().size()));
  if (ss.B.size() != n)
    cfg.fail("plant.B", fmt::format("must have {} entries (one per state of A), got {}", n, ss.B.size()));
  if (ss.C.size() != n)
    cfg.fail("plant.C", fmt::format("must have {} entries (one per state of A), got {}", n, ss.C.size()));
  TransferFunction tf;
  try {
    tf = ss_to_tf(ss);
  } catch (const InputError& e) {
    cfg.fail("plant.A", e.what());
  }
  if (tf.num.is_zero()) cfg.fail("plant.C", "gives the zero transfer function (C (sI - A)^-1 B + D = 0)");
  return tf;
}
}  // namespace

namespace {
/// Longest duration a key may hold (dead time, sampling period): one day.
constexpr double kMaxDuration = 86400.0;
/// Highest plant order: the commands' dense algorithms (collocation, Faddeev-LeVerrier, roots) are
/// meant for small models; order 200 ran for hours.
constexpr int kMaxOrder = 20;

/// An ill-conditioned plant gives answers that are wrong without a word (den = [1e-20, 1, 3.888]
/// has a spurious pole at -1e20 whose ZOH overflows): refuse it with the reason.
void check_conditioning(const Config& cfg, const TransferFunction& tf) {
  const char* key = cfg.has("plant.A") ? "plant.A" : "plant.den";
  if (tf.den.degree() > kMaxOrder)
    cfg.fail(key, fmt::format("gives a plant of order {}; at most {} is supported", tf.den.degree(), kMaxOrder));
  double biggest = 0, all = 0;
  for (double c : tf.den.c) biggest = std::max(biggest, std::abs(c));
  all = biggest;
  for (double c : tf.num.c) all = std::max(all, std::abs(c));
  if (!std::isfinite(all) || all > 1e150)
    cfg.fail(key, "has coefficients so large that the computations overflow; rescale the plant");
  const std::size_t n = tf.den.c.size();
  if (n >= 2 && std::abs(tf.den.lead()) < 1e-12 * biggest)
    cfg.fail(key, fmt::format("has a negligible leading coefficient ({:.3g} against {:.3g}): the plant is "
                              "ill-conditioned (a spurious pole near {:.3g} 1/s); drop the term or rescale",
                              tf.den.lead(), biggest, -tf.den.c[n - 2] / tf.den.lead()));
}
}  // namespace

System system_from_config(const Config& cfg, bool allow_biproper) {
  // Every top-level table a module reads; anything else is a typo worth reporting.
  cfg.require_known_tables({"plant", "sampling", "controller", "dde", "network", "approx", "predictor", "sim", "sysid",
                            "codegen", "estimator"});
  cfg.require_known_keys("plant", {"num", "den", "dead_time", "A", "B", "C", "D", "output", "unit"});
  cfg.require_known_keys("sampling", {"T"});
  cfg.require_known_keys("controller", {"kp", "ki", "i_thres", "drive_min", "drive_max", "setpoint"});
  cfg.require_known_keys("approx", {"series"});
  // [network] and [estimator] are read by no command (the network and the estimator are set in [sim]):
  // a key there would be ignored without a word, so it is an error.
  for (const char* t : {"network", "estimator"})
    for (const auto& k : cfg.keys(t))
      cfg.fail(std::string(t) + "." + k, fmt::format("is not read by any command: [{}] holds no keys; the network "
                                                     "delay, loss and the t_m estimator are set in [sim] (delay, "
                                                     "loss, duplicate, tm_min, tm_max, tm_initial)",
                                                     t));

  System s;
  s.source = cfg.source();
  if (cfg.has("plant.A") || cfg.has("plant.B") || cfg.has("plant.C") || cfg.has("plant.D")) {
    s.plant.tf = read_state_space(cfg);
  } else {
    s.plant.tf.num = read_poly(cfg, "plant.num", Poly{4.159});
    s.plant.tf.den = read_poly(cfg, "plant.den", Poly{3.888, 1.0});
  }
  if (allow_biproper && !s.plant.tf.proper())
    cfg.fail(cfg.has("plant.den") ? "plant.den" : "plant.A",
             fmt::format("must give a proper plant (deg num <= deg den), got degrees {} (den) and {} (num)",
                         s.plant.tf.den.degree(), s.plant.tf.num.degree()));
  if (!allow_biproper && !s.plant.tf.strictly_proper()) {
    if (cfg.has("plant.D"))
      cfg.fail("plant.D",
               "must be 0 here: this command needs a strictly proper plant (only `discretize plant` "
               "takes a direct feed-through)");
    cfg.fail("plant.den", fmt::format("must have a higher degree than plant.num (a strictly proper plant), got "
                                      "degrees {} and {}",
                                      s.plant.tf.den.degree(), s.plant.tf.num.degree()));
  }
  check_conditioning(cfg, s.plant.tf);
  s.plant.dead_time = cfg.duration("plant.dead_time", 0.0, Range::closed(0.0, kMaxDuration));
  (void)plant_output_from_config(cfg);  // [plant] output and unit checked here too, as every key of the table
  s.T = cfg.duration("sampling.T", 0.02, sampling_period_range());
  PiController& pi = s.pi;
  pi.kp = cfg.number("controller.kp", pi.kp, Range::any());
  pi.ki = cfg.number("controller.ki", pi.ki, Range::any());
  pi.i_thres = cfg.number("controller.i_thres", pi.i_thres, Range::positive());
  pi.drive_min = cfg.number("controller.drive_min", pi.drive_min, Range::any());
  pi.drive_max = cfg.number("controller.drive_max", pi.drive_max, Range::any());
  if (!(pi.drive_max > pi.drive_min))
    cfg.fail("controller.drive_max",
             fmt::format("must be > controller.drive_min ({}), got {}", pi.drive_min, pi.drive_max));
  pi.setpoint = cfg.number("controller.setpoint", pi.setpoint, Range::any());
  return s;
}

}  // namespace wncs
